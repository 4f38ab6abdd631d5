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
