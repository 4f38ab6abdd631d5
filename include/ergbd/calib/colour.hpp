#pragma once
// Colour calibration: from a recording of a colour checker under the rig's colour patterns, the response that turns
// each pixel's answers into colour (colour::Response's fitted matrix), by least squares against the chart's
// published values; and CIEDE2000 per patch with any response, to compare before and after.
//
//     auto chart = ergbd::calib::chart_from_corners({...}, {640, 480}, 15);   // or chart_from_ground_truth(dir)
//     auto fit = ergbd::calib::calibrate_colour("chart.raw", rig, candidates, chart);
//     rig.colour = fit.response;
//     ergbd::rig::save_rig(rig, "rig.yaml");                                  // reconstruct uses it from then on
//
// Every scan of the recording adds each chart pixel's answers as one sample: the fit streams (a 95 x 95 system),
// and a check streams too (sums per patch).

#include <array>
#include <cstdint>
#include <filesystem>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

#include "ergbd/colour/response.hpp"
#include "ergbd/eval/colour_metrics.hpp"
#include "ergbd/reconstruct/reconstructor.hpp"

namespace ergbd::calib {

/// The X-Rite names of the 24 patches, row by row.
std::string_view colorchecker_name(std::size_t patch);

/// The 24 patches as the simulator's ground truth in DIR shows them (albedo.png), with X-Rite's values.
/// Throws FileError / InputError if the folder has no albedo.png, std::invalid_argument if it shows no chart.
std::vector<eval::Patch> chart_from_ground_truth(const std::filesystem::path& dir);

/// The 24 patches of a chart seen in the camera image, from the centres of its four corner patches in reading
/// order's corners: dark skin (top left), bluish green (top right), black (bottom right), white (bottom left). Each
/// patch is a square of `side` pixels about where the homography of those four puts its centre. Throws
/// std::invalid_argument if the corners are not a convex quadrilateral in that order, or a patch leaves the image.
std::vector<eval::Patch> chart_from_corners(const std::array<cv::Point2d, 4>& corners, cv::Size image, int side);

struct ColourCalibrationOptions {
    reconstruct::ReconstructOptions reconstruct;
    double ridge = 1e-4;  ///< shrinks the weights of answers the chart rarely gives (share of the samples)
    std::size_t min_samples_per_patch = 20;
};

struct ColourCalibration {
    colour::Response response;
    std::uint64_t samples = 0;  ///< pixel answers fitted on (a pixel in a scan)
    std::uint64_t scans = 0;
};

/// Fits the response on every scan of the recording. Throws CalibrationError (calib/calibrate.hpp) when a patch
/// gets too few answers (not in view, not lit), naming it.
ColourCalibration calibrate_colour(const std::filesystem::path& recording, const rig::Rig& rig,
                                   std::vector<pattern::Sequence> candidates, const std::vector<eval::Patch>& chart,
                                   const ColourCalibrationOptions& options = {});

struct ColourCheck {
    std::vector<eval::PatchResult> patches;  ///< the chart's, in order: mean colour over its answers, CIEDE2000
    double mean_delta_e = 0;
    double psnr_db = 0;         ///< 8-bit sRGB, over every answer in the patches against its patch's value
    std::uint64_t samples = 0;  ///< answers (a pixel in a scan)
    std::uint64_t scans = 0;
};

/// How well `rig.colour` gives the chart's colours on every scan of the recording: what `ergbd evaluate` measures on
/// one frame, pooled over the scans.
ColourCheck check_colour(const std::filesystem::path& recording, const rig::Rig& rig,
                         std::vector<pattern::Sequence> candidates, const std::vector<eval::Patch>& chart,
                         const reconstruct::ReconstructOptions& options = {});

/// A picture of the chart: each patch's reference colour as a square, and inside it the mean colour that each check
/// gave (side by side, in the order given), with a caption naming them.
cv::Mat3b colour_chart_picture(const std::vector<eval::Patch>& chart, const std::vector<const ColourCheck*>& checks,
                               const std::vector<std::string>& names);

}  // namespace ergbd::calib
