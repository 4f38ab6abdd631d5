#include "ergbd/rig/calibration_target.hpp"

#include "ergbd/pattern/dmd.hpp"

namespace ergbd::rig {

std::vector<cv::Point3f> CalibrationTarget::led_points() const {
    std::vector<cv::Point3f> points;
    for (int r = 0; r < led_rows; ++r) {
        for (int c = 0; c < led_cols; ++c) {
            points.emplace_back(static_cast<float>(c * led_pitch_mm), static_cast<float>(r * led_pitch_mm), 0.0f);
        }
    }
    return points;
}

std::vector<cv::Point2f> CalibrationTarget::circle_points() const {
    std::vector<cv::Point2f> points;
    const double cx = pattern::Dmd::kOrthoWidth / 2.0, cy = pattern::Dmd::kOrthoHeight / 2.0 + circle_offset_y;
    for (int r = 0; r < circle_rows; ++r) {
        for (int c = 0; c < circle_cols; ++c) {
            // On a mirror's centre: the diamond lattice is symmetric about each of its points, so the lit
            // mirrors' centroid is the circle's centre (about any other point it is not: up to 0.15 units off).
            const auto [column, row] = pattern::Dmd::mirror_at(cx + (c - 0.5 * (circle_cols - 1)) * circle_pitch,
                                                               cy + (r - 0.5 * (circle_rows - 1)) * circle_pitch);
            const pattern::OrthoPoint m = pattern::Dmd::mirror_center(column, row);
            points.emplace_back(static_cast<float>(m.x), static_cast<float>(m.y));
        }
    }
    return points;
}

}  // namespace ergbd::rig
