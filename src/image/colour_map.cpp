#include "ergbd/image/colour_map.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

namespace ergbd::image {

cv::Mat3b colour_mapped(const cv::Mat1f& values, const cv::Mat1b& valid, double lo, double hi,
                        const std::string& label) {
    const double span = hi > lo ? hi - lo : 1.0;
    cv::Mat1b level(values.size());
    for (int y = 0; y < values.rows; ++y) {
        for (int x = 0; x < values.cols; ++x) {
            level(y, x) = static_cast<uchar>(std::clamp((values(y, x) - lo) / span * 255.0, 0.0, 255.0));
        }
    }
    cv::Mat3b colour;
    cv::applyColorMap(level, colour, cv::COLORMAP_TURBO);
    colour.setTo(cv::Vec3b(0, 0, 0), valid == 0);
    const int bar = 30;
    cv::Mat3b out(colour.rows + bar, colour.cols, cv::Vec3b(255, 255, 255));
    colour.copyTo(out(cv::Rect(0, 0, colour.cols, colour.rows)));
    cv::Mat1b ramp(1, colour.cols);
    for (int x = 0; x < colour.cols; ++x) ramp(0, x) = static_cast<uchar>(x * 255 / std::max(1, colour.cols - 1));
    cv::Mat3b ramp_colour;
    cv::applyColorMap(ramp, ramp_colour, cv::COLORMAP_TURBO);
    cv::resize(ramp_colour, ramp_colour, cv::Size(colour.cols, 9), 0, 0, cv::INTER_NEAREST);
    ramp_colour.copyTo(out(cv::Rect(0, colour.rows, colour.cols, 9)));
    const auto text = [&](const std::string& s, int x) {
        cv::putText(out, s, cv::Point(x, colour.rows + bar - 6), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1,
                    cv::LINE_AA);
    };
    const auto number = [](double v) {
        return std::abs(v) >= 100 ? fmt::format("{:.0f}", v) : fmt::format("{:.3g}", v);
    };
    text(number(lo), 3);
    text(label, colour.cols / 2 - static_cast<int>(label.size()) * 3);
    const std::string h = number(hi);
    text(h, colour.cols - 8 * static_cast<int>(h.size()) - 3);
    return out;
}

}  // namespace ergbd::image
