#pragma once
// Colour that persists over scans. A scan colours only the pixels whose answers to the colour patterns the bus let
// through (11% of the visible pixels on the default scene); a still scene's colour fills in if each pixel keeps the
// latest colour any scan gave it, and when: the age tells what is fresh in a moving one.

#include <cstdint>

#include <opencv2/core.hpp>

#include "ergbd/frames/frame.hpp"

namespace ergbd::frames {

/// The share of the pixels in `mask` (every pixel if empty) that have a colour (CV_32FC3, negative none).
double colour_coverage(const cv::Mat& colour, const cv::Mat1b& mask = {});

class PersistentColour {
public:
    /// Takes the frame's colours where it has any (the frames in time order); the first frame sets the image size.
    void add(const Frame& frame);
    /// CV_32FC3, linear RGB, negative where no frame has coloured the pixel yet; empty before the first frame.
    [[nodiscard]] const cv::Mat& colour() const { return colour_; }
    /// CV_32F: how long ago (seconds, at `now`) each pixel's colour was measured, from the end of the frame that
    /// gave it; negative where none has.
    [[nodiscard]] cv::Mat age_s(timestamp_us now) const;
    /// The share of the pixels in `mask` (every pixel if empty) that have a colour.
    [[nodiscard]] double coverage(const cv::Mat1b& mask = {}) const { return colour_coverage(colour_, mask); }
    [[nodiscard]] std::uint64_t frames() const { return frames_; }
    /// The end of the latest frame taken.
    [[nodiscard]] timestamp_us latest() const { return latest_; }

private:
    cv::Mat colour_;    // CV_32FC3
    cv::Mat measured_;  // CV_64F: the end (us) of the frame each colour came from
    std::uint64_t frames_ = 0;
    timestamp_us latest_ = 0;
};

}  // namespace ergbd::frames
