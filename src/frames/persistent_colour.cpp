#include "ergbd/frames/persistent_colour.hpp"

#include <stdexcept>

#include <fmt/format.h>

namespace ergbd::frames {

void PersistentColour::add(const Frame& frame) {
    if (frame.colour.empty()) return;
    CV_Assert(frame.colour.type() == CV_32FC3);
    if (colour_.empty()) {
        colour_ = cv::Mat(frame.colour.size(), CV_32FC3, cv::Scalar::all(-1));
        measured_ = cv::Mat(frame.colour.size(), CV_64F, cv::Scalar(0));
    }
    if (frame.colour.size() != colour_.size()) {
        throw std::invalid_argument(fmt::format("a {}x{} frame after {}x{} ones", frame.colour.cols, frame.colour.rows,
                                                colour_.cols, colour_.rows));
    }
    for (int y = 0; y < colour_.rows; ++y) {
        const auto* in = frame.colour.ptr<cv::Vec3f>(y);
        auto* out = colour_.ptr<cv::Vec3f>(y);
        auto* when = measured_.ptr<double>(y);
        for (int x = 0; x < colour_.cols; ++x) {
            if (in[x][0] < 0) continue;
            out[x] = in[x];
            when[x] = static_cast<double>(frame.end);
        }
    }
    ++frames_;
    latest_ = frame.end;
}

cv::Mat PersistentColour::age_s(timestamp_us now) const {
    cv::Mat age(colour_.size(), CV_32F, cv::Scalar(-1));
    for (int y = 0; y < colour_.rows; ++y) {
        const auto* c = colour_.ptr<cv::Vec3f>(y);
        const auto* when = measured_.ptr<double>(y);
        auto* out = age.ptr<float>(y);
        for (int x = 0; x < colour_.cols; ++x) {
            if (c[x][0] >= 0) out[x] = static_cast<float>(1e-6 * (static_cast<double>(now) - when[x]));
        }
    }
    return age;
}

double colour_coverage(const cv::Mat& colour, const cv::Mat1b& mask) {
    if (colour.empty()) return 0;
    CV_Assert(colour.type() == CV_32FC3 && (mask.empty() || mask.size() == colour.size()));
    std::uint64_t in = 0, coloured = 0;
    for (int y = 0; y < colour.rows; ++y) {
        const auto* c = colour.ptr<cv::Vec3f>(y);
        for (int x = 0; x < colour.cols; ++x) {
            if (!mask.empty() && mask(y, x) == 0) continue;
            ++in;
            coloured += c[x][0] >= 0 ? 1 : 0;
        }
    }
    return in > 0 ? static_cast<double>(coloured) / static_cast<double>(in) : 0;
}

}  // namespace ergbd::frames
