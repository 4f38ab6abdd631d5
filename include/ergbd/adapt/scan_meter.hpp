#pragma once
// What a rig can measure of its scans from their frames, for the adaptive controller: how much the depth moved since
// the frame before, how much of what the recent frames saw this one fills, and what the ambient light alone fires.

#include <deque>

#include <opencv2/core.hpp>

#include "ergbd/adapt/controller.hpp"
#include "ergbd/frames/frame.hpp"

namespace ergbd::adapt {

class ScanMeter {
public:
    /// `window`: the frames whose pixels with depth make what a frame could fill; `bus_capacity_ev_per_s`: the
    /// camera's readout.
    explicit ScanMeter(int window = 10, double bus_capacity_ev_per_s = 50e6);
    /// A frame's motion_mm (the median |depth change| from the frame before over the pixels both have a depth for;
    /// 0 for the first), fill (its pixels with depth among those any of the last `window` frames had), ambient
    /// (the events of its blank ID patterns per pixel per second) and bus_load (the events of its depth patterns
    /// per second against the readout), with its scan. The other signals are the caller's to set.
    ScanStats measure(const frames::Frame& frame);

private:
    int window_;
    double bus_capacity_;
    cv::Mat previous_;            // CV_32F depth
    std::deque<cv::Mat> recent_;  // CV_8U: 1 where each recent frame had a depth
    cv::Mat seen_;                // CV_32S: how many of them did
};

}  // namespace ergbd::adapt
