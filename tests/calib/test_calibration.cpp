// Calibration from events: the simulator's calibration sets, whose true rig and exact centres are known.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include <opencv2/core/persistence.hpp>

#include <unistd.h>

#include "ergbd/calib/calibrate.hpp"
#include "ergbd/eval/depth_metrics.hpp"
#include "ergbd/io/writer.hpp"
#include "ergbd/reconstruct/reconstructor.hpp"
#include "ergbd/sim/calibration.hpp"
#include "test_support.hpp"

namespace ergbd::calib {
namespace {

// One simulated set of the size (10 poses, default conditions), detected once for the suite (ctest runs
// each test in a process of its own, hence the process id in the folder's name, and few tests).
class CalibrationSet : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        dir_ = new std::filesystem::path(std::filesystem::temp_directory_path() /
                                         ("ergbd_test_calibration_set_" + std::to_string(getpid())));
        std::filesystem::remove_all(*dir_);
        views_ = new std::vector<View>;
        try {
            sim::SimulationOptions o;
            o.duration_s = 0.03;  // 15 blink cycles
            set_ = new sim::CalibrationSet(
                sim::simulate_calibration_set(rig::CalibrationTarget{}, rig::default_rig(), 10, o, *dir_));
            for (const auto& file : set_->recordings) views_->push_back(detect_view(file, rig::CalibrationTarget{}));
        } catch (const std::exception& e) {
            setup_error_ = e.what();
        }
    }
    // A set that could not be made fails every test (gtest would skip them).
    void SetUp() override { ASSERT_EQ(views_->size(), 10u) << setup_error_; }
    static void TearDownTestSuite() {
        std::filesystem::remove_all(*dir_);
        delete views_;
        delete set_;
        delete dir_;
    }
    static std::filesystem::path* dir_;
    static sim::CalibrationSet* set_;
    static std::vector<View>* views_;
    static std::string setup_error_;
};
std::string CalibrationSet::setup_error_;
std::filesystem::path* CalibrationSet::dir_ = nullptr;
sim::CalibrationSet* CalibrationSet::set_ = nullptr;
std::vector<View>* CalibrationSet::views_ = nullptr;

double rms_error(const std::vector<cv::Point2f>& found, const std::vector<cv::Point2f>& truth, double& worst) {
    double sum = 0;
    worst = 0;
    for (std::size_t i = 0; i < found.size(); ++i) {
        const double e = cv::norm(found[i] - truth[i]);
        sum += e * e;
        worst = std::max(worst, e);
    }
    return std::sqrt(sum / static_cast<double>(found.size()));
}

TEST_F(CalibrationSet, DetectionFindsTheCentresTheSimulatorProjectedInOrder) {
    for (std::size_t i = 0; i < views_->size(); ++i) {
        const View& v = (*views_)[i];
        const sim::CalibrationViewTruth& truth = set_->views[i];
        ASSERT_TRUE(v.rejected.empty()) << v.name << ": " << v.rejected;
        ASSERT_EQ(v.leds.size(), truth.leds.size());
        ASSERT_EQ(v.circles.size(), truth.circles.size());
        // Each centre where its LED or circle centre projects, in the target's order (a centre of the wrong grid
        // point would be a grid pitch, 25 px or more, away).
        double worst = 0;
        EXPECT_LT(rms_error(v.leds, truth.leds, worst), 0.15) << v.name;
        EXPECT_LT(worst, 0.4) << v.name;
        EXPECT_LT(rms_error(v.circles, truth.circles, worst), 0.15) << v.name;
        EXPECT_LT(worst, 0.4) << v.name;
    }
}

TEST_F(CalibrationSet, RecoversTheTrueRigWithinTheFloorsAndWritesItWithTheErrorsPerView) {
    const Calibration c = calibrate(*views_, rig::CalibrationTarget{});
    const rig::Rig truth = rig::default_rig();
    EXPECT_LE(c.camera_rms, 0.2);
    EXPECT_LE(c.projector_rms, 0.3);
    const auto within = [](double value, double true_value, double share) {
        return std::abs(value - true_value) <= share * true_value;
    };
    EXPECT_TRUE(within(c.rig.camera.fx, truth.camera.fx, 0.005)) << c.rig.camera.fx;
    EXPECT_TRUE(within(c.rig.camera.fy, truth.camera.fy, 0.005)) << c.rig.camera.fy;
    EXPECT_TRUE(within(c.rig.projector.fx, truth.projector.fx, 0.005)) << c.rig.projector.fx;
    EXPECT_TRUE(within(c.rig.projector.fy, truth.projector.fy, 0.005)) << c.rig.projector.fy;
    EXPECT_TRUE(within(c.rig.baseline_mm(), truth.baseline_mm(), 0.005)) << c.rig.baseline_mm();
    const double rotation_deg = Eigen::AngleAxisd(c.rig.R * truth.R.transpose()).angle() * 180 / std::numbers::pi;
    EXPECT_LE(rotation_deg, 0.1);
    for (const View& v : c.views) {
        EXPECT_GT(v.camera_rms, 0) << v.name;
        EXPECT_LE(v.camera_rms, 0.2) << v.name;
        EXPECT_LE(v.projector_rms, 0.45) << v.name;
    }
    // The file: the rig as calibrated, and the errors per view.
    const auto path = *dir_ / "calibrated.yaml";
    save_calibration(c, path);
    const rig::Rig loaded = rig::load_rig(path);
    EXPECT_NEAR(loaded.camera.fx, c.rig.camera.fx, 1e-9);
    EXPECT_NEAR(loaded.projector.cy, c.rig.projector.cy, 1e-9);
    EXPECT_NEAR((loaded.T - c.rig.T).norm(), 0, 1e-9);
    cv::FileStorage fs(path.string(), cv::FileStorage::READ);
    const cv::FileNode block = fs["calibration"];
    EXPECT_NEAR(block["camera_rms_px"].real(), c.camera_rms, 1e-9);
    ASSERT_EQ(block["views"].size(), views_->size());
    EXPECT_EQ(block["views"][0]["name"].string(), "view_01.raw");
    EXPECT_NEAR(block["views"][0]["camera_rms_px"].real(), c.views[0].camera_rms, 1e-9);
}

TEST_F(CalibrationSet, DepthWithTheCalibratedRigIsWithinTwentyPercentOfTheTrueRigs) {
    const Calibration c = calibrate(*views_, rig::CalibrationTarget{});
    // A plane at 700 mm recorded with the true rig, reconstructed with each rig; the second scan, whose pixels did
    // not start at rest.
    const rig::Rig truth = rig::default_rig();
    const pattern::Sequence seq = pattern::make_sequence(pattern::parse_sequence_name("M3L45"));
    sim::SimulationOptions o;
    o.duration_s = 0.026;
    sim::Simulator s(sim::builtin_scene("plane", 700), truth, seq, o);
    std::vector<EventBatch> batches;
    EventBatch b;
    while (s.next(b)) batches.push_back(b);
    eval::GroundTruth gt;
    gt.depth = s.ground_truth().depth.clone();
    gt.lit = s.ground_truth().depth_pattern > 0;
    gt.visible = s.ground_truth().visible;
    const auto rmse_with = [&](const rig::Rig& rig) {
        reconstruct::Reconstructor rec(rig, {seq});
        for (const EventBatch& batch : batches) rec.push(batch);
        rec.finish();
        for (const frames::Frame& f : rec.take_frames()) {
            if (f.last_scan == 1) return eval::compare_depth(gt, f.depth).rmse_mm;
        }
        ADD_FAILURE() << "no second scan";
        return 0.0;
    };
    const double true_rmse = rmse_with(truth);
    const double calibrated_rmse = rmse_with(c.rig);
    EXPECT_GT(true_rmse, 0);
    EXPECT_LE(calibrated_rmse, 1.2 * true_rmse) << calibrated_rmse << " mm against " << true_rmse << " mm";
}

TEST_F(CalibrationSet, BadViewsAreSetAsideOrRefusedWithTheReason) {
    // Two LEDs of view 4 swapped (a grid read in the wrong order there): that view's error is far above the
    // others', it is set aside, and the rest still give the rig within the floors.
    std::vector<View> views = *views_;
    std::swap(views[3].leds[0], views[3].leds[11]);
    const Calibration c = calibrate(views, rig::CalibrationTarget{});
    EXPECT_NE(c.views[3].rejected.find("reprojection error"), std::string::npos) << c.views[3].rejected;
    for (std::size_t i = 0; i < c.views.size(); ++i) {
        if (i != 3) {
            EXPECT_TRUE(c.views[i].rejected.empty()) << c.views[i].name << ": " << c.views[i].rejected;
        }
    }
    EXPECT_LE(c.camera_rms, 0.2);
    EXPECT_LE(c.projector_rms, 0.3);
    EXPECT_NEAR(c.rig.baseline_mm(), rig::default_rig().baseline_mm(), 0.005 * rig::default_rig().baseline_mm());

    // Three views: one short of the minimum.
    const std::vector<View> three(views_->begin(), views_->begin() + 3);
    try {
        static_cast<void>(calibrate(three, rig::CalibrationTarget{}));
        FAIL();
    } catch (const CalibrationError& e) {
        EXPECT_NE(std::string(e.what()).find("3 of 3 views have both grids"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("at least 4"), std::string::npos) << e.what();
    }
    // A board said to have 7 rows of LEDs: found in no view, and each view says so.
    rig::CalibrationTarget wrong;
    wrong.led_rows = 7;
    const View v = detect_view(set_->recordings.front(), wrong);
    EXPECT_NE(v.rejected.find("LED grid 7x10 not found"), std::string::npos) << v.rejected;
    try {
        static_cast<void>(calibrate(std::vector<View>(5, v), wrong));
        FAIL();
    } catch (const CalibrationError& e) {
        EXPECT_NE(std::string(e.what()).find("view_01.raw: LED grid 7x10 not found"), std::string::npos) << e.what();
    }
}

class CalibrationInput : public test::ScratchDir {};

TEST_F(CalibrationInput, FrontoParallelPosesAreRefusedAsDegenerate) {
    // Boards turned towards the camera (tilt under a degree): the focal length cannot be told from the distance.
    sim::PoseRange flat;
    flat.min_tilt_deg = 0;
    flat.max_tilt_deg = 0.5;
    const rig::CalibrationTarget target;
    const auto poses = sim::calibration_poses(target, rig::default_rig(), 5, 3, flat);
    std::vector<View> views;
    for (std::size_t i = 0; i < poses.size(); ++i) {
        sim::SimulationOptions o;
        o.duration_s = 0.01;
        o.seed = 10 + i;
        const auto file = path("flat_" + std::to_string(i) + ".raw");
        sim::simulate_calibration_view(target, rig::default_rig(), poses[i], o, file);
        views.push_back(detect_view(file, target));
        ASSERT_TRUE(views.back().rejected.empty()) << views.back().rejected;
    }
    try {
        static_cast<void>(calibrate(views, target));
        FAIL();
    } catch (const CalibrationError& e) {
        EXPECT_NE(std::string(e.what()).find("degenerate poses: 0 of 5 views"), std::string::npos) << e.what();
    }
}

TEST_F(CalibrationInput, ARecordingWithoutTheTriggerIsRejectedSayingSo) {
    // Events but no trigger edges: the two grids' phases cannot be told apart.
    auto writer = open_writer(path("no_trigger.raw"), EventFormat::Evt2, {.geometry = {640, 480}});
    EventBatch batch;
    for (int i = 0; i < 1000; ++i) {
        batch.cd.push_back({static_cast<std::uint16_t>(i % 640), 10, 1, static_cast<timestamp_us>(10 * i)});
    }
    writer->write(batch);
    writer->close();
    const View v = detect_view(path("no_trigger.raw"), rig::CalibrationTarget{});
    EXPECT_NE(v.rejected.find("0 blink cycles"), std::string::npos) << v.rejected;
    EXPECT_NE(v.rejected.find("trigger"), std::string::npos) << v.rejected;
}

TEST(BlinkFrames, CountsCyclesNotEventsAndSplitsThePhasesByTheTrigger) {
    // Two cycles of 2000 us. Pixel (1, 0) fires three times in the circles' phase of the first cycle and once in
    // the second: it fired in both cycles. Pixel (2, 0) fires once in the LEDs' phase of the first.
    const rig::CalibrationTarget t;
    BlinkFrames frames(t, 4, 1);
    EventBatch b;
    b.triggers = {{1, 1000, 0}, {0, 1500, 0}, {1, 3000, 0}, {0, 3500, 0}};
    b.cd = {{1, 0, 1, 1200}, {1, 0, 1, 1250}, {1, 0, 1, 1300}, {2, 0, 1, 2200}, {1, 0, 1, 3300}, {3, 0, 0, 3400}};
    frames.add(b);
    EXPECT_EQ(frames.cycles(), 2);
    EXPECT_FLOAT_EQ(frames.circles()(0, 1), 1.0f);
    EXPECT_FLOAT_EQ(frames.leds()(0, 1), 0.0f);
    EXPECT_FLOAT_EQ(frames.leds()(0, 2), 0.5f);
    EXPECT_FLOAT_EQ(frames.circles()(0, 3), 0.0f);  // OFF events do not count
    EXPECT_DOUBLE_EQ(frames.median_cycle_us(), 2000);
}

}  // namespace
}  // namespace ergbd::calib
