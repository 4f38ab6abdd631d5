#pragma once
// Depth accuracy with the metrics the field uses: RMSE, MAE and median error, ESL's fill rate, completeness.

#include <cstddef>

#include <opencv2/core.hpp>

#include "ergbd/eval/ground_truth.hpp"

namespace ergbd::eval {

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

}  // namespace ergbd::eval
