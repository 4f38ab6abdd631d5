#pragma once
// Frames at a fixed rate, as a live viewer wants them (the paper's ROS node publishes "frames at various speeds"):
// every 1/rate, each pixel's latest depth within the window (one scan by default; of a burst of events, the first),
// filtered as scan frames are, with the colour of the last closed scan. Faster than the scan rate, consecutive frames
// share most pixels; slower, each frame holds the last window only.

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "ergbd/frames/frame.hpp"
#include "ergbd/pattern/sequence.hpp"
#include "ergbd/tag/tagged_event.hpp"

namespace ergbd::frames {

class RateFrames {
public:
    /// `sequences`: the candidates the tagged events' `sequence` indexes; the running one's lines or dot sets make
    /// the temporal map and choose the filters. A pixel's depth counts for `window_us`, 0 for one scan of the
    /// running sequence. Throws std::invalid_argument unless 0 < rate_hz <= 1e6, window_us >= 0 and there is a
    /// sequence.
    RateFrames(int width, int height, const std::vector<pattern::Sequence>& sequences, double rate_hz,
               timestamp_us window_us = 0);
    ~RateFrames();
    RateFrames(RateFrames&&) noexcept;
    RateFrames& operator=(RateFrames&&) noexcept;

    /// Tagged events in time order; `colour` is the pixel colour to put in the frames (CV_32FC3, negative none).
    void add(std::span<const tag::TaggedEvent> events, const cv::Mat& colour);
    /// The frame due after the last event, if one is pending.
    void finish(const cv::Mat& colour);
    /// The frames completed so far, handed over.
    [[nodiscard]] std::vector<Frame> take_frames();
    /// Frames made, and the depths their filters dropped (scans are not theirs to count: 0).
    [[nodiscard]] const FrameStats& stats() const;

private:
    struct State;
    void emit(timestamp_us at, const cv::Mat& colour);
    std::unique_ptr<State> s_;
};

}  // namespace ergbd::frames
