#include "ergbd/depth/lookup.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Geometry>

namespace ergbd::depth {

Rectification Rectification::from_rig(const rig::Rig& rig) {
    // Bouguet's construction: x along the baseline (pointing right in the camera image whichever side the projector
    // is on), y perpendicular to it and to the mean optical axis, z completing the frame.
    const Eigen::Vector3d c = rig.projector_center();
    if (c.norm() <= 0) throw std::invalid_argument("rig: camera and projector share their centre (baseline 0)");
    Eigen::Vector3d e1 = c.normalized();
    if (e1.x() < 0) e1 = -e1;
    const Eigen::Vector3d axis = (Eigen::Vector3d::UnitZ() + rig.R.transpose() * Eigen::Vector3d::UnitZ()).normalized();
    const Eigen::Vector3d e2 = axis.cross(e1).normalized();
    const Eigen::Vector3d e3 = e1.cross(e2);
    Rectification r;
    r.camera_to_rectified.row(0) = e1.transpose();
    r.camera_to_rectified.row(1) = e2.transpose();
    r.camera_to_rectified.row(2) = e3.transpose();
    r.projector_to_rectified = r.camera_to_rectified * rig.R.transpose();
    r.baseline = e1.dot(c);
    r.f = 0.5 * (rig.camera.fx + rig.camera.fy);
    r.cx = rig.camera.cx;
    r.cy = rig.camera.cy;
    return r;
}

namespace {
Eigen::Vector2d image_point(const Rectification& r, const Eigen::Vector3d& direction) {
    return {r.f * direction.x() / direction.z() + r.cx, r.f * direction.y() / direction.z() + r.cy};
}
}  // namespace

Eigen::Vector2d Rectification::camera_point(const rig::Rig& rig, double x, double y) const {
    return image_point(*this, camera_to_rectified * rig.camera.ray(x, y));
}

Eigen::Vector2d Rectification::projector_point(const rig::Rig& rig, double x, double y) const {
    return image_point(*this, projector_to_rectified * rig.projector.ray(x, y));
}

DepthLookup::DepthLookup(const rig::Rig& rig, const pattern::Sequence& sequence, DepthRange range)
    : width_(rig.camera.width), height_(rig.camera.height), rect_(Rectification::from_rig(rig)) {
    if (!(range.min_mm > 0 && range.max_mm > range.min_mm)) {
        throw std::invalid_argument("depth range: expected 0 < min < max (mm)");
    }
    min_mm_ = static_cast<float>(range.min_mm);
    max_mm_ = static_cast<float>(range.max_mm);
    fb_ = static_cast<float>(rect_.f * rect_.baseline);

    // Camera table.
    uv_.resize(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_));
    back_ = rect_.camera_to_rectified.transpose().cast<float>();
    cx_ = static_cast<float>(rect_.cx);
    cy_ = static_cast<float>(rect_.cy);
    inv_f_ = static_cast<float>(1.0 / rect_.f);
    double vmin = 1e300, vmax = -1e300;
    for (int y = 0; y < height_; ++y) {
        for (int x = 0; x < width_; ++x) {
            const Eigen::Vector2d p = rect_.camera_point(rig, x, y);
            uv_[static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(x)] =
                p.cast<float>();
            vmin = std::min(vmin, p.y());
            vmax = std::max(vmax, p.y());
        }
    }
    const int row0 = static_cast<int>(std::floor(vmin)) - 1;
    row0_ = static_cast<float>(row0);
    rows_ = static_cast<std::size_t>(static_cast<int>(std::ceil(vmax)) - row0 + 2);

    depth_patterns_ = static_cast<int>(std::max(sequence.lines.size(), sequence.dots.size()));
    const double proj_h = rig.projector.height;
    if (!sequence.lines.empty()) {
        // Follow each line's curve down the DMD in quarter rows and note where it crosses each table row.
        line_x_.assign(sequence.lines.size() * rows_, kNone);
        for (std::size_t k = 0; k < sequence.lines.size(); ++k) {
            const double x = sequence.lines[k].center_x();
            float* table = &line_x_[k * rows_];
            Eigen::Vector2d prev = rect_.projector_point(rig, x, 0);
            for (double y = 0.25; y <= proj_h + 1e-9; y += 0.25) {
                const Eigen::Vector2d cur = rect_.projector_point(rig, x, y);
                const double a = std::min(prev.y(), cur.y()) - row0, b = std::max(prev.y(), cur.y()) - row0;
                for (auto r = static_cast<long>(std::ceil(a)); r <= static_cast<long>(std::floor(b)); ++r) {
                    if (r < 0 || r >= static_cast<long>(rows_) || b == a) continue;
                    const double w = (static_cast<double>(r) + row0 - prev.y()) / (cur.y() - prev.y());
                    table[r] = static_cast<float>(prev.x() + w * (cur.x() - prev.x()));
                }
                prev = cur;
            }
        }
    }
    if (!sequence.dots.empty()) {
        // Each dot covers the rectified rows between the images of its top and bottom edge (and half a camera pixel
        // more, which a pixel's area adds).
        std::vector<std::vector<float>> lists(sequence.dots.size() * rows_);
        for (std::size_t k = 0; k < sequence.dots.size(); ++k) {
            for (const auto& dot : sequence.dots[k]) {
                const double half = dot.size / 2.0;
                const Eigen::Vector2d c = rect_.projector_point(rig, dot.center.x, dot.center.y);
                const double top = rect_.projector_point(rig, dot.center.x, dot.center.y - half).y();
                const double bottom = rect_.projector_point(rig, dot.center.x, dot.center.y + half).y();
                const double a = std::min(top, bottom) - 0.5 - row0, b = std::max(top, bottom) + 0.5 - row0;
                for (auto r = static_cast<long>(std::floor(a)); r <= static_cast<long>(std::floor(b)); ++r) {
                    if (r >= 0 && r < static_cast<long>(rows_)) {
                        lists[k * rows_ + static_cast<std::size_t>(r)].push_back(static_cast<float>(c.x()));
                    }
                }
            }
        }
        dot_first_.assign(lists.size() + 1, 0);
        for (std::size_t i = 0; i < lists.size(); ++i) {
            dot_first_[i + 1] = dot_first_[i] + static_cast<std::uint32_t>(lists[i].size());
            dot_u_.insert(dot_u_.end(), lists[i].begin(), lists[i].end());
        }
    }
}

float DepthLookup::dot_x(int k, std::uint32_t index, bool& ambiguous) const {
    ambiguous = false;
    const float r = uv_[index].y() - row0_;
    if (!(r >= 0) || dot_first_.empty() || static_cast<std::size_t>(r) >= rows_) return kNone;
    const std::size_t list = static_cast<std::size_t>(k) * rows_ + static_cast<std::size_t>(r);
    float found = kNone;
    int n = 0;
    for (std::uint32_t i = dot_first_[list]; i < dot_first_[list + 1]; ++i) {
        Eigen::Vector3f p;
        if (point(index, dot_u_[i], p)) {
            found = dot_u_[i];
            ++n;
        }
    }
    ambiguous = n > 1;
    return n == 1 ? found : kNone;
}

}  // namespace ergbd::depth
