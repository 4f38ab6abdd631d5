#pragma once
// An estimate scored against ground truth, depth and colour: what `ergbd evaluate` reports and `ergbd.evaluate()`
// returns in Python.

#include <optional>
#include <string>

#include "ergbd/eval/colour_metrics.hpp"
#include "ergbd/eval/depth_metrics.hpp"
#include "ergbd/eval/ground_truth.hpp"

namespace ergbd::eval {

struct Evaluation {
    DepthMetrics depth;
    std::optional<ColourMetrics> colour;  ///< where both the ground truth and the estimate have colour
};

Evaluation evaluate(const GroundTruth& gt, const Estimate& estimate);

/// The metrics as JSON: depth (rmse_mm, mae_mm, median_abs_mm, fill_rate, completeness, ...) and colour (psnr_db,
/// rmse, ciede2000_mean and per patch); `picture`, if not empty, names the side-by-side picture.
std::string evaluation_json(const Evaluation& evaluation, const std::string& picture = "");

}  // namespace ergbd::eval
