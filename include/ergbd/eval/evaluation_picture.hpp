#pragma once
// The picture `ergbd evaluate` writes: what a person looks at to see where a result is wrong.

#include <optional>

#include <opencv2/core.hpp>

#include "ergbd/eval/colour_metrics.hpp"
#include "ergbd/eval/depth_metrics.hpp"
#include "ergbd/eval/ground_truth.hpp"

namespace ergbd::eval {

/// Ground truth, estimate and error side by side: depth in the top row (error map scaled to 2% of the mean depth),
/// colour below if there is any (error map: per-pixel RGB distance).
cv::Mat3b side_by_side(const GroundTruth& gt, const Estimate& est, const DepthMetrics& depth,
                       const std::optional<ColourMetrics>& colour);

}  // namespace ergbd::eval
