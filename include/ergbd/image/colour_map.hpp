#pragma once
// Values as a picture a person reads: colour-mapped, with a scale bar that names the range.

#include <string>

#include <opencv2/core.hpp>

namespace ergbd::image {

/// Values colour-mapped (TURBO, lo blue to hi red) with a scale bar below naming the range; pixels where `valid` is
/// 0 are black.
cv::Mat3b colour_mapped(const cv::Mat1f& values, const cv::Mat1b& valid, double lo, double hi,
                        const std::string& label);

}  // namespace ergbd::image
