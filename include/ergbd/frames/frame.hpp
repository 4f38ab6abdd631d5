#pragma once
// A frame: what one scan (or several, averaged, or a fixed-rate window) of tagged events gives, as images on the
// camera's pixel grid. Depth and colour share the event pixels, so they are aligned by construction.

#include <cstdint>

#include <opencv2/core.hpp>

#include "ergbd/io/events.hpp"

namespace ergbd::frames {

struct Frame {
    std::int64_t first_scan = 0, last_scan = 0;
    timestamp_us start = 0, end = 0;  ///< the scans' span (pattern times)
    int sequence = 0;                 ///< index into the candidate sequences (of the last scan)
    cv::Mat depth;                    ///< CV_32F, camera-frame Z in mm, 0 none
    cv::Mat points;                   ///< CV_32FC3, camera-frame X, Y, Z in mm (Z 0 none)
    cv::Mat colour;                   ///< CV_32FC3, linear RGB 0..1 (R, G, B order), negative none
    cv::Mat temporal;                 ///< CV_32F, the pixel's depth pattern normalised to 0..1, negative none
    std::uint64_t rejected = 0;       ///< depth events that disagreed with their pixel's others
    std::uint64_t isolated = 0;       ///< pixels dropped because their neighbourhood did not back their depth up
    /// Events during the scans' blank ID patterns, and those patterns' time: what the ambient light alone makes
    /// the pixels fire (its changes, mains flicker, and noise: a log pixel does not see a steady level). Per scan
    /// frames (0 from fixed-rate ones).
    std::uint64_t blank_events = 0;
    double blank_us = 0;
    /// Events during the scans' depth patterns (whatever they were tagged), and those patterns' time: the bus load
    /// the depth sees, without the colour flashes' bursts, which fill the bus for a moment on any scene.
    std::uint64_t depth_events = 0;
    double depth_us = 0;
};

/// What a frame maker has made so far.
struct FrameStats {
    std::uint64_t scans = 0;  ///< scans closed
    std::uint64_t frames = 0;
    std::uint64_t rejected = 0;  ///< depth events that disagreed with their pixel's others
    std::uint64_t isolated = 0;  ///< pixel depths the filters dropped
};

}  // namespace ergbd::frames
