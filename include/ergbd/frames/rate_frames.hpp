#pragma once
// Frames at a fixed rate, as a live viewer wants them (the paper's ROS node publishes "frames at various speeds"):
// every 1/rate, each pixel's latest depth within the window (one scan by default; of a burst of events, the first),
// filtered as scan frames are, with the colour of the last closed scan. Faster than the scan rate, consecutive frames
// share most pixels; slower, each frame holds the last window only.

#include <cstdint>
#include <deque>
#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "ergbd/frames/scan_frames.hpp"

namespace ergbd::frames {

class RateFrames {
public:
    /// Throws std::invalid_argument unless 0 < rate_hz <= 1e6 and window_us > 0.
    /// `depth_patterns`: the sequence's lines or dot sets (for the temporal map); `support`: as drop_unsupported()
    /// takes it (4 for lines, 2 for dots).
    RateFrames(int width, int height, double rate_hz, timestamp_us window_us, int depth_patterns,
               Support support = kLineSupport);
    /// Tagged events in time order; `colour` is the pixel colour to put in the frames (CV_32FC3, negative none).
    void add(std::span<const tag::TaggedEvent> events, const cv::Mat& colour);
    /// The frame due after the last event, if one is pending.
    void finish(const cv::Mat& colour);
    [[nodiscard]] std::deque<Frame>& frames() { return frames_; }

private:
    void emit(timestamp_us at, const cv::Mat& colour);
    static constexpr timestamp_us kBurstGapUs = 1000;
    int width_, height_, depth_patterns_;
    Support support_;
    timestamp_us period_us_, window_us_;
    timestamp_us next_ = 0;
    bool started_ = false;
    timestamp_us last_t_ = 0;
    std::int64_t scan_ = -1, first_scan_ = -1;
    std::vector<timestamp_us> when_;  // per pixel: its latest depth event
    cv::Mat1f depth_, temporal_;
    cv::Mat3f points_;
    std::deque<Frame> frames_;
};

}  // namespace ergbd::frames
