#pragma once
// Where a projector line falls on a fronto-parallel plane, seen by the camera: analytic, from the rig alone.

#include <cmath>
#include <functional>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "ergbd/pattern/dmd.hpp"
#include "ergbd/rig/rig.hpp"

namespace ergbd::sim::testing {

/// The camera column at which the line of orthogonal projector x `xp`, cast on the plane Z = depth, crosses camera
/// row v; NaN if it does not.
inline double predicted_column(const rig::Rig& rig, double xp, double depth, double v) {
    const Eigen::Matrix3d Rt = rig.R.transpose();
    const Eigen::Vector3d centre = rig.projector_center();
    std::vector<std::pair<double, double>> path;  // camera (v, u) along the line
    for (double yp = 0; yp <= pattern::Dmd::kOrthoHeight; yp += 0.5) {
        const Eigen::Vector3d dir = Rt * rig.projector.ray(xp, yp);
        const Eigen::Vector3d point = centre + dir * ((depth - centre.z()) / dir.z());
        const Eigen::Vector2d uv = rig.camera.project(point);
        path.emplace_back(uv.y(), uv.x());
    }
    for (std::size_t i = 1; i < path.size(); ++i) {
        const auto [v0, u0] = path[i - 1];
        const auto [v1, u1] = path[i];
        if ((v0 - v) * (v1 - v) <= 0 && v0 != v1) return u0 + (u1 - u0) * (v - v0) / (v1 - v0);
    }
    return std::nan("");
}

/// Checks every tenth camera row from 20 to 450 that the line crosses: `row_light(v)` gives the row's weighted sum
/// of columns and its total weight (light, or event counts), whose ratio must be within half a pixel of the
/// predicted column. Expects more than 30 such rows.
inline void expect_line_on_predicted_columns(const rig::Rig& rig, double xp, double depth,
                                             const std::function<std::pair<double, double>(int)>& row_light) {
    int rows = 0;
    for (int v = 20; v < 460; v += 10) {
        const double predicted = predicted_column(rig, xp, depth, v);
        if (std::isnan(predicted)) continue;
        const auto [sum, weight] = row_light(v);
        EXPECT_GT(weight, 0) << "row " << v;
        if (weight > 0) {
            EXPECT_NEAR(sum / weight, predicted, 0.5) << "row " << v;
        }
        ++rows;
    }
    EXPECT_GT(rows, 30);
}

}  // namespace ergbd::sim::testing
