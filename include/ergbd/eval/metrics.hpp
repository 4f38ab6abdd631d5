#pragma once
// Accuracy against ground truth, with the metrics the field uses: depth RMSE and MAE, ESL's fill rate, plain
// completeness, colour PSNR and RMSE on 8-bit values, and CIEDE2000 over a colour checker's 24 patches.
//
// Folders as ergbd writes them: ground truth as `ergbd simulate` (depth.tiff or depth.png in mm, depth_pattern.png,
// albedo.png, visible.png), estimates as `ergbd reconstruct` (depth.png in mm, colour.png). 0 means no data in
// depth images, and black (0, 0, 0) in colour images.

#include <array>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

namespace ergbd::eval {

struct GroundTruth {
    cv::Mat1f depth;    ///< mm, 0 none
    cv::Mat1b lit;      ///< 255 where the sequence's depth patterns light the pixel (fill rate is over these)
    cv::Mat3b colour;   ///< sRGB, BGR order; empty if the folder has none
    cv::Mat1b visible;  ///< 255 where a surface is seen (colour is compared there)
};
struct Estimate {
    cv::Mat1f depth;
    cv::Mat3b colour;  ///< empty if none
};

/// Reads a ground-truth folder; throws FileError / InputError naming the file that is missing or malformed.
/// With `scan` >= 0, a moving scene's ground truth of that scan (the simulator's scans/scan_NNNNN_*.png).
GroundTruth load_ground_truth(const std::filesystem::path& dir, int scan = -1);
Estimate load_estimate(const std::filesystem::path& dir);

struct DepthMetrics {
    std::size_t lit = 0;        ///< ground-truth pixels the patterns light
    std::size_t estimated = 0;  ///< pixels with an estimate
    std::size_t compared = 0;   ///< with both an estimate and a ground-truth depth
    double rmse_mm = 0, mae_mm = 0, median_abs_mm = 0;
    double mean_gt_mm = 0;    ///< over the lit pixels
    double fill_rate = 0;     ///< ESL: share of lit pixels within 1% of the mean ground-truth depth
    double completeness = 0;  ///< share of lit pixels with an estimate
};
DepthMetrics compare_depth(const GroundTruth& gt, const cv::Mat1f& estimate);
/// The same under ESL's own evaluation (its evaluation.py): the ground truth (and so the lit pixels) and the estimate
/// kept only where min_mm < depth < max_mm (20 cm and 1.2 m there), the estimate only where there is ground truth.
/// (Its script also counts a pixel without an estimate as an error of its whole depth in the RMSE; here the RMSE
/// stays over the pixels with both, as compare_depth's.)
DepthMetrics compare_depth_within(const GroundTruth& gt, const cv::Mat1f& estimate, double min_mm = 200,
                                  double max_mm = 1200);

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
};
ColourMetrics compare_colour(const GroundTruth& gt, const cv::Mat3b& estimate);

/// The 24 uniform patches of a colour checker in a ground-truth albedo image (regions of one colour, of about
/// equal size), ordered row by row; empty if there are not exactly 24.
std::vector<Patch> find_colour_checker(const cv::Mat3b& albedo);

/// CIE L*a*b* (D65) of an 8-bit sRGB colour given as R, G, B.
cv::Vec3d srgb_to_lab(const cv::Vec3d& rgb255);
/// CIEDE2000 colour difference (Sharma, Wu and Dalal 2005), kL = kC = kH = 1.
double ciede2000(const cv::Vec3d& lab1, const cv::Vec3d& lab2);

/// Ground truth, estimate and error side by side: depth in the top row (error map scaled to 2% of the mean depth),
/// colour below if there is any (error map: per-pixel RGB distance).
cv::Mat3b side_by_side(const GroundTruth& gt, const Estimate& est, const DepthMetrics& depth,
                       const std::optional<ColourMetrics>& colour);

}  // namespace ergbd::eval
