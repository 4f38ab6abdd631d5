#include "ergbd/frames/rate_frames.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace ergbd::frames {

RateFrames::RateFrames(int width, int height, double rate_hz, timestamp_us window_us, int depth_patterns,
                       Support support)
    : width_(width),
      height_(height),
      depth_patterns_(depth_patterns),
      support_(support),
      period_us_(rate_hz > 0 ? static_cast<timestamp_us>(std::llround(1e6 / rate_hz)) : 0),
      window_us_(window_us),
      when_(static_cast<std::size_t>(width) * static_cast<std::size_t>(height),
            std::numeric_limits<timestamp_us>::min()),
      depth_(height, width, 0.0f),
      temporal_(height, width, -1.0f),
      points_(height, width, cv::Vec3f(0, 0, 0)) {
    if (!(rate_hz > 0 && rate_hz <= 1e6) || period_us_ < 1) {
        throw std::invalid_argument("frame rate: expected more than 0 and at most 1,000,000 Hz");
    }
    if (window_us <= 0) throw std::invalid_argument("frame window: expected more than 0 us");
}

void RateFrames::add(std::span<const tag::TaggedEvent> events, const cv::Mat& colour) {
    for (const tag::TaggedEvent& e : events) {
        if (!started_) {
            started_ = true;
            next_ = e.t + period_us_;
        }
        while (e.t >= next_) {
            emit(next_, colour);
            next_ += period_us_;
        }
        last_t_ = e.t;
        if (e.scan >= 0) {
            scan_ = e.scan;
            if (first_scan_ < 0) first_scan_ = e.scan;
        }
        if (e.reason != tag::Reason::Depth) continue;
        const std::size_t i = static_cast<std::size_t>(e.y) * static_cast<std::size_t>(width_) + e.x;
        // A pixel's burst of events keeps its first: the later ones (refractory-spaced, jittered) are the ones that
        // stray into the next pattern's window.
        const bool same_burst = e.t - when_[i] < kBurstGapUs;
        when_[i] = e.t;
        if (same_burst) continue;
        depth_(e.y, e.x) = e.Z;
        points_(e.y, e.x) = {e.X, e.Y, e.Z};
        temporal_(e.y, e.x) =
            depth_patterns_ > 1 ? static_cast<float>(e.depth_index) / static_cast<float>(depth_patterns_ - 1) : 0.0f;
    }
}

void RateFrames::emit(timestamp_us at, const cv::Mat& colour) {
    Frame f;
    f.start = at - window_us_;
    f.end = at;
    f.first_scan = first_scan_;
    f.last_scan = scan_;
    f.depth = cv::Mat(height_, width_, CV_32F, cv::Scalar(0));
    f.points = cv::Mat(height_, width_, CV_32FC3, cv::Scalar::all(0));
    f.temporal = cv::Mat(height_, width_, CV_32F, cv::Scalar(-1));
    for (int y = 0; y < height_; ++y) {
        for (int x = 0; x < width_; ++x) {
            if (when_[static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(x)] <=
                f.start) {
                continue;
            }
            f.depth.at<float>(y, x) = depth_(y, x);
            f.points.at<cv::Vec3f>(y, x) = points_(y, x);
            f.temporal.at<float>(y, x) = temporal_(y, x);
        }
    }
    f.isolated = drop_unsupported(f.depth, f.points, f.temporal, support_);
    f.colour = colour.clone();
    first_scan_ = scan_;
    frames_.push_back(std::move(f));
}

void RateFrames::finish(const cv::Mat& colour) {
    if (started_ && last_t_ > next_ - period_us_) emit(next_, colour);
}

}  // namespace ergbd::frames
