#pragma once
// sRGB (IEC 61966-2-1), the colour space of every picture ergbd reads or writes, and linear RGB, the one it
// computes in.

#include <array>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace ergbd::colour {

/// One channel, 0..1 (linear_to_srgb clips its input to 0..1).
[[nodiscard]] double srgb_to_linear(double v);
[[nodiscard]] double linear_to_srgb(double v);

/// 8-bit sRGB (R, G, B) to linear RGB, and back (rounded).
[[nodiscard]] Eigen::Vector3f srgb_to_linear(const std::array<int, 3>& srgb);
[[nodiscard]] std::array<int, 3> linear_to_srgb(const Eigen::Vector3f& linear);

/// A linear RGB image (R, G, B order, 0..1 after `scale`; a negative first channel: no colour) to 8-bit sRGB in
/// OpenCV's BGR order, no colour black.
[[nodiscard]] cv::Mat3b to_srgb8(const cv::Mat3f& linear, float scale = 1);

}  // namespace ergbd::colour
