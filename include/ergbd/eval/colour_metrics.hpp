#pragma once
// Colour accuracy: PSNR and RMSE on 8-bit values, and CIEDE2000 over a colour checker's 24 patches.

#include <cstddef>
#include <vector>

#include <opencv2/core.hpp>

#include "ergbd/eval/ground_truth.hpp"

namespace ergbd::eval {

struct Patch {
    std::vector<cv::Point> pixels;  ///< inside, away from the edges
    cv::Vec3b colour;               ///< ground-truth sRGB (BGR)
};
struct PatchResult {
    cv::Vec3d truth_lab, estimate_lab;
    double delta_e = 0;  ///< CIEDE2000
    std::size_t pixels = 0;
};
struct ColourMetrics {
    std::size_t compared = 0;  ///< pixels with both
    std::size_t visible = 0;
    double rmse = 0, psnr_db = 0;
    std::vector<PatchResult> patches;  ///< the 24 patches, row by row, if the scene has a colour checker
    double mean_delta_e = 0;
    /// Lightness and chromaticity apart, over the patches: mean |L* error| and mean a*b* distance. A log pixel sees
    /// contrast: its answers carry chromaticity better than lightness.
    double mean_lightness_error = 0, mean_chroma_error = 0;
    /// Share of the visible pixels with a colour.
    [[nodiscard]] double coverage() const {
        return visible > 0 ? static_cast<double>(compared) / static_cast<double>(visible) : 0.0;
    }
};
ColourMetrics compare_colour(const GroundTruth& gt, const cv::Mat3b& estimate);

/// The 24 uniform patches of a colour checker in a ground-truth albedo image (regions of one colour, of about
/// equal size), ordered row by row; empty if there are not exactly 24.
std::vector<Patch> find_colour_checker(const cv::Mat3b& albedo);

/// CIE L*a*b* (D65) of an 8-bit sRGB colour given as R, G, B.
cv::Vec3d srgb_to_lab(const cv::Vec3d& rgb255);
/// CIEDE2000 colour difference (Sharma, Wu and Dalal 2005), kL = kC = kH = 1.
double ciede2000(const cv::Vec3d& lab1, const cv::Vec3d& lab2);

}  // namespace ergbd::eval
