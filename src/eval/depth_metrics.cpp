#include "ergbd/eval/depth_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include <fmt/format.h>

namespace ergbd::eval {

DepthMetrics compare_depth(const GroundTruth& gt, const cv::Mat1f& estimate) {
    if (estimate.size() != gt.depth.size()) {
        throw std::invalid_argument(fmt::format("estimate is {}x{}, ground truth {}x{}", estimate.cols, estimate.rows,
                                                gt.depth.cols, gt.depth.rows));
    }
    DepthMetrics m;
    double sum_gt = 0;
    for (int y = 0; y < gt.depth.rows; ++y) {
        for (int x = 0; x < gt.depth.cols; ++x) {
            if (gt.lit(y, x)) {
                ++m.lit;
                sum_gt += gt.depth(y, x);
            }
        }
    }
    m.mean_gt_mm = m.lit > 0 ? sum_gt / static_cast<double>(m.lit) : 0;
    const double tolerance = 0.01 * m.mean_gt_mm;
    double sq = 0, ab = 0;
    std::size_t filled = 0, complete = 0;
    std::vector<double> errors;
    for (int y = 0; y < gt.depth.rows; ++y) {
        for (int x = 0; x < gt.depth.cols; ++x) {
            const float e = estimate(y, x);
            if (!(e > 0)) continue;
            ++m.estimated;
            const float t = gt.depth(y, x);
            if (gt.lit(y, x)) {
                ++complete;
                if (std::abs(e - t) <= tolerance) ++filled;
            }
            if (!(t > 0)) continue;
            const double d = static_cast<double>(e) - t;
            sq += d * d;
            ab += std::abs(d);
            errors.push_back(std::abs(d));
            ++m.compared;
        }
    }
    if (m.compared > 0) {
        m.rmse_mm = std::sqrt(sq / static_cast<double>(m.compared));
        m.mae_mm = ab / static_cast<double>(m.compared);
        auto mid = errors.begin() + static_cast<long>(errors.size() / 2);
        std::nth_element(errors.begin(), mid, errors.end());
        m.median_abs_mm = *mid;
    }
    if (m.lit > 0) {
        m.fill_rate = static_cast<double>(filled) / static_cast<double>(m.lit);
        m.completeness = static_cast<double>(complete) / static_cast<double>(m.lit);
    }
    return m;
}

DepthMetrics compare_depth_within(const GroundTruth& gt, const cv::Mat1f& estimate, double min_mm, double max_mm) {
    const auto outside = [&](const cv::Mat1f& depth) -> cv::Mat { return (depth <= min_mm) | (depth >= max_mm); };
    GroundTruth kept = gt;
    kept.depth = gt.depth.clone();
    kept.depth.setTo(0, outside(gt.depth));
    kept.lit = gt.lit.clone();
    kept.lit.setTo(0, kept.depth <= 0);
    cv::Mat1f est = estimate.clone();
    est.setTo(0, outside(estimate) | (kept.depth <= 0));
    return compare_depth(kept, est);
}

}  // namespace ergbd::eval
