#include "ergbd/adapt/scan_meter.hpp"

#include <algorithm>
#include <stdexcept>
#include <vector>

namespace ergbd::adapt {

ScanMeter::ScanMeter(int window, double bus_capacity_ev_per_s) : window_(window), bus_capacity_(bus_capacity_ev_per_s) {
    if (window < 1) throw std::invalid_argument("a scan meter's window is at least one frame");
    if (!(bus_capacity_ev_per_s > 0)) throw std::invalid_argument("a scan meter's bus capacity is above 0");
}

ScanStats ScanMeter::measure(const frames::Frame& frame) {
    CV_Assert(frame.depth.type() == CV_32F);
    ScanStats s;
    s.scan = frame.last_scan;
    if (frame.blank_us > 0) {
        s.ambient = static_cast<double>(frame.blank_events) / static_cast<double>(frame.depth.total()) /
                    (1e-6 * frame.blank_us);
    }
    if (frame.depth_us > 0) {
        s.bus_load = static_cast<double>(frame.depth_events) / (1e-6 * frame.depth_us) / bus_capacity_;
    }
    const cv::Mat with_depth = frame.depth > 0;  // 255 where the frame has a depth
    if (!previous_.empty() && previous_.size() == frame.depth.size()) {
        std::vector<float> change;
        for (int y = 0; y < frame.depth.rows; ++y) {
            const auto* now = frame.depth.ptr<float>(y);
            const auto* before = previous_.ptr<float>(y);
            for (int x = 0; x < frame.depth.cols; ++x) {
                if (now[x] > 0 && before[x] > 0) change.push_back(std::abs(now[x] - before[x]));
            }
        }
        if (!change.empty()) {
            const auto middle = change.begin() + static_cast<std::ptrdiff_t>(change.size() / 2);
            std::nth_element(change.begin(), middle, change.end());
            s.motion_mm = *middle;
        }
    }
    if (seen_.empty() || seen_.size() != frame.depth.size()) {
        seen_ = cv::Mat(frame.depth.size(), CV_32S, cv::Scalar(0));
        recent_.clear();
    }
    const cv::Mat one = with_depth / 255;
    cv::add(seen_, one, seen_, cv::noArray(), CV_32S);
    recent_.push_back(one);
    if (static_cast<int>(recent_.size()) > window_) {
        cv::subtract(seen_, recent_.front(), seen_, cv::noArray(), CV_32S);
        recent_.pop_front();
    }
    const int any = cv::countNonZero(seen_);
    s.fill = any > 0 ? static_cast<double>(cv::countNonZero(with_depth)) / any : 0;
    previous_ = frame.depth.clone();
    return s;
}

}  // namespace ergbd::adapt
