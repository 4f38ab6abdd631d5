// Colour calibration: the chart's geometry, and the fitted response on simulated charts against X-Rite's values.

#include <gtest/gtest.h>

#include <unistd.h>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include "ergbd/calib/calibrate.hpp"
#include "ergbd/calib/colour.hpp"
#include "ergbd/calib/find_chart.hpp"
#include "ergbd/colour/colorchecker.hpp"
#include "ergbd/io/errors.hpp"
#include "ergbd/sim/output.hpp"
#include "ergbd/sim/scene.hpp"
#include "test_support.hpp"

namespace ergbd::calib {
namespace {

TEST(ColourChart, CornersPutEveryPatchWhereAFrontalChartHasIt) {
    // A chart seen square on: patch centres 50 px apart from (100, 100).
    const auto chart = chart_from_corners({cv::Point2d(100, 100), {350, 100}, {350, 250}, {100, 250}}, {640, 480}, 15);
    ASSERT_EQ(chart.size(), 24u);
    for (std::size_t p = 0; p < 24; ++p) {
        ASSERT_EQ(chart[p].pixels.size(), 225u);
        cv::Point2d mean(0, 0);
        for (const auto& q : chart[p].pixels) mean += cv::Point2d(q.x, q.y);
        mean /= 225.0;
        EXPECT_NEAR(mean.x, 100 + 50.0 * static_cast<double>(p % 6), 0.51) << p;
        EXPECT_NEAR(mean.y, 100 + 50.0 * static_cast<double>(p / 6), 0.51) << p;
        const auto& ref = colour::colorchecker_srgb()[p];
        EXPECT_EQ(chart[p].colour, cv::Vec3b(static_cast<std::uint8_t>(ref[2]), static_cast<std::uint8_t>(ref[1]),
                                             static_cast<std::uint8_t>(ref[0])));
    }
    // Seen at a slant, the patches follow the perspective: the chart's centre is where the diagonals of the corner
    // patches' quadrilateral cross, and also where those of the four patches around the centre cross (a projective
    // map keeps both), not at the corners' average.
    const std::array<cv::Point2d, 4> corners{cv::Point2d(100, 100), {400, 60}, {400, 300}, {100, 260}};
    const auto slanted = chart_from_corners(corners, {640, 480}, 5);
    const auto centre = [&](std::size_t p) {
        cv::Point2d m(0, 0);
        for (const auto& q : slanted[p].pixels) m += cv::Point2d(q.x, q.y);
        return m / static_cast<double>(slanted[p].pixels.size());
    };
    const auto crossing = [](cv::Point2d a, cv::Point2d b, cv::Point2d c, cv::Point2d d) {  // of lines ac and bd
        const cv::Point2d r = c - a, s = d - b;
        return a + r * ((b - a).cross(s) / r.cross(s));
    };
    const cv::Point2d outer = crossing(corners[0], corners[1], corners[2], corners[3]);
    const cv::Point2d inner = crossing(centre(8), centre(9), centre(15), centre(14));
    EXPECT_LT(cv::norm(outer - inner), 1.0) << outer << " " << inner;
    EXPECT_GT(cv::norm(outer - cv::Point2d(250, 180)), 10.0);  // the right side is nearer: not the average
}

TEST(ColourChart, CornersOutOfOrderOrAPatchOffTheImageAreRefused) {
    const auto refused = [](std::array<cv::Point2d, 4> corners, int side, const std::string& expected) {
        try {
            (void)chart_from_corners(corners, {640, 480}, side);
            ADD_FAILURE() << "accepted";
        } catch (const std::invalid_argument& e) {
            EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
        }
    };
    refused({cv::Point2d(100, 100), {100, 250}, {350, 250}, {350, 100}}, 15, "clockwise");  // anticlockwise
    refused({cv::Point2d(100, 100), {350, 250}, {350, 100}, {100, 250}}, 15, "clockwise");  // crossed
    refused({cv::Point2d(5, 100), {350, 100}, {350, 250}, {5, 250}}, 15, "leaves the 640 x 480 image");
    refused({cv::Point2d(100, 100), {110, 100}, {110, 104}, {100, 104}}, 15, "too little");
}

// Two simulated recordings of the chart (default conditions, M4L23, different seeds): fit on one, check on the other.
class SimulatedCharts : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        dir_ = new std::filesystem::path(std::filesystem::temp_directory_path() /
                                         ("ergbd_test_colour_charts_" + std::to_string(getpid())));
        std::filesystem::remove_all(*dir_);
        try {
            const auto sequence = pattern::make_sequence(pattern::parse_sequence_name("M4L23"));
            for (std::uint64_t seed : {1, 2}) {
                sim::SimulationOptions o;
                o.duration_s = 0.12;  // 6 scans
                o.seed = seed;
                sim::simulate_to_directory(sim::builtin_scene("colorchecker"), rig::default_rig(), sequence, o,
                                           *dir_ / fmt::format("seed{}", seed));
            }
        } catch (const std::exception& e) {
            setup_error_ = e.what();
        }
    }
    void SetUp() override { ASSERT_TRUE(setup_error_.empty()) << setup_error_; }
    static void TearDownTestSuite() {
        std::filesystem::remove_all(*dir_);
        delete dir_;
    }
    static std::filesystem::path recording(int seed) { return *dir_ / fmt::format("seed{}", seed) / "recording.raw"; }
    static std::filesystem::path* dir_;
    static std::string setup_error_;
};
std::filesystem::path* SimulatedCharts::dir_ = nullptr;
std::string SimulatedCharts::setup_error_;

std::vector<pattern::Sequence> m4l23() {
    return {pattern::make_sequence(pattern::parse_sequence_name("M4L23"))};
}

TEST_F(SimulatedCharts, TheChartIsFoundInTheEventsWhereTheGroundTruthShowsIt) {
    // From the recording alone, under M3L23's solid flashes (which light the whole chart; M4L23's lines only
    // stripes of it, refused): every patch's square within 3 px of the centre of that patch in the simulator's
    // albedo (black too, which fires too few events to be seen: the grid puts it), in reading order.
    const auto centre = [](const eval::Patch& p) {
        cv::Point2d c(0, 0);
        for (const auto& q : p.pixels) c += cv::Point2d(q.x, q.y);
        return c / static_cast<double>(p.pixels.size());
    };
    sim::SimulationOptions o;
    o.duration_s = 0.03;
    const auto flashes = *dir_ / "m3l23";
    sim::simulate_to_directory(sim::builtin_scene("colorchecker"), rig::default_rig(),
                               pattern::make_sequence(pattern::parse_sequence_name("M3L23")), o, flashes);
    const auto truth = chart_from_ground_truth(flashes);
    const auto found = find_chart(flashes / "recording.raw", {640, 480});
    ASSERT_EQ(found.size(), 24u);
    for (std::size_t p = 0; p < 24; ++p) {
        EXPECT_LT(cv::norm(centre(found[p]) - centre(truth[p])), 3.0) << colorchecker_name(p);
        EXPECT_EQ(found[p].colour, truth[p].colour);
    }
    EXPECT_THROW(static_cast<void>(find_chart(recording(1), {640, 480})), InputError);  // M4L23: stripes
    // A recording of no chart: refused, saying what it saw.
    try {
        static_cast<void>(find_chart(test::real_data("gen3_evt2_faery.raw"), {640, 480}));
        FAIL() << "found a chart in a recording of none";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("no colour checker found"), std::string::npos) << e.what();
    }
}

TEST_F(SimulatedCharts, TheFittedResponseBringsTheChartsColoursCloserOnAnotherRecording) {
    const auto chart = chart_from_ground_truth(*dir_ / "seed1");
    // The rig a user has (calibrated, not the simulator's), the chart from the ground truth: M4L23's lines light
    // stripes of it, too few to find it in the events (the test above).
    const ColourCalibration fit = calibrate_colour(recording(1), test::calibrated_rig(), m4l23(), chart, {});
    ASSERT_TRUE(fit.response.matrix.has_value());
    EXPECT_GE(fit.scans, 5u);

    rig::Rig calibrated = test::calibrated_rig();
    calibrated.colour = fit.response;
    const auto other_chart = chart_from_ground_truth(*dir_ / "seed2");
    const ColourCheck before = check_colour(recording(2), test::calibrated_rig(), m4l23(), other_chart, {});
    const ColourCheck after = check_colour(recording(2), calibrated, m4l23(), other_chart, {});
    ASSERT_EQ(after.patches.size(), 24u);
    // Against X-Rite's values (measured: CIEDE2000 24.7 -> 8.1, PSNR 9.1 -> 17.8 dB).
    EXPECT_LT(after.mean_delta_e, 0.5 * before.mean_delta_e);
    EXPECT_LT(after.mean_delta_e, 10.0);
    EXPECT_GT(after.psnr_db, before.psnr_db + 6.0);
    EXPECT_GT(after.psnr_db, 16.5);
}

TEST_F(SimulatedCharts, TheFitKnowsTheProjectorsLightOnTheChartFromItsDepth) {
    // The demo's sequence (colour masks, a dark gap: good depth on the dark chart): the light on the chart from the
    // frames' depth on its lines against the flat chart's cos / r^2 by hand (the true rig, the true depth).
    const auto seq = pattern::make_sequence(pattern::parse_sequence_name("M3L31-masks16-gap"));
    sim::SimulationOptions o;
    o.duration_s = 0.15;
    const auto dir = *dir_ / "masks";
    sim::simulate_to_directory(sim::builtin_scene("colorchecker"), rig::default_rig(), seq, o, dir);
    const auto chart = chart_from_ground_truth(dir);
    const ColourCalibration fit = calibrate_colour(dir / "recording.raw", test::calibrated_rig(), {seq}, chart, {});
    const cv::Mat depth = cv::imread((dir / "depth.tiff").string(), cv::IMREAD_UNCHANGED);
    const rig::Rig truth = rig::default_rig();
    double light = 0;
    std::size_t pixels = 0;
    for (const eval::Patch& p : chart) {
        for (const cv::Point& q : p.pixels) {
            const Eigen::Vector3d at = truth.camera.ray(q.x, q.y) * depth.at<float>(q);
            const Eigen::Vector3d to = truth.projector_center() - at;
            light += std::abs(to.normalized().z()) / (to.squaredNorm() * 1e-6);
            ++pixels;
        }
    }
    light /= static_cast<double>(pixels);
    EXPECT_NEAR(fit.response.reference_irradiance, light, 0.02 * light);
}

TEST_F(SimulatedCharts, AChartTheColourPatternsNeverLitIsRefusedByPatch) {
    // The chart's pixels from the ground truth, moved off the board into a corner the projector does not reach.
    auto chart = chart_from_ground_truth(*dir_ / "seed1");
    for (auto& q : chart[0].pixels) q = {q.x % 8, q.y % 8};
    try {
        (void)calibrate_colour(recording(1), test::calibrated_rig(), m4l23(), chart, {});
        ADD_FAILURE() << "calibrated";
    } catch (const CalibrationError& e) {
        EXPECT_NE(std::string(e.what()).find("patch 1 (dark skin)"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace ergbd::calib
