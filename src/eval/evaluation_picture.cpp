#include "ergbd/eval/evaluation_picture.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "ergbd/image/colour_map.hpp"
#include "ergbd/image/depth_image.hpp"

namespace ergbd::eval {

cv::Mat3b side_by_side(const GroundTruth& gt, const Estimate& est, const DepthMetrics& depth,
                       const std::optional<ColourMetrics>& colour) {
    const auto [lo, hi] = image::depth_display_range(gt.depth);
    const cv::Mat1b gt_valid(gt.depth > 0), est_valid(est.depth > 0);
    cv::Mat1f error(gt.depth.size(), 0.0f);
    cv::Mat1b both(gt.depth.size(), 0);
    for (int y = 0; y < error.rows; ++y) {
        for (int x = 0; x < error.cols; ++x) {
            if (gt_valid(y, x) && est_valid(y, x)) {
                error(y, x) = std::abs(est.depth(y, x) - gt.depth(y, x));
                both(y, x) = 255;
            }
        }
    }
    const double error_scale = std::max(1.0, 0.02 * depth.mean_gt_mm);
    std::vector<cv::Mat3b> top = {image::colour_mapped(gt.depth, gt_valid, lo, hi, "ground truth depth (mm)"),
                                  image::colour_mapped(est.depth, est_valid, lo, hi,
                                                       fmt::format("estimate: RMSE {:.2f} mm, fill {:.1f}%",
                                                                   depth.rmse_mm, 100 * depth.fill_rate)),
                                  image::colour_mapped(error, both, 0, error_scale, "|error| (mm)")};
    cv::Mat3b out;
    cv::hconcat(top, out);
    if (colour && !gt.colour.empty() && !est.colour.empty()) {
        cv::Mat1f cerr(gt.colour.size(), 0.0f);
        cv::Mat1b cboth(gt.colour.size(), 0);
        for (int y = 0; y < cerr.rows; ++y) {
            for (int x = 0; x < cerr.cols; ++x) {
                const cv::Vec3b e = est.colour(y, x);
                if (e == cv::Vec3b(0, 0, 0) || !gt.visible(y, x)) continue;
                const cv::Vec3f d = cv::Vec3f(e) - cv::Vec3f(gt.colour(y, x));
                cerr(y, x) = static_cast<float>(cv::norm(d) / std::sqrt(3.0));
                cboth(y, x) = 255;
            }
        }
        const int pad = top.front().rows - gt.colour.rows;
        const auto padded = [&](const cv::Mat3b& img, const std::string& label) {
            cv::Mat3b p(img.rows + pad, img.cols, cv::Vec3b(255, 255, 255));
            img.copyTo(p(cv::Rect(0, 0, img.cols, img.rows)));
            cv::putText(p, label, cv::Point(4, img.rows + pad - 8), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0),
                        1, cv::LINE_AA);
            return p;
        };
        std::vector<cv::Mat3b> bottom = {
            padded(gt.colour, "ground truth colour (albedo)"),
            padded(est.colour,
                   fmt::format("estimate: PSNR {:.1f} dB{}", colour->psnr_db,
                               colour->patches.empty() ? std::string()
                                                       : fmt::format(", mean CIEDE2000 {:.1f}", colour->mean_delta_e))),
            image::colour_mapped(cerr, cboth, 0, 64, "colour error (RMS of 8-bit R, G, B)")};
        cv::Mat3b row;
        cv::hconcat(bottom, row);
        cv::vconcat(out, row, out);
    }
    return out;
}

}  // namespace ergbd::eval
