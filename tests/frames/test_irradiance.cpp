// The projector's light on each pixel's surface from a frame's sparse depth, against the geometry by hand.

#include <gtest/gtest.h>

#include "ergbd/frames/irradiance.hpp"

namespace ergbd::frames {
namespace {

// cos(incidence) / r^2 (1/m^2) of the plane z = z0 (facing the camera) at pixel (x, y), by hand.
double plane_light(const rig::Rig& rig, double z0, int x, int y) {
    const Eigen::Vector3d p = rig.camera.ray(x, y) * z0;
    const Eigen::Vector3d to = rig.projector_center() - p;
    const double r_m = to.norm() * 1e-3;
    return std::abs(to.normalized().z()) / (r_m * r_m);
}

TEST(Irradiance, APlanesLightFromDepthOnLinesAloneIsTheGeometrys) {
    // Depth only in columns 100, 115, ... 460 (lines), none to the left, right, top or bottom of them: every pixel
    // gets the light the plane's geometry gives, between the lines and beyond them.
    const rig::Rig rig = rig::default_rig();
    for (const double z0 : {500.0, 900.0}) {
        cv::Mat1f depth(rig.camera.height, rig.camera.width, 0.0f);
        for (int y = 40; y < 440; ++y) {
            for (int x = 100; x <= 460; x += 15) depth(y, x) = static_cast<float>(z0);
        }
        const cv::Mat1f light = IrradianceMap(rig)(depth);
        for (const cv::Point at :
             {cv::Point(320, 240), cv::Point(107, 100), cv::Point(20, 240), cv::Point(600, 10), cv::Point(460, 470)}) {
            EXPECT_NEAR(light(at), plane_light(rig, z0, at.x, at.y), 0.01 * plane_light(rig, z0, at.x, at.y))
                << z0 << " mm at " << at;
        }
    }
    // No depth at all: no light known.
    const cv::Mat1f none = IrradianceMap(rig)(cv::Mat1f(rig.camera.height, rig.camera.width, 0.0f));
    EXPECT_EQ(cv::countNonZero(none), 0);
}

TEST(Irradiance, AChartBeforeAFarWallKeepsItsOwnLightUpToItsEdges) {
    // A chart at 600 mm (columns 200-440, lines every 15 columns) before a wall at 900 mm (lines on both sides of
    // it): the chart's pixels within the smoothing's reach of the wall must still get the chart's light. The wall's
    // depth inside a chart pixel's box would tilt the chart's smoothed surface, and so its normal, by tens of
    // degrees long before it moved the smoothed depth at the pixel itself (1.4% of it for two lines).
    const rig::Rig rig = rig::default_rig();
    cv::Mat1f depth(rig.camera.height, rig.camera.width, 0.0f);
    for (int y = 0; y < rig.camera.height; ++y) {
        for (int x = 5; x < rig.camera.width; x += 15) depth(y, x) = x >= 200 && x <= 440 ? 600.0f : 900.0f;
    }
    const cv::Mat1f light = IrradianceMap(rig)(depth);
    for (const int x : {200, 203, 206, 210, 215, 220, 300, 420, 425, 430, 434, 437, 440}) {
        for (const int y : {100, 240, 400}) {
            EXPECT_NEAR(light(y, x), plane_light(rig, 600, x, y), 0.02 * plane_light(rig, 600, x, y))
                << "chart pixel (" << x << ", " << y << ")";
        }
    }
    // And the wall its own, away from the chart.
    for (const int x : {20, 100, 170, 470, 600}) {
        EXPECT_NEAR(light(240, x), plane_light(rig, 900, x, 240), 0.02 * plane_light(rig, 900, x, 240)) << x;
    }
}

TEST(Irradiance, AColourIsDividedByItsLightRelativeToTheReferenceWithinAFactorOfFour) {
    cv::Mat colour(1, 4, CV_32FC3, cv::Scalar(0.2, 0.1, 0.05));
    colour.at<cv::Vec3f>(0, 3) = {-1, -1, -1};  // none: stays none
    const cv::Mat1f light = (cv::Mat1f(1, 4) << 1.0f, 0.5f, 0.0f, 1.0f);
    divide_irradiance(colour, light, 2.0);
    EXPECT_EQ(colour.at<cv::Vec3f>(0, 0), cv::Vec3f(0.4f, 0.2f, 0.1f));   // half the reference's light: twice as bright
    EXPECT_EQ(colour.at<cv::Vec3f>(0, 1), cv::Vec3f(0.8f, 0.4f, 0.2f));   // a quarter: four times, the bound
    EXPECT_EQ(colour.at<cv::Vec3f>(0, 2), cv::Vec3f(0.2f, 0.1f, 0.05f));  // light unknown: as it was
    EXPECT_EQ(colour.at<cv::Vec3f>(0, 3), cv::Vec3f(-1, -1, -1));
    const cv::Mat before = colour.clone();
    divide_irradiance(colour, light, 0.0);  // no reference: nothing to divide by
    EXPECT_EQ(cv::norm(colour, before, cv::NORM_INF), 0.0);
}

}  // namespace
}  // namespace ergbd::frames
