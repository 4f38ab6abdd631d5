// The comparison with ESL: one simulated case end to end, and its table against the scores it holds.

#include <algorithm>
#include <optional>
#include <sstream>

#include <unistd.h>

#include <gtest/gtest.h>

#include "ergbd/compare/compare.hpp"
#include "ergbd/io/errors.hpp"
#include "ergbd/sim/output.hpp"
#include "ergbd/sim/scene.hpp"
#include "test_support.hpp"

namespace ergbd::compare {
namespace {

std::vector<std::string> cells_of(const std::string& line, char separator) {
    std::vector<std::string> cells;
    std::stringstream in(line);
    for (std::string cell; std::getline(in, cell, separator);) cells.push_back(cell);
    return cells;
}

class ComparePlane : public test::ScratchDir {
protected:
    // 3.3 scans of M3L45 on a plane at 700 mm, compared once for every test of the suite.
    // ctest runs each test in a process of its own, several at once: a folder per process.
    static void SetUpTestSuite() {
        const auto dir =
            std::filesystem::temp_directory_path() / ("ergbd_test_ComparePlane_" + std::to_string(getpid()));
        std::filesystem::remove_all(dir);
        const pattern::Sequence seq = pattern::make_sequence(pattern::parse_sequence_name("M3L45"));
        sim::SimulationOptions so;
        so.duration_s = 1e-6 * (static_cast<double>(so.first_scan_us) + 3.3 * static_cast<double>(seq.duration_us));
        sim::simulate_to_directory(sim::builtin_scene("plane", 700), rig::default_rig(), seq, so, dir);
        try {
            case_ = compare_folder(dir, "plane");
        } catch (const std::exception& e) {
            ADD_FAILURE() << "the comparison failed: " << e.what();  // and every test below with it
        }
        std::filesystem::remove_all(dir);
    }
    static void TearDownTestSuite() { case_.reset(); }
    static inline std::optional<CaseResult> case_;
};

TEST_F(ComparePlane, BothMethodsRecoverThePlaneAndErgbdIsTheMoreAccurate) {
    ASSERT_TRUE(case_);
    const CaseResult& c = *case_;
    EXPECT_EQ(c.sequence.rfind("M3L45", 0), 0u) << c.sequence;
    EXPECT_FALSE(c.dynamic);
    EXPECT_GE(c.scan, 1);
    // ESL: most lit pixels within 1% of the plane (its refinement and regularisation lift ESL-init's fill rate), the
    // median error a few millimetres.
    EXPECT_GT(c.esl.depth.fill_rate, 0.75);
    EXPECT_GT(c.esl.depth.fill_rate, c.esl_init.depth.fill_rate);
    EXPECT_LT(c.esl.depth.median_abs_mm, 0.01 * 700);
    // E-RGB-D to its floors, and at least as good as ESL on every measure the paper's table has.
    EXPECT_LT(c.ergbd.depth.rmse_mm, 0.01 * c.ergbd.depth.mean_gt_mm);
    EXPECT_GT(c.ergbd.depth.fill_rate, 0.85);
    EXPECT_LE(c.ergbd.depth.rmse_mm, 1.1 * c.esl.depth.rmse_mm);
    EXPECT_GE(c.ergbd.depth.fill_rate, 0.95 * c.esl.depth.fill_rate);
}

TEST_F(ComparePlane, EslsOwnProtocolDropsOnlyWhatLiesOutsideTwentyToOneHundredTwentyCentimetres) {
    ASSERT_TRUE(case_);
    // The plane at 700 mm is inside the window: every pixel with both depths near it is kept, and only the outliers
    // beyond the window go, so the RMSE cannot grow and the fill rate (within 1% of the mean) stays.
    for (const MethodScore* m : {&case_->ergbd, &case_->esl_init, &case_->esl}) {
        const eval::DepthMetrics& all = m->depth;
        const eval::DepthMetrics& own = m->depth_esl_protocol;
        EXPECT_LE(own.rmse_mm, all.rmse_mm + 1e-9);
        EXPECT_LE(own.compared, all.compared);
        EXPECT_EQ(own.lit, all.lit);
        EXPECT_DOUBLE_EQ(own.fill_rate, all.fill_rate);
        // What is compared: the estimates inside the window where the truth is too, counted here independently.
        std::size_t inside = 0;
        for (int y = 0; y < m->depth_map.rows; ++y) {
            for (int x = 0; x < m->depth_map.cols; ++x) {
                const float z = m->depth_map(y, x), t = case_->truth.depth(y, x);
                inside += z > 200 && z < 1200 && t > 200 && t < 1200;
            }
        }
        EXPECT_EQ(own.compared, inside);
    }
}

TEST_F(ComparePlane, TheTablesHoldOneRowPerCaseWithItsScores) {
    ASSERT_TRUE(case_);
    const CaseResult& c = *case_;
    const std::string csv = table_csv({c, c});
    const auto lines = cells_of(csv, '\n');
    ASSERT_EQ(lines.size(), 3u);  // the header and two rows
    const auto header = cells_of(lines[0], ',');
    const auto row = cells_of(lines[1], ',');
    ASSERT_EQ(row.size(), header.size());
    const auto column = [&](const std::string& name) {
        const auto at = std::find(header.begin(), header.end(), name);
        EXPECT_NE(at, header.end()) << name;
        return row[static_cast<std::size_t>(at - header.begin())];
    };
    EXPECT_EQ(column("scene"), "plane");
    EXPECT_NEAR(std::stod(column("depth RMSE E-RGB-D (mm)")), c.ergbd.depth.rmse_mm, 0.005);
    EXPECT_NEAR(std::stod(column("fill ESL (%)")), 100 * c.esl.depth.fill_rate, 0.05);
    EXPECT_NEAR(std::stod(column("depth RMSE ESL within 20-120 cm (mm)")), c.esl.depth_esl_protocol.rmse_mm, 0.005);
    const double ratio = c.esl.ms_per_frame / c.ergbd.ms_per_frame;
    EXPECT_NEAR(std::stod(column("ESL / E-RGB-D time")), ratio, 0.5);
    const std::string md = table_markdown({c});
    EXPECT_NE(md.find("| plane | " + c.sequence + " |"), std::string::npos) << md;
    EXPECT_EQ(std::count(md.begin(), md.end(), '\n'), 3);  // header, rule, the row
    // The picture: ground truth, colour, the three depths, two error maps.
    EXPECT_EQ(picture_grid({c, c}).cols, 7 * c.truth.depth.cols);
    EXPECT_EQ(picture_grid({c, c}).rows, 2 * picture_grid({c}).rows);
}

TEST_F(ComparePlane, AFolderWithoutWhatItNeedsIsRefusedNamingTheFile) {
    try {
        static_cast<void>(compare_folder(dir_, "empty"));
        ADD_FAILURE() << "an empty folder was compared";
    } catch (const FileError& e) {
        EXPECT_NE(std::string(e.what()).find("rig.yaml"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace ergbd::compare
