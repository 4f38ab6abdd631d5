// Scenes: motion against its equations, meshes from files, textures, the moving ball's per-scan ground truth and
// mains flicker.

#include <cmath>
#include <fstream>
#include <map>
#include <numbers>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "ergbd/colour/srgb.hpp"
#include "ergbd/sim/simulate.hpp"
#include "ergbd/sim/view.hpp"
#include "test_support.hpp"

namespace ergbd::sim {
namespace {

using test::small_rig;

TEST(Motion, ABallisticPathAndSpinFollowTheirEquations) {
    Motion m;
    m.velocity = {1000, -2000, 0};
    m.acceleration = {0, 9810, 0};
    m.spin = {0, 0, std::numbers::pi};  // half a turn a second
    m.pivot = {0, 0, 500};
    const double t = 0.2;
    const Eigen::Vector3d centre = m.at(t) * Eigen::Vector3d(0, 0, 500);
    EXPECT_NEAR(centre.x(), 200, 1e-9);
    EXPECT_NEAR(centre.y(), -400 + 0.5 * 9810 * 0.04, 1e-9);
    // A point 10 mm right of the pivot turns by 0.2 pi about z.
    const Eigen::Vector3d p = m.at(t) * Eigen::Vector3d(10, 0, 500) - centre;
    EXPECT_NEAR(p.x(), 10 * std::cos(0.2 * std::numbers::pi), 1e-9);
    EXPECT_NEAR(p.y(), 10 * std::sin(0.2 * std::numbers::pi), 1e-9);
}

TEST(Motion, KeyframesInterpolateAndHold) {
    Motion m;
    m.keyframes = {{0.1, {0, 0, 0}, {0, 0, 0}}, {0.3, {100, 0, -50}, {0, std::numbers::pi / 2, 0}}};
    EXPECT_TRUE(m.moves());
    EXPECT_NEAR((m.at(0.0) * Eigen::Vector3d(1, 2, 3) - Eigen::Vector3d(1, 2, 3)).norm(), 0, 1e-12);  // held
    const Eigen::Vector3d half = m.at(0.2) * Eigen::Vector3d::Zero();
    EXPECT_NEAR((half - Eigen::Vector3d(50, 0, -25)).norm(), 0, 1e-9);
    // Halfway, a quarter turn about y is an eighth: x -> (cos 45, 0, -sin 45).
    const Eigen::Vector3d x = m.at(0.2) * Eigen::Vector3d::UnitX() - half;
    EXPECT_NEAR(x.x(), std::sqrt(0.5), 1e-9);
    EXPECT_NEAR(x.z(), -std::sqrt(0.5), 1e-9);
    EXPECT_NEAR((m.at(5.0) * Eigen::Vector3d::Zero() - Eigen::Vector3d(100, 0, -50)).norm(), 0, 1e-9);
}

class SceneFiles : public test::ScratchDir {
protected:
    void write(const std::string& name, const std::string& text) { std::ofstream(path(name)) << text; }
};

// A unit cube in three formats; the scene scales it to 200 mm with its centre at 700 mm: its front face is at 600 mm.
TEST_F(SceneFiles, MeshesFromOffPlyAndObjFilesHaveTheirGeometry) {
    const double v[8][3] = {{-0.5, -0.5, -0.5}, {0.5, -0.5, -0.5}, {0.5, 0.5, -0.5}, {-0.5, 0.5, -0.5},
                            {-0.5, -0.5, 0.5},  {0.5, -0.5, 0.5},  {0.5, 0.5, 0.5},  {-0.5, 0.5, 0.5}};
    const int f[12][3] = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                          {2, 3, 7}, {2, 7, 6}, {1, 2, 6}, {1, 6, 5}, {0, 4, 7}, {0, 7, 3}};
    std::string off = "OFF\n8 12 0\n";
    std::string ply =
        "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\n"
        "element face 12\nproperty list uchar int vertex_indices\nend_header\n";
    std::string obj;
    for (const auto& p : v) {
        const std::string xyz = fmt::format("{} {} {}\n", p[0], p[1], p[2]);
        off += xyz;
        ply += xyz;
        obj += "v " + xyz;
    }
    for (const auto& t : f) {
        off += fmt::format("3 {} {} {}\n", t[0], t[1], t[2]);
        ply += fmt::format("3 {} {} {}\n", t[0], t[1], t[2]);
        obj += fmt::format("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    write("cube.off", off);
    write("cube.ply", ply);
    write("cube.obj", obj);
    for (const char* file : {"cube.off", "cube.ply", "cube.obj"}) {
        write("scene.yaml",
              fmt::format("objects:\n  - type: mesh\n    file: {}\n    scale: 200\n    center: [0, 0, 700]\n"
                          "    rotation_deg: [0, 0, 90]\n    albedo: [0.5, 0.5, 0.5]\n",
                          file));
        const Scene scene = load_scene(path("scene.yaml"));
        ASSERT_EQ(scene.objects.size(), 1u);
        EXPECT_EQ(scene.objects[0].triangles.size(), 12u) << file;
        const CameraView view = render_view(scene, rig::default_rig(), 1);
        EXPECT_NEAR(view.depth(240, 320), 600.0f, 1e-3f) << file;
        EXPECT_NEAR(view.depth(250, 300), 600.0f, 1e-3f) << file;
        EXPECT_EQ(view.depth(10, 10), 0.0f) << file;  // beside the cube: nothing
    }
}

TEST_F(SceneFiles, TexturesGiveTheirColourToThePixelsThatSeeThem) {
    // A 2 x 2 texture (sRGB) on a fronto-parallel plane; as the camera sees it: red top left, green top right, blue
    // bottom left, white bottom right.
    cv::Mat3b texture(2, 2);
    texture(0, 0) = {0, 0, 200};
    texture(0, 1) = {0, 200, 0};
    texture(1, 0) = {200, 0, 0};
    texture(1, 1) = {255, 255, 255};
    ASSERT_TRUE(cv::imwrite(path("checker.png").string(), texture));
    write("scene.yaml",
          "objects:\n  - type: plane\n    center: [0, 0, 600]\n    normal: [0, 0, -1]\n"
          "    size: [400, 300]\n    texture: checker.png\n");
    const Scene scene = load_scene(path("scene.yaml"));
    const rig::Rig rig = rig::default_rig();
    const CameraView view = render_view(scene, rig, 1);
    auto albedo_at = [&](double x, double y) {
        const Eigen::Vector2d uv = rig.camera.project({x, y, 600});
        return view.albedo(static_cast<int>(std::lround(uv.y())), static_cast<int>(std::lround(uv.x())));
    };
    const float c200 = colour::srgb_to_linear({200, 0, 0}).x();
    const cv::Vec3f top_left = albedo_at(-100, -75);
    const cv::Vec3f top_right = albedo_at(100, -75);
    const cv::Vec3f bottom_left = albedo_at(-100, 75);
    const cv::Vec3f bottom_right = albedo_at(100, 75);
    // (Bilinear lookup at the pixel's centre, a little off the texel's: a few thousandths.)
    EXPECT_NEAR(top_left[0], c200, 5e-3);  // red (channels are R, G, B)
    EXPECT_NEAR(top_left[1], 0, 5e-3);
    EXPECT_NEAR(top_right[1], c200, 5e-3);
    EXPECT_NEAR(bottom_left[2], c200, 5e-3);
    EXPECT_NEAR(bottom_right[0], 1, 5e-3);
    EXPECT_NEAR(bottom_right[2], 1, 5e-3);
}

TEST_F(SceneFiles, BadSceneFilesNameTheProblem) {
    write("bad.yaml", "objects:\n  - type: mesh\n    file: missing.off\n");
    try {
        (void)load_scene(path("bad.yaml"));
        FAIL() << "accepted a missing mesh";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("missing.off"), std::string::npos) << e.what();
    }
    write("bad.yaml", "objects:\n  - type: box\n    center: [0, 0, 600]\n    size: [1, 1, 1]\n    texture: t.png\n");
    try {
        (void)load_scene(path("bad.yaml"));
        FAIL() << "accepted a texture on a box";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("texture coordinates"), std::string::npos) << e.what();
    }
}

TEST(MovingScenes, EachScansGroundTruthHasTheBallWhereItsPathPutsIt) {
    const Scene scene = builtin_scene("ball", 600);
    const rig::Rig rig = small_rig(2);
    const pattern::Sequence seq = pattern::make_sequence(pattern::parse_sequence_name("M2L1"));
    SimulationOptions options;
    options.sensor = SensorModel::preset("ideal");
    options.render_step_us = 250;
    options.duration_s = 1e-6 * static_cast<double>(options.first_scan_us + 4 * seq.duration_us);
    Simulator sim(scene, rig, seq, options);
    const Object& ball = scene.objects[1];
    EventBatch batch;
    int checked = 0;
    double first_x = 0;
    double last_x = 0;
    while (sim.next(batch)) {
        int k = -1;
        const GroundTruth* gt = sim.scan_ground_truth(k);
        if (gt == nullptr) continue;
        // The truth is rendered at the middle of the render step holding the scan's middle.
        const double middle = 0.5 * static_cast<double>(sim.scan_start_us(k) + sim.scan_start_us(k + 1));
        const double t = (std::floor(middle / 250) + 0.5) * 250 * 1e-6;
        const Eigen::Vector2d expected = rig.camera.project(ball.motion.at(t) * ball.motion.pivot);
        double sx = 0;
        double sy = 0;
        double n = 0;
        for (int y = 0; y < gt->depth.rows; ++y) {
            for (int x = 0; x < gt->depth.cols; ++x) {
                if (gt->depth(y, x) > 0 && gt->depth(y, x) < 700) {  // the ball, before the wall at 800 mm
                    sx += x;
                    sy += y;
                    ++n;
                }
            }
        }
        ASSERT_GT(n, 1000) << k;
        EXPECT_NEAR(sx / n, expected.x(), 0.5) << "scan " << k;
        EXPECT_NEAR(sy / n, expected.y(), 0.5) << "scan " << k;
        if (checked == 0) first_x = sx / n;
        last_x = sx / n;
        ++checked;
    }
    EXPECT_EQ(checked, 4);
    EXPECT_GT(last_x - first_x, 1.0);  // it moved
}

TEST(MovingScenes, MainsFlickerMakesEventsInTheAmbientLightAtItsFrequency) {
    Scene scene = builtin_scene("plane", 600);
    scene.ambient = 0.5;  // a bright room, well above the pixels' dark floor
    const pattern::Sequence seq = pattern::make_sequence(pattern::parse_sequence_name("M2L1"));
    SimulationOptions options;
    options.sensor = SensorModel::preset("ideal");
    options.duration_s = 0.05;
    const rig::Rig rig = small_rig(10);
    auto on_events = [&](const Scene& s) {
        Simulator sim(s, rig, seq, options);
        EventBatch batch;
        std::map<timestamp_us, int> by_period;  // ON events of a pixel the line never lights, per 10 ms
        while (sim.next(batch)) {
            for (const auto& e : batch.cd) {
                if (e.x != 60 || e.y != 24 || e.p != 1) continue;
                ++by_period[e.t / 10'000];
                // While the light rises: 1 + d cos(2 pi f t) grows from 5 to 10 ms of each cycle (the ideal
                // sensor has no latency; the flicker is followed in steps of 500 us).
                EXPECT_GE(e.t % 10'000, 5'000) << e.t;
            }
        }
        EXPECT_EQ(sim.ground_truth().depth_pattern(24, 60), 0);
        return by_period;
    };
    EXPECT_TRUE(on_events(scene).empty());
    scene.flicker_hz = 100;
    scene.flicker_depth = 0.3;
    // Each cycle the ambient light swings by about ln(1.3 / 0.7) = 0.62 in log. The reference ends each fall
    // less than a threshold (0.25) above the lowest light and each rise less than one below the highest, and
    // moves a threshold per event: one or two ON events a cycle, the same in every cycle.
    const auto by_period = on_events(scene);
    ASSERT_EQ(by_period.size(), 5u);
    const int n = by_period.rbegin()->second;
    EXPECT_GE(n, 1);
    EXPECT_LE(n, 2);
    for (const auto& [period, count] : by_period) {
        if (period > 0) {
            EXPECT_EQ(count, n) << period;
        }
    }
}

TEST(MovingScenes, TheRoomLightSwitchedOnMakesEveryUnlitPixelFireItsStepOnce) {
    // The ambient from 0.05 to 0.5 at 20 ms: a pixel no line lights sees its log light rise once by at most ln 10
    // = 2.30 (the projector's black level adds to both), which the ideal sensor (threshold 0.25, no refractory
    // period or latency) answers with 8 or 9 ON events at once, and nothing before or after; within the 100 us
    // steps the change is followed in.
    Scene scene = builtin_scene("plane", 600);
    scene.ambient = 0.05;
    scene.ambient_changes = {{0.02, 0.5}};
    ASSERT_TRUE(scene.dynamic());
    SimulationOptions options;
    options.sensor = SensorModel::preset("ideal");
    options.duration_s = 0.04;
    Simulator sim(scene, small_rig(10), pattern::make_sequence(pattern::parse_sequence_name("M2L1")), options);
    ASSERT_EQ(sim.ground_truth().depth_pattern(24, 60), 0);
    EventBatch batch;
    std::vector<timestamp_us> on;
    int off = 0;
    while (sim.next(batch)) {
        for (const auto& e : batch.cd) {
            if (e.x != 60 || e.y != 24) continue;
            if (e.p == 1) on.push_back(e.t);
            off += e.p == 0;
        }
    }
    EXPECT_GE(on.size(), 8u);
    EXPECT_LE(on.size(), 9u);
    EXPECT_EQ(off, 0);
    for (const timestamp_us t : on) {
        EXPECT_GE(t, 20'000);
        EXPECT_LT(t, 20'100);
    }
}

TEST_F(SceneFiles, TheRoomsLightChangesAreReadAndCheckedFromAFile) {
    const std::string objects =
        "objects:\n  - type: plane\n    center: [0, 0, 600]\n    normal: [0, 0, -1]\n"
        "    size: [400, 300]\n";
    write("scene.yaml", "ambient: 0.02\nambient_changes: [{t_s: 1, ambient: 0.3}, {t_s: 2, ambient: 0.1}]\n" + objects);
    const Scene scene = load_scene(path("scene.yaml"));
    ASSERT_EQ(scene.ambient_changes.size(), 2u);
    EXPECT_DOUBLE_EQ(scene.ambient_factor(0.5), 1.0);
    EXPECT_DOUBLE_EQ(scene.ambient_factor(1.5), 15.0);
    EXPECT_DOUBLE_EQ(scene.ambient_factor(2.5), 5.0);
    write("bad.yaml", "ambient: 0.02\nambient_changes: [{t_s: 2, ambient: 0.3}, {t_s: 1, ambient: 0.1}]\n" + objects);
    try {
        (void)load_scene(path("bad.yaml"));
        FAIL() << "accepted changes out of time order";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("line 2: ambient_changes: expected changes in time order"),
                  std::string::npos)
            << e.what();
    }
    write("bad.yaml", "ambient: 0\nambient_changes: [{t_s: 1, ambient: 0.3}]\n" + objects);
    EXPECT_THROW((void)load_scene(path("bad.yaml")), std::runtime_error);
}

}  // namespace
}  // namespace ergbd::sim
