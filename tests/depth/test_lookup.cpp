// The direct disparity lookup against triangulation done independently, with OpenCV, on a distorted rig.

#include <gtest/gtest.h>

#include <random>

#include <opencv2/calib3d.hpp>

#include "ergbd/depth/lookup.hpp"

namespace ergbd::depth {
namespace {

rig::Rig distorted_rig() {
    rig::Rig r = rig::default_rig();
    r.camera.dist = {-0.25, 0.12, 0.001, -0.0015, -0.02};
    r.projector.dist = {0.08, -0.04, -0.001, 0.0008, 0.0};
    return r;
}

cv::Mat camera_matrix(const rig::Intrinsics& in) {
    return (cv::Mat_<double>(3, 3) << in.fx, 0, in.cx, 0, in.fy, in.cy, 0, 0, 1);
}

// OpenCV's answer: undistort both image points, triangulate with P1 = [I | 0], P2 = [R | T].
Eigen::Vector3d triangulate(const rig::Rig& r, const cv::Point2d& cam, const cv::Point2d& proj) {
    std::vector<cv::Point2d> c{cam}, p{proj}, cn, pn;
    cv::undistortPoints(c, cn, camera_matrix(r.camera),
                        cv::Mat(std::vector<double>(r.camera.dist.begin(), r.camera.dist.end())), cv::noArray(),
                        cv::noArray(), cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 50, 1e-12));
    cv::undistortPoints(p, pn, camera_matrix(r.projector),
                        cv::Mat(std::vector<double>(r.projector.dist.begin(), r.projector.dist.end())), cv::noArray(),
                        cv::noArray(), cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 50, 1e-12));
    cv::Mat P1 = cv::Mat::eye(3, 4, CV_64F), P2(3, 4, CV_64F);
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) P2.at<double>(i, j) = r.R(i, j);
        P2.at<double>(i, 3) = r.T(i);
    }
    cv::Mat X;
    cv::triangulatePoints(P1, P2, cn, pn, X);
    X.convertTo(X, CV_64F);
    return {X.at<double>(0) / X.at<double>(3), X.at<double>(1) / X.at<double>(3), X.at<double>(2) / X.at<double>(3)};
}

TEST(DepthLookup, MatchesOpenCvTriangulationOnADistortedRig) {
    const rig::Rig r = distorted_rig();
    const auto seq = pattern::make_sequence(pattern::parse_sequence_name("M3L45-wide"));
    const DepthLookup lookup(r, seq, {100, 10000});
    std::mt19937 rng(3);
    std::uniform_int_distribution<int> px(20, 619), py(20, 459), line(0, static_cast<int>(seq.lines.size()) - 1);
    int checked = 0;
    for (int trial = 0; trial < 2000 && checked < 200; ++trial) {
        const int x = px(rng), y = py(rng), k = line(rng);
        const auto index = static_cast<std::uint32_t>(y * r.camera.width + x);
        const float xp = lookup.line_x(k, index);
        Eigen::Vector3f p;
        if (std::isnan(xp) || !lookup.point(index, xp, p)) continue;
        // Where does this camera ray meet the projector's line? Its projector image must lie on the line.
        const Eigen::Vector2d in_projector = r.projector.project(r.R * p.cast<double>() + r.T);
        ASSERT_NEAR(in_projector.x(), seq.lines[static_cast<std::size_t>(k)].center_x(), 0.02) << x << "," << y;
        const Eigen::Vector3d cv_point = triangulate(r, {double(x), double(y)}, {in_projector.x(), in_projector.y()});
        EXPECT_LT((cv_point - p.cast<double>()).norm(), 2e-4 * cv_point.z()) << x << "," << y << " line " << k;
        ++checked;
    }
    EXPECT_GE(checked, 200);
}

TEST(DepthLookup, RectifiedRowsOfCameraAndProjectorAgree) {
    const rig::Rig r = distorted_rig();
    const Rectification rect = Rectification::from_rig(r);
    for (const Eigen::Vector3d& point :
         {Eigen::Vector3d(-150, 80, 600), Eigen::Vector3d(30, -120, 900), Eigen::Vector3d(200, 150, 1400)}) {
        const Eigen::Vector2d c = r.camera.project(point), p = r.projector.project(r.R * point + r.T);
        const Eigen::Vector2d rc = rect.camera_point(r, c.x(), c.y()), rp = rect.projector_point(r, p.x(), p.y());
        EXPECT_NEAR(rc.y(), rp.y(), 1e-6);
        // Rectified depth from the disparity; the camera-frame point has it along the rectified z axis.
        EXPECT_NEAR(rect.depth(rc.x() - rp.x()), (rect.camera_to_rectified * point).z(), 1e-6 * point.z());
    }
}

TEST(DepthLookup, DotsOutsideTheRangeOrAmbiguousAreNotGuessed) {
    const rig::Rig r = rig::default_rig();
    // M3D45 has one dot of each pattern per row of dots: within the default range (300 mm to 5 m) an event's
    // epipolar line meets at most one. Dots every 12 DMD units along a row (dot_pitch 12) put two dots of a pattern
    // on a row, 540 units apart: within a narrow range still one fits, within the default one often both.
    const auto m3d45 = pattern::make_sequence(pattern::parse_sequence_name("M3D45"));
    pattern::SequenceSpec dense_spec = pattern::parse_sequence_name("M3D45");
    dense_spec.dot_pitch = 12;
    const auto dense = pattern::make_sequence(dense_spec);
    const DepthLookup lookup(r, m3d45), narrow(r, dense, {580, 620}), wide(r, dense);
    int unique = 0, unique_narrow = 0, ambiguous = 0, ambiguous_wide = 0;
    for (std::uint32_t i = 0; i < 640u * 480u; i += 97) {
        for (int k = 0; k < 45; k += 4) {
            bool amb = false;
            unique += !std::isnan(lookup.dot_x(k, i, amb));
            ambiguous += amb;
            const float x = narrow.dot_x(k, i, amb);
            EXPECT_FALSE(amb);
            if (!std::isnan(x)) {
                Eigen::Vector3f p;
                ASSERT_TRUE(narrow.point(i, x, p));
                EXPECT_GE(p.z(), 580);
                EXPECT_LE(p.z(), 620);
                ++unique_narrow;
            }
            static_cast<void>(wide.dot_x(k, i, amb));
            ambiguous_wide += amb;
        }
    }
    EXPECT_GT(unique, 1000);
    EXPECT_LT(ambiguous, unique / 100);
    EXPECT_GT(unique_narrow, 100);
    EXPECT_GT(ambiguous_wide, 100);
}

TEST(DepthLookup, RejectsAnEmptyRange) {
    EXPECT_THROW(
        DepthLookup(rig::default_rig(), pattern::make_sequence(pattern::parse_sequence_name("M2L1")), {500, 400}),
        std::invalid_argument);
}

}  // namespace
}  // namespace ergbd::depth
