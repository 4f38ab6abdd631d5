#pragma once
// The projector's light on the surface each pixel sees, from a frame's depth: what a colour must be divided by to
// be the surface's, not its lighting. A log pixel's first answer to a colour flash comes sooner the more light
// reaches it, so without this a wall twice as far reads darker (docs/reconstruction.md, "Colour: where it stands").
//
//     const frames::IrradianceMap light(rig);
//     const cv::Mat1f e = light(frame.depth);                       // cos(incidence) / r^2, 1/m^2; 0 unknown
//     frames::divide_irradiance(frame.colour, e, rig.colour.reference_irradiance);

#include <opencv2/core.hpp>

#include "ergbd/rig/rig.hpp"

namespace ergbd::frames {

class IrradianceMap {
public:
    /// Depth lies only where lines fell: a pixel's distance is taken from the nearest depth in its row (so that a
    /// depth edge stays one), its surface's slant from that depth smoothed over `spread_px` among the depths within 3%
    /// of the square's mean (so that a surface across a depth edge does not tilt it; the surface facing the camera
    /// where the pixel's own depth is not among them).
    explicit IrradianceMap(const rig::Rig& rig, int spread_px = 31);
    /// Per pixel, cos(incidence) / r^2 with r the distance to the projector in metres (a pinhole projector of
    /// uniform intensity, as the twin's); 0 where the frame has no depth at all.
    [[nodiscard]] cv::Mat1f operator()(const cv::Mat& depth_mm) const;

private:
    cv::Mat3f rays_;  // per pixel, the normalised camera ray (x, y, 1)
    cv::Vec3f projector_;
    int spread_px_;
};

/// Multiplies each colour (linear RGB, negative none) by reference / irradiance where the irradiance is known, the
/// factor bounded to [1/4, 4] (a depth gone wrong should not make a colour four times brighter).
void divide_irradiance(cv::Mat& colour, const cv::Mat1f& irradiance, double reference);

}  // namespace ergbd::frames
