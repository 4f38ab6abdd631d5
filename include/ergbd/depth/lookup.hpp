#pragma once
// Depth by direct disparity lookup (the paper's section 4, with exact tables).
//
// Camera and projector are rectified as a stereo pair: both turned to face the same way with x along the baseline,
// so that a scene point has the same rectified row in both and its depth follows from the difference of rectified
// x. Two tables make an event's depth a read and a division:
//   - per camera pixel: its rectified (u, v) (lens distortion undone) and the camera-frame ray that turns a
//     rectified depth into a 3D point;
//   - per depth line and rectified row: the rectified x at which the line's image crosses that row. A projector
//     line is straight on the DMD but curved once the lens distortion and the rectifying rotation act on it; the
//     table follows the curve, so the lookup is exact where the paper's two-point line is not.
// Dot patterns get, per pattern and rectified row, the dots whose image covers that row.

#include <cstdint>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "ergbd/pattern/sequence.hpp"
#include "ergbd/rig/rig.hpp"

namespace ergbd::depth {

/// The rectified pair: a pinhole (f, cx, cy) in camera pixels shared by both devices; camera at the origin of the
/// rectified frame, projector at (baseline, 0, 0).
struct Rectification {
    Eigen::Matrix3d camera_to_rectified = Eigen::Matrix3d::Identity();
    Eigen::Matrix3d projector_to_rectified = Eigen::Matrix3d::Identity();
    double f = 0, cx = 0, cy = 0;
    double baseline = 0;  ///< mm, signed: negative when the projector is on the camera's left

    static Rectification from_rig(const rig::Rig& rig);
    /// Rectified image point of camera pixel coordinates (pixel centres at integers).
    [[nodiscard]] Eigen::Vector2d camera_point(const rig::Rig& rig, double x, double y) const;
    /// Rectified image point of a projector point (orthogonal DMD units).
    [[nodiscard]] Eigen::Vector2d projector_point(const rig::Rig& rig, double x, double y) const;
    /// Rectified depth from disparity u_camera - u_projector.
    [[nodiscard]] double depth(double disparity) const { return f * baseline / disparity; }
};

/// Depth limits the tagger keeps (everything else is an outlier or a wrong dot).
struct DepthRange {
    double min_mm = 300;  ///< the default rig's projector lights little nearer; dim pixels still answering a colour
                          ///< pattern into the first lines would otherwise pass as near points
    double max_mm = 5000;
};

class DepthLookup {
public:
    DepthLookup(const rig::Rig& rig, const pattern::Sequence& sequence, DepthRange range = {});

    [[nodiscard]] int width() const { return width_; }
    [[nodiscard]] int height() const { return height_; }
    [[nodiscard]] const Rectification& rectification() const { return rect_; }
    [[nodiscard]] bool lines() const { return !line_x_.empty(); }
    [[nodiscard]] int depth_patterns() const { return depth_patterns_; }

    /// Rectified (u, v) of camera pixel `index` (y * width + x). Eight bytes a pixel, so that the table stays in
    /// cache: an event's cost is mostly this read.
    [[nodiscard]] const Eigen::Vector2f& rectified(std::uint32_t index) const { return uv_[index]; }
    /// The camera-frame point at rectified depth 1 on the ray of rectified point (u, v).
    [[nodiscard]] Eigen::Vector3f ray(const Eigen::Vector2f& uv) const { return back_ * normalised(uv); }

    /// Rectified projector x of depth line k on this pixel's rectified row; NaN where the line does not reach it.
    [[nodiscard]] float line_x(int k, std::uint32_t index) const {
        const float r = uv_[index].y() - row0_;
        if (!(r >= 0)) return kNone;
        const auto row = static_cast<std::size_t>(r);
        if (row + 1 >= rows_) return kNone;
        const float* t = &line_x_[static_cast<std::size_t>(k) * rows_ + row];
        return t[0] + (r - static_cast<float>(row)) * (t[1] - t[0]);
    }
    /// Rectified projector x of the one dot of pattern k that can light this pixel within the depth range; NaN if
    /// none; `ambiguous` is set when more than one can.
    [[nodiscard]] float dot_x(int k, std::uint32_t index, bool& ambiguous) const;
    /// The camera-frame point seen by pixel `index` if the projector's rectified x there is `projector_x`; false if
    /// it is behind the rig or outside the depth range.
    [[nodiscard]] bool point(std::uint32_t index, float projector_x, Eigen::Vector3f& out) const {
        const Eigen::Vector2f& uv = uv_[index];
        const float z = fb_ / (uv.x() - projector_x);  // rectified depth
        if (!(z > 0)) return false;
        out = ray(uv) * z;
        return out.z() >= min_mm_ && out.z() <= max_mm_;
    }

    /// The camera-frame depth (Z) alone of that point, for what needs no more: the same value as point()'s out.z(),
    /// for a third of its arithmetic.
    [[nodiscard]] bool depth_z(std::uint32_t index, float projector_x, float& z_out) const {
        const Eigen::Vector2f& uv = uv_[index];
        const float z = fb_ / (uv.x() - projector_x);
        if (!(z > 0)) return false;
        z_out = back_.row(2).dot(normalised(uv)) * z;
        return z_out >= min_mm_ && z_out <= max_mm_;
    }

    static constexpr float kNone = std::numeric_limits<float>::quiet_NaN();

private:
    // The rectified point (u, v) at rectified depth 1.
    [[nodiscard]] Eigen::Vector3f normalised(const Eigen::Vector2f& uv) const {
        return {(uv.x() - cx_) * inv_f_, (uv.y() - cy_) * inv_f_, 1.0f};
    }
    int width_ = 0, height_ = 0;
    Rectification rect_;
    std::vector<Eigen::Vector2f> uv_;
    Eigen::Matrix3f back_ = Eigen::Matrix3f::Identity();  // rectified frame to camera frame
    float cx_ = 0, cy_ = 0, inv_f_ = 1;
    int depth_patterns_ = 0;
    float row0_ = 0;  // rectified v of table row 0
    std::size_t rows_ = 0;
    std::vector<float> line_x_;  // [line][row]
    // Dots: per pattern, per table row, the dots covering it (CSR).
    std::vector<std::uint32_t> dot_first_;  // [(pattern * rows_ + row)] + 1 entries
    std::vector<float> dot_u_;
    float fb_ = 0;
    float min_mm_ = 0, max_mm_ = 0;
};

}  // namespace ergbd::depth
