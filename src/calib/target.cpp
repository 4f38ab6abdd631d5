#include "ergbd/calib/target.hpp"

#include "ergbd/pattern/dmd.hpp"

namespace ergbd::calib {

std::vector<cv::Point3f> Target::led_points() const {
    std::vector<cv::Point3f> points;
    for (int r = 0; r < led_rows; ++r) {
        for (int c = 0; c < led_cols; ++c) {
            points.emplace_back(static_cast<float>(c * led_pitch_mm), static_cast<float>(r * led_pitch_mm), 0.0f);
        }
    }
    return points;
}

std::vector<cv::Point2f> Target::circle_points() const {
    std::vector<cv::Point2f> points;
    const double cx = pattern::Dmd::kOrthoWidth / 2.0, cy = pattern::Dmd::kOrthoHeight / 2.0 + circle_offset_y;
    for (int r = 0; r < circle_rows; ++r) {
        for (int c = 0; c < circle_cols; ++c) {
            points.emplace_back(static_cast<float>(cx + (c - 0.5 * (circle_cols - 1)) * circle_pitch),
                                static_cast<float>(cy + (r - 0.5 * (circle_rows - 1)) * circle_pitch));
        }
    }
    return points;
}

}  // namespace ergbd::calib
