#pragma once
// Pictures and point clouds of frames: what a user opens to look at the results.

#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "ergbd/frames/scan_frames.hpp"

namespace ergbd::frames {

/// Values colour-mapped (TURBO, lo blue to hi red) with a scale bar below naming the range; pixels where `valid` is
/// 0 are black.
cv::Mat3b colour_mapped(const cv::Mat1f& values, const cv::Mat1b& valid, double lo, double hi,
                        const std::string& label);
/// Linear RGB (R, G, B order, 0..1; negative: none) to 8-bit sRGB in OpenCV's BGR order; none is black.
cv::Mat3b to_srgb8(const cv::Mat3f& linear);
/// Depth in mm as the RealSense convention: 16-bit, 0 no data.
cv::Mat1w depth_mm16(const cv::Mat1f& depth);
/// Robust display range of depth: the 1st and 99th percentiles of valid values.
std::pair<double, double> depth_display_range(const cv::Mat1f& depth);

/// Binary little-endian PLY with x, y, z (float, mm) and red, green, blue (uchar) of every pixel with depth;
/// colourless pixels are grey. Returns the number of points.
std::size_t write_ply(const std::filesystem::path& path, const cv::Mat3f& points, const cv::Mat3f& colour);

/// Writes <stem>depth.png, <stem>depth.tiff (float mm), <stem>depth_preview.png, <stem>colour.png, <stem>temporal.png
/// and <stem>cloud.ply.
std::vector<std::filesystem::path> write_frame(const Frame& frame, const std::filesystem::path& dir,
                                               const std::string& stem = "");

}  // namespace ergbd::frames
