// The rig model: lenses, pose, and the rig file.

#include <fstream>
#include <functional>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "ergbd/colour/srgb.hpp"
#include "ergbd/io/errors.hpp"
#include "ergbd/rig/rig.hpp"
#include "test_support.hpp"

namespace ergbd::rig {
namespace {

// Both devices' sizes, intrinsics and distortion, and the pose (T to `t_tolerance` mm).
void expect_same_geometry(const Rig& a, const Rig& b, double t_tolerance) {
    for (const auto& [x, y] : {std::pair{&a.camera, &b.camera}, std::pair{&a.projector, &b.projector}}) {
        EXPECT_EQ(x->width, y->width);
        EXPECT_EQ(x->height, y->height);
        EXPECT_DOUBLE_EQ(x->fx, y->fx);
        EXPECT_DOUBLE_EQ(x->fy, y->fy);
        EXPECT_DOUBLE_EQ(x->cx, y->cx);
        EXPECT_DOUBLE_EQ(x->cy, y->cy);
        EXPECT_EQ(x->dist, y->dist);
    }
    EXPECT_NEAR((a.R - b.R).norm(), 0.0, 1e-12);
    EXPECT_NEAR((a.T - b.T).norm(), 0.0, t_tolerance);
}

TEST(Intrinsics, RayThenProjectReturnsThePixel) {
    const Rig rig = default_rig();
    for (const Intrinsics* k : {&rig.camera, &rig.projector}) {
        for (double u : {0.0, 100.5, k->cx, k->width - 1.0}) {
            for (double v : {0.0, 77.25, k->cy, k->height - 1.0}) {
                const Eigen::Vector3d ray = k->ray(u, v);
                const Eigen::Vector2d back = k->project(ray * 750.0);
                EXPECT_NEAR(back.x(), u, 1e-6);
                EXPECT_NEAR(back.y(), v, 1e-6);
            }
        }
    }
}

TEST(Intrinsics, DistortionIsOpenCvs) {
    Intrinsics k{100, 100, 50, 50, 50, 50, {0.1, 0.01, 0.001, 0.002, 0.0005}};
    // x' = x (1 + k1 r2 + k2 r4 + k3 r6) + 2 p1 x y + p2 (r2 + 2 x2), worked out by hand at (0.3, -0.2).
    const double x = 0.3, y = -0.2, r2 = 0.13;
    const double radial = 1 + 0.1 * r2 + 0.01 * r2 * r2 + 0.0005 * r2 * r2 * r2;
    const Eigen::Vector2d d = k.distort({x, y});
    EXPECT_NEAR(d.x(), x * radial + 2 * 0.001 * x * y + 0.002 * (r2 + 2 * x * x), 1e-15);
    EXPECT_NEAR(d.y(), y * radial + 0.001 * (r2 + 2 * y * y) + 2 * 0.002 * x * y, 1e-15);
}

TEST(DefaultRig, BaselineAndConvergenceAsDescribed) {
    const Rig rig = default_rig();
    EXPECT_NEAR(rig.baseline_mm(), 120.0, 1e-9);
    EXPECT_NEAR((rig.projector_center() - Eigen::Vector3d(120, 0, 0)).norm(), 0.0, 1e-9);
    // The projector's optical axis passes through the camera's axis 600 mm ahead.
    const Eigen::Vector3d in_projector = rig.R * Eigen::Vector3d(0, 0, 600) + rig.T;
    EXPECT_NEAR(in_projector.x(), 0.0, 1e-9);
    EXPECT_NEAR(in_projector.y(), 0.0, 1e-9);
    EXPECT_EQ(rig.camera.width, 640);
    EXPECT_EQ(rig.projector.width, 1824);
}

class RigFiles : public test::ScratchDir {};

TEST_F(RigFiles, SaveThenLoadGivesTheSameRig) {
    const Rig rig = default_rig();
    save_rig(rig, path("rig.yaml"));
    const Rig back = load_rig(path("rig.yaml"));
    expect_same_geometry(back, rig, 1e-12);
    EXPECT_EQ(back.led_power, rig.led_power);
    EXPECT_FALSE(back.colour.matrix.has_value());
}

TEST_F(RigFiles, AFittedColourResponseComesBackAndGivesTheColourItEncodes) {
    Rig rig = default_rig();
    rig.colour.gain = {0.4, 0.5, 0.6};
    // sRGB red = 0.1 + 0.5 x (one ON event to red, none to green or blue: combination 16); green = 0.3 x (red's
    // first delay on its knot at 256 us, the seventh); blue = 0.2 constant.
    std::array<colour::Features, 3> m{};
    m[0][16] = 0.5;
    m[0][colour::kFeatures - 1] = 0.1;
    m[1][colour::kCountCombinations + 6] = 0.3;
    m[2][colour::kFeatures - 1] = 0.2;
    rig.colour.matrix = m;
    rig.colour.reference_irradiance = 2.5;
    save_rig(rig, path("rig.yaml"));
    const Rig back = load_rig(path("rig.yaml"));
    EXPECT_EQ(back.colour.gain, rig.colour.gain);
    EXPECT_EQ(back.colour.reference_irradiance, 2.5);
    ASSERT_TRUE(back.colour.matrix.has_value());
    EXPECT_EQ(*back.colour.matrix, m);
    colour::PixelAnswer a;
    a.add(0, true, 256);  // one ON event to red, 256 us after the onset
    const auto rgb = back.colour.rgb(a);
    EXPECT_NEAR(rgb[0], colour::srgb_to_linear(0.6), 1e-6);
    EXPECT_NEAR(rgb[1], colour::srgb_to_linear(0.3), 1e-6);
    EXPECT_NEAR(rgb[2], colour::srgb_to_linear(0.2), 1e-6);

    std::string text;
    {
        std::ifstream in(path("rig.yaml"));
        text.assign(std::istreambuf_iterator<char>(in), {});
    }
    std::ofstream(path("spoilt.yaml")) << text.substr(0, text.find("colour_matrix"))
                                       << "colour_matrix: !!opencv-matrix\n"
                                          "   rows: 1\n   cols: 2\n   dt: d\n   data: [ 1., 2. ]\n";
    try {
        static_cast<void>(load_rig(path("spoilt.yaml")));
        FAIL();
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find(
                      fmt::format("'colour_matrix' holds 2 numbers: expected 3 x {}", colour::kFeatures)),
                  std::string::npos)
            << e.what();
    }
    // A response of the earlier shape (3 x 74: a delay and its square) is told to be fitted again.
    std::string earlier = "colour_matrix: !!opencv-matrix\n   rows: 3\n   cols: 74\n   dt: d\n   data: [ 0.";
    for (int i = 1; i < 3 * 74; ++i) earlier += ", 0.";
    std::ofstream(path("earlier.yaml")) << text.substr(0, text.find("colour_matrix")) << earlier << " ]\n";
    try {
        static_cast<void>(load_rig(path("earlier.yaml")));
        FAIL();
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("holds 222 numbers"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("fit the colour again with ergbd calibrate-color"), std::string::npos)
            << e.what();
    }
}

TEST_F(RigFiles, CentimetreFilesAreScaledToMillimetres) {
    std::ofstream(path("esl.yaml")) << R"(%YAML:1.0
---
units: cm
cam_size: [640, 480]
cam_K: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 800., 0., 320., 0., 800., 240., 0., 0., 1. ]
proj_size: [1824, 1140]
proj_K: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 2000., 0., 912., 0., 2000., 570., 0., 0., 1. ]
R: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]
T: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ -12., 0., 0. ]
)";
    const Rig rig = load_rig(path("esl.yaml"));
    EXPECT_DOUBLE_EQ(rig.T.x(), -120.0);
    EXPECT_DOUBLE_EQ(rig.camera.cx, 320.0);
    EXPECT_EQ(rig.camera.dist, (std::array<double, 5>{}));
}

TEST_F(RigFiles, AnEslCalibrationFileGivesTheSameRigInMillimetres) {
    // ESL's calib.yaml layout: OpenCV matrices under the same keys, the sizes as numpy shapes ([rows, cols]), T in
    // centimetres without a units key, and the reprojection error written twice under one key.
    const Rig truth = default_rig();
    const auto matrix = [](int rows, int cols, const std::vector<double>& v) {
        std::string s = fmt::format("!!opencv-matrix\n   rows: {}\n   cols: {}\n   dt: d\n   data: [ ", rows, cols);
        for (std::size_t i = 0; i < v.size(); ++i) s += fmt::format("{}{:.17g}", i ? ", " : "", v[i]);
        return s + " ]\n";
    };
    const auto K = [](const Intrinsics& k) { return std::vector<double>{k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1}; };
    std::vector<double> R, T;
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) R.push_back(truth.R(r, c));
        T.push_back(truth.T(r) / 10.0);  // cm
    }
    std::ofstream(path("calib.yaml"))
        << "%YAML:1.0\n---\n"
        << "img_shape: " << matrix(2, 1, {double(truth.camera.height), double(truth.camera.width)}) << "rms: 2.5e-01\n"
        << "cam_K: " << matrix(3, 3, K(truth.camera))
        << "cam_kc: " << matrix(1, 5, {truth.camera.dist.begin(), truth.camera.dist.end()})
        << "proj_shape: " << matrix(2, 1, {double(truth.projector.height), double(truth.projector.width)})
        << "rms: 2.5e-01\n"
        << "proj_K: " << matrix(3, 3, K(truth.projector))
        << "proj_kc: " << matrix(1, 5, {truth.projector.dist.begin(), truth.projector.dist.end()})
        << "R: " << matrix(3, 3, R) << "T: " << matrix(3, 1, T) << "alpha: 5.0e-01\n";
    const Rig rig = load_rig(path("calib.yaml"));
    EXPECT_EQ(rig.camera.width, 640);
    EXPECT_EQ(rig.camera.height, 480);
    expect_same_geometry(rig, truth, 1e-9);  // T through centimetres
    EXPECT_NEAR(rig.baseline_mm(), truth.baseline_mm(), 1e-9);
}

TEST_F(RigFiles, RosCameraInfoGivesTheCameraAndBadOnesAreNamed) {
    std::ofstream(path("camera.yaml")) << R"(image_width: 640
image_height: 480
camera_name: event_camera
camera_matrix:
  rows: 3
  cols: 3
  data: [801.5, 0, 318.25, 0, 799.75, 241.5, 0, 0, 1]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [-0.08, 0.02, 0.001, -0.002, 0]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]
projection_matrix:
  rows: 3
  cols: 4
  data: [801.5, 0, 318.25, 0, 0, 799.75, 241.5, 0, 0, 0, 1, 0]
)";
    const Intrinsics k = load_camera_info(path("camera.yaml"));
    EXPECT_EQ(k.width, 640);
    EXPECT_EQ(k.height, 480);
    EXPECT_DOUBLE_EQ(k.fx, 801.5);
    EXPECT_DOUBLE_EQ(k.fy, 799.75);
    EXPECT_DOUBLE_EQ(k.cx, 318.25);
    EXPECT_DOUBLE_EQ(k.cy, 241.5);
    EXPECT_EQ(k.dist, (std::array<double, 5>{-0.08, 0.02, 0.001, -0.002, 0}));

    const auto message_of = [&](const std::string& text) -> std::string {
        std::ofstream(path("bad.yaml")) << text;
        try {
            static_cast<void>(load_camera_info(path("bad.yaml")));
        } catch (const std::exception& e) {
            return e.what();
        }
        return "";
    };
    EXPECT_NE(message_of("image_width: 640\nimage_height: 480\ncamera_matrix: {data: [1, 0]}\n").find("camera_matrix"),
              std::string::npos);
    EXPECT_NE(message_of("image_height: 480\n").find("image_width"), std::string::npos);
    EXPECT_NE(message_of("image_width: 640\nimage_height: 480\ncamera_matrix: {data: [800, 0, 320, 0, 800, 240, 0, "
                         "0, 1]}\ndistortion_model: equidistant\n")
                  .find("equidistant"),
              std::string::npos);
    EXPECT_NE(message_of("image_width: [\n").find("bad.yaml"), std::string::npos);
    EXPECT_THROW(static_cast<void>(load_camera_info(path("none.yaml"))), FileError);
}

TEST_F(RigFiles, RigsThatCannotBeAreRefusedByName) {
    // Each one number away from the default rig: a zero focal length, a size of 0, a reflection, no baseline.
    const auto message_of = [&](const std::function<void(Rig&)>& spoil) -> std::string {
        Rig rig = default_rig();
        spoil(rig);
        save_rig(rig, path("spoilt.yaml"));
        try {
            static_cast<void>(load_rig(path("spoilt.yaml")));
        } catch (const std::runtime_error& e) {
            return e.what();
        }
        return "";
    };
    EXPECT_NE(message_of([](Rig& r) { r.camera.fx = 0; }).find("camera's intrinsics"), std::string::npos);
    EXPECT_NE(message_of([](Rig& r) { r.projector.width = 0; }).find("'proj_size' holds 0"), std::string::npos);
    EXPECT_NE(message_of([](Rig& r) {
                  r.R(0, 0) = -r.R(0, 0);
                  r.R(1, 0) = -r.R(1, 0);
                  r.R(2, 0) = -r.R(2, 0);
              }).find("not a rotation"),
              std::string::npos);
    EXPECT_NE(message_of([](Rig& r) { r.T.setZero(); }).find("'T'"), std::string::npos);
    EXPECT_EQ(message_of([](Rig&) {}), "");
    // A matrix that declares more numbers than a rig has is refused before anything is allocated for it (the
    // fuzz target found 48 GB asked for).
    std::ofstream(path("huge.yaml")) << "%YAML:1.0\n---\ncam_size: [640, 480]\ncam_K: !!opencv-matrix\n   rows: "
                                        "200000\n   cols: 200000\n   dt: d\n   data: [ 1. ]\n";
    try {
        static_cast<void>(load_rig(path("huge.yaml")));
        FAIL();
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("at most 64 numbers"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("huge.yaml"), std::string::npos) << e.what();
    }
    // A size beyond int's range is refused before it is converted (the fuzz target, under UBSan).
    std::ofstream(path("wide.yaml"))
        << "%YAML:1.0\n---\nimg_shape: [ 1.3e21, 640. ]\ncam_K: [800, 0, 320, 0, 800, 240, 0, 0, 1]\n";
    try {
        static_cast<void>(load_rig(path("wide.yaml")));
        FAIL();
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("'img_shape' holds 1.3e+21"), std::string::npos) << e.what();
    }
}

TEST_F(RigFiles, MissingKeysAreNamed) {
    std::ofstream(path("bad.yaml")) << "%YAML:1.0\n---\ncam_size: [640, 480]\n";
    try {
        load_rig(path("bad.yaml"));
        FAIL();
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("'cam_K'"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace ergbd::rig
