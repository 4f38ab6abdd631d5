#pragma once
// Depth images: the file convention depth cameras share, and the range to show them in.

#include <utility>

#include <opencv2/core.hpp>

namespace ergbd::image {

/// Depth in mm (CV_32F, 0 or less: none) as the RealSense convention: 16-bit mm, 0 no data.
cv::Mat1w depth_mm16(const cv::Mat1f& depth);
/// Robust display range of depth: the 1st and 99th percentiles of valid values (at least +-2% of the median).
std::pair<double, double> depth_display_range(const cv::Mat1f& depth);

}  // namespace ergbd::image
