// The simulator's view of a scene, against analytic geometry.

#include <algorithm>
#include <bit>
#include <cmath>

#include <gtest/gtest.h>

#include "ergbd/pattern/render.hpp"
#include "ergbd/sim/view.hpp"
#include "sim/line_geometry.hpp"

namespace ergbd::sim {
namespace {

// One rendering shared by the tests below: a plane 600 mm away under the default rig.
const CameraView& plane_view() {
    static const CameraView view = render_view(builtin_scene("plane", 600), rig::default_rig(), 3);
    return view;
}

TEST(CameraView, APlaneAtKnownDepthHasThatDepthEverywhere) {
    const CameraView& view = plane_view();
    for (int y = 0; y < view.height; y += 7) {
        for (int x = 0; x < view.width; x += 7) ASSERT_NEAR(view.depth(y, x), 600.0f, 1e-3f) << x << "," << y;
    }
    // The camera's and the projector's axes cross on the plane: its centre is the projector's principal point.
    const rig::Rig rig = rig::default_rig();
    const Eigen::Vector3d centre = rig.camera.ray(rig.camera.cx, rig.camera.cy) * 600.0;
    const Eigen::Vector2d p = rig.projector.project(rig.R * centre + rig.T);
    EXPECT_NEAR(p.x(), rig.projector.cx, 1e-6);
    EXPECT_NEAR(view.projector_x(240, 320),
                rig.projector.project(rig.R * (rig.camera.ray(320, 240) * 600.0) + rig.T).x(), 1e-2);
}

TEST(CameraView, ALineLandsOnTheCameraColumnTheGeometryPredicts) {
    const rig::Rig rig = rig::default_rig();
    const Scene scene = builtin_scene("plane", 600);
    pattern::SequenceSpec spec = pattern::parse_sequence_name("M2L1");
    spec.first_column = 480;
    spec.line_width = 3;
    const pattern::Sequence seq = pattern::make_sequence(spec);
    const std::vector<float> irradiance =
        pattern_irradiance(plane_view(), rig, scene, pattern::render_native(seq, 1), pattern::Led::White);
    // Predicted: the line's centre (orthogonal x) cast from the projector onto the plane, seen by the camera.
    // Measured: the centroid of the light above the ambient along each row.
    testing::expect_line_on_predicted_columns(rig, seq.lines[0].center_x(), 600.0, [&](int v) {
        double sum = 0;
        double weight = 0;
        for (int u = 0; u < 640; ++u) {
            const double lit = irradiance[static_cast<std::size_t>(v) * 640 + static_cast<std::size_t>(u)] - 0.015;
            if (lit > 0.01) {
                sum += u * lit;
                weight += lit;
            }
        }
        return std::pair{sum, weight};
    });
}

TEST(CameraView, AllPatternsAtOnceGiveEachPatternsLightBitForBit) {
    const rig::Rig rig = rig::default_rig();
    const Scene scene = builtin_scene("colorchecker", 600);
    const CameraView view = render_view(scene, rig, 2);
    const pattern::Sequence seq = pattern::make_sequence(pattern::parse_sequence_name("M4L23"));  // 70 states
    const int states = static_cast<int>(seq.patterns.size());
    PatternLights lights(view, rig, scene, states);
    std::vector<std::vector<float>> one_by_one;
    for (int p = 0; p < states; ++p) {
        const cv::Mat1b native = pattern::render_native(seq, p);
        lights.set_state(p, native, seq.patterns[static_cast<std::size_t>(p)].led);
        one_by_one.push_back(
            pattern_irradiance(view, rig, scene, native, seq.patterns[static_cast<std::size_t>(p)].led));
    }
    std::vector<float> light(static_cast<std::size_t>(states));
    int lit = 0;
    for (std::size_t i = 0; i < one_by_one.front().size(); i += 7) {
        lights.pixel(i, light.data());
        for (int p = 0; p < states; ++p) {
            ASSERT_EQ(light[static_cast<std::size_t>(p)], one_by_one[static_cast<std::size_t>(p)][i]) << i << " " << p;
        }
        lit += *std::max_element(light.begin() + 1, light.begin() + 24) > 2 * light[0];  // a red line over the ID
    }
    EXPECT_GT(lit, 1000);  // the comparison saw lit pixels
}

TEST(CameraView, ShadowsAndAmbient) {
    const rig::Rig rig = rig::default_rig();
    Scene scene = builtin_scene("spheres", 600);
    scene.ambient = 0.05;
    const CameraView view = render_view(scene, rig, 1);
    cv::Mat1b white(pattern::Dmd::kRows, pattern::Dmd::kColumns, static_cast<unsigned char>(255));
    const std::vector<float> lit = pattern_irradiance(view, rig, scene, white, pattern::Led::White);
    cv::Mat1b black(pattern::Dmd::kRows, pattern::Dmd::kColumns, static_cast<unsigned char>(0));
    const std::vector<float> dark = pattern_irradiance(view, rig, scene, black, pattern::Led::White);
    int shadowed = 0;
    for (int y = 0; y < view.height; ++y) {
        for (int x = 0; x < view.width; ++x) {
            const auto i = static_cast<std::size_t>(y) * 640 + static_cast<std::size_t>(x);
            const cv::Vec3f a = view.albedo(y, x);
            // Ambient alone: as white as the projector, times the surface's albedo as the sensor weighs colours.
            EXPECT_LE(dark[i], 0.05f * std::max({a[0], a[1], a[2]}) + 1e-6f);
            EXPECT_GE(lit[i], dark[i]);
            if (view.depth(y, x) > 0 && std::isnan(view.projector_x(y, x))) ++shadowed;
        }
    }
    EXPECT_GT(shadowed, 1000);  // the spheres shadow the wall (the projector is to the camera's right)
}

TEST(CameraView, TheProjectorsLightFollowsEachLedsCurrent) {
    // Each LED's part of the light scales with its current; the ambient part does not.
    const rig::Rig rig = rig::default_rig();
    Scene scene = builtin_scene("plane", 600);
    scene.ambient = 0.05;
    const cv::Mat1b white(pattern::Dmd::kRows, pattern::Dmd::kColumns, static_cast<unsigned char>(255));
    const cv::Mat1b black(pattern::Dmd::kRows, pattern::Dmd::kColumns, static_cast<unsigned char>(0));
    const auto dark = pattern_irradiance(plane_view(), rig, scene, black, pattern::Led::Off);
    for (const auto led : {pattern::Led::Red, pattern::Led::Green, pattern::Led::Blue}) {
        const auto full = pattern_irradiance(plane_view(), rig, scene, white, led);
        LedScale scale{1, 1, 1};
        scale[static_cast<std::size_t>(std::countr_zero(static_cast<unsigned>(led)))] = 0.25;  // its own LED only
        const auto dimmed = pattern_irradiance(plane_view(), rig, scene, white, led, scale);
        const auto other = pattern_irradiance(plane_view(), rig, scene, white, led, {0.25, 0.25, 0.25});
        for (std::size_t i = 0; i < full.size(); i += 97) {
            EXPECT_NEAR(dimmed[i] - dark[i], 0.25f * (full[i] - dark[i]), 1e-5f) << i;
            EXPECT_FLOAT_EQ(other[i], dimmed[i]) << i;
        }
    }
    // Through a sequence: led_current is read from the spec, as TI's GUI gives it.
    pattern::SequenceSpec spec = pattern::parse_sequence_name("M3L23");
    spec.led_current = std::array{26, 135, 65};
    const auto s = pattern::make_sequence(spec).led_scale();
    EXPECT_DOUBLE_EQ(s[0], 0.25);
    EXPECT_DOUBLE_EQ(s[2], 0.5);
}

// A moving view, re-traced only where a moving object passes, against a full render of the scene where it is then:
// the thrown ball (it shades the wall it passes before) and a box turned and carried by keyframes.
void expect_moving_view_is_the_full_render(const Scene& scene, int samples_per_side, const std::vector<double>& times) {
    const rig::Rig rig = rig::default_rig();
    MovingView moving(scene, rig, samples_per_side);
    std::vector<std::uint32_t> changed;
    std::size_t retraced = 0;
    for (const double t : times) {
        const CameraView& view = moving.at(t, changed);
        if (t != times.front()) retraced += changed.size();
        const CameraView full = render_view(scene.at(t), rig, samples_per_side);
        std::size_t differing = 0, shaded = 0;
        for (std::size_t k = 0; k < full.samples.size(); ++k) {
            const Sample& a = view.samples[k];
            const Sample& b = full.samples[k];
            differing += a.mirror != b.mirror || a.shade != b.shade || a.albedo != b.albedo;
            shaded += b.mirror < 0 && b.albedo[0] > 0;  // in a shadow, or facing away
        }
        // Embree's refitted tree may split an edge's tie otherwise than a fresh one: a handful of rays at most.
        EXPECT_LE(differing, full.samples.size() / 100000) << "t = " << t;
        EXPECT_GT(shaded, 100u);
        const double depth_error = cv::norm(view.depth, full.depth, cv::NORM_INF);
        EXPECT_LT(cv::countNonZero(cv::abs(view.depth - full.depth) > 1e-3f), 10) << "t = " << t << ", " << depth_error;
    }
    const std::size_t pixels = static_cast<std::size_t>(rig.camera.width) * static_cast<std::size_t>(rig.camera.height);
    EXPECT_GT(retraced, 0u);
    EXPECT_LT(retraced, pixels * (times.size() - 1) / 4);  // far fewer than a full render each time
}

TEST(MovingView, EqualsAFullRenderWhereverTheBallIs) {
    expect_moving_view_is_the_full_render(builtin_scene("ball", 600), 1, {0.0, 0.001, 0.002, 0.0105, 0.05, 0.1});
}

TEST(MovingView, EqualsAFullRenderOfAKeyframedTurningBox) {
    Scene scene = builtin_scene("plane", 800);
    Object box = make_box("box", {60, -20, 500}, {60, 40, 30}, {0.3f, 0.6f, 0.2f});
    box.motion.pivot = {60, -20, 500};
    box.motion.keyframes = {{0.0, {0, 0, 0}, {0, 0, 0}}, {0.1, {-80, 30, 50}, {0.3, 0.8, 0.2}}};
    scene.objects.push_back(std::move(box));
    expect_moving_view_is_the_full_render(scene, 2, {0.0, 0.004, 0.008, 0.03, 0.1, 0.2});
}

}  // namespace
}  // namespace ergbd::sim
