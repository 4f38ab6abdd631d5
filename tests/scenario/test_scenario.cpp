// Policies judged in the twin: the scenarios as files, the LEDs' light a sequence uses, and the evaluation's figures
// against what the fixed runs and the geometry say they must be.

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include <fmt/format.h>

#include "ergbd/pattern/lightcrafter.hpp"
#include "ergbd/scenario/evaluation.hpp"
#include "test_support.hpp"

namespace ergbd::scenario {
namespace {

TEST(Scenarios, TheFiveBuiltInOnesAreTheIssuesWithTheirMetrics) {
    const std::vector<Scenario> all = builtin_scenarios();
    ASSERT_EQ(builtin_scenario_names(),
              (std::vector<std::string>{"ball", "room-light", "near-object", "power-drop", "colour"}));
    EXPECT_EQ(all[0].metric, Metric::MovingRmse);
    EXPECT_TRUE(all[0].make_scene().moves());
    EXPECT_EQ(all[1].metric, Metric::Fill);
    const sim::Scene room = all[1].make_scene();
    EXPECT_DOUBLE_EQ(room.ambient_factor(0.5), 1.0);
    EXPECT_DOUBLE_EQ(room.ambient_factor(1.5), 0.3 / room.ambient);
    EXPECT_EQ(all[2].metric, Metric::Fill);
    EXPECT_EQ(all[3].metric, Metric::FillAtBudget);
    EXPECT_DOUBLE_EQ(value_at(all[3].power, 0.5, 1), 1.0);
    EXPECT_DOUBLE_EQ(value_at(all[3].power, 1.5, 1), 0.15);
    EXPECT_EQ(all[4].metric, Metric::ColourCoverage);
    EXPECT_FALSE(all[4].make_scene().dynamic());
}

TEST(Scenarios, BadScenarioFilesNameTheProblem) {
    const auto refused = [](const std::string& yaml, const std::string& expected) {
        try {
            (void)parse_scenario(yaml, "s.yaml");
            ADD_FAILURE() << "accepted: " << yaml;
        } catch (const std::runtime_error& e) {
            EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
        }
    };
    refused("name: a\nscene: duck\nmetrc: fill\n", "s.yaml: line 3: metrc: unknown key");
    refused("name: a\nscene: duck\nmetric: speed\n", "s.yaml: line 3: metric 'speed': expected fill, moving_rmse");
    refused("name: a\nscene: ball\nmetric: moving_rmse\n", "expected object_nearer_than_mm");
    refused("name: a\nscene: duck\npower: [{t_s: 1, value: 1}, {t_s: 0.5, value: 0.1}]\n",
            "t_s 0.5 before the step above");
    refused("name: a\nscene: duck\nduration_s: 0\n", "duration_s: 0: expected more than 0");
    refused("name: a\n", "expected 'name' and 'scene'");
    const Scenario s = parse_scenario("name: a\nscene: nowhere.yaml\n", "s.yaml");
    EXPECT_THROW((void)s.make_scene(), std::runtime_error);
    EXPECT_THROW((void)scenario_from_argument("no-such-scenario"), std::runtime_error);
}

TEST(LedLight, TheShareOfTheLedsLightFollowsTheExposures) {
    // M3L45: the blank ID (270 us, no light), 45 lines in white (235 us, three LEDs) and R, G, B (235 us, one
    // each), 11 550 us a scan. M2L23: the ID (260 us), 23 lines in white.
    EXPECT_NEAR(led_light_share(pattern::make_sequence(pattern::parse_sequence_name("M3L45"))),
                (45 * 235 * 3 + 3 * 235) / (3.0 * (270 + 48 * 235)), 1e-12);
    EXPECT_NEAR(led_light_share(pattern::make_sequence(pattern::parse_sequence_name("M2L23"))),
                (23 * 235 * 3) / (3.0 * (260 + 23 * 235)), 1e-12);
    // Half the power-up current (104, 135, 130) halves it.
    pattern::SequenceSpec half = pattern::parse_sequence_name("M2L23");
    half.led_current = std::array{52, 67, 65};
    EXPECT_NEAR(led_light_share(pattern::make_sequence(half)),
                (23 * 235 * (52 / 104.0 + 67 / 135.0 + 65 / 130.0)) / (3.0 * (260 + 23 * 235)), 1e-12);
}

// A still plane 600 mm away on a quarter-size camera; colour wanted until 0.25 s, then not, and the power budget
// at 0.15 from 0.5 s: the policy switches M3L45 to M2L45 once.
Scenario plane_scenario() {
    return parse_scenario(R"(name: plane
description: colour wanted, then not
scene: plane
duration_s: 1.2
metric: fill_at_budget
colour_wanted: [{t_s: 0, value: 1}, {t_s: 0.25, value: 0}]
power: [{t_s: 0, value: 1}, {t_s: 0.5, value: 0.15}]
)",
                          "test");
}

adapt::Policy colour_policy() {
    return adapt::parse_policy(R"(
sequences: [M3L45, M2L45]
fallback: M3L45
hold_scans: 1
rules:
  - name: no colour wanted
    when: {signal: colour_wanted, below: 0.5}
    use: M2L45
)",
                               "test");
}

TEST(AdaptiveEvaluation, TheFiguresOverTimeAreTheFixedRunsPiecedTogether) {
    EvaluationOptions options;
    options.rig = test::small_rig(4);
    const ScenarioResult r = evaluate_scenario(plane_scenario(), colour_policy(), options);
    ASSERT_EQ(r.runs.size(), 3u);
    const RunResult& adaptive = r.runs[0];
    const RunResult& m3 = r.runs[1];
    const RunResult& m2 = r.runs[2];
    EXPECT_EQ(adaptive.label, "adaptive");
    EXPECT_EQ(m3.label, "M3L45");
    EXPECT_EQ(m2.label, "M2L45");
    const double span = r.span_end_s - r.span_start_s;
    EXPECT_GT(span, 1.15);

    // Fixed runs on a plane: the depth floors (fill at least 85%, RMSE under 1% of the depth), colour from M3L45's
    // flashes and none from M2L45, a scan every 11.55 ms and 6.37 ms (each frame counted by its time in the span).
    for (const RunResult* fixed : {&m3, &m2}) {
        EXPECT_GE(fixed->fill, 0.85) << fixed->label;
        EXPECT_LT(fixed->rmse_mm, 6.0) << fixed->label;
        EXPECT_TRUE(fixed->switches.empty());
        EXPECT_EQ(fixed->dark_s, 0);
    }
    EXPECT_GT(m3.colour_coverage, 0.02);
    EXPECT_EQ(m2.colour_coverage, 0);
    const auto period_s = [](const char* name) {
        return 1e-6 * static_cast<double>(pattern::make_sequence(pattern::parse_sequence_name(name)).duration_us);
    };
    EXPECT_NEAR(m3.scan_rate_hz, 1 / period_s("M3L45"), 2.5 / span);
    EXPECT_NEAR(m2.scan_rate_hz, 1 / period_s("M2L45"), 2.5 / span);

    // The policy: one switch once colour is not wanted, dark as long as the LightCrafter's switch takes.
    ASSERT_EQ(adaptive.switches.size(), 1u);
    EXPECT_EQ(adaptive.switches[0].to, "M2L45");
    const std::vector<pattern::Sequence> set{pattern::make_sequence(pattern::parse_sequence_name("M3L45")),
                                             pattern::make_sequence(pattern::parse_sequence_name("M2L45"))};
    const double dark =
        1e-6 *
        static_cast<double>(pattern::lcr4500::switch_cost(pattern::lcr4500::make_flash_set(set), 0, 1).total().count());
    EXPECT_DOUBLE_EQ(adaptive.dark_s, dark);
    // Its frames: M3L45 up to the stop, none for the dark, M2L45 after; so its time-weighted figures are the fixed
    // runs' over the time each sequence showed, and nothing over the dark.
    double m3_time = 0, m2_time = 0, last_m3_end = 0, first_m2 = 1e9;
    for (const ScanRecord& s : adaptive.scans) {
        const double w = std::min(s.end_s, r.span_end_s) - std::max(s.t_s, r.span_start_s);
        if (w <= 0) continue;
        if (s.sequence == "M3L45") {
            m3_time += w;
            last_m3_end = std::max(last_m3_end, s.end_s);
            EXPECT_LT(s.t_s, 0.35);
        } else {
            m2_time += w;
            first_m2 = std::min(first_m2, s.t_s);
        }
    }
    EXPECT_GE(first_m2 - last_m3_end, dark - 300e-6);  // the cut scan's frame ends where its last pattern would
    EXPECT_LT(first_m2 - last_m3_end, dark + 2 * period_s("M3L45"));
    const auto per_scan = [](const RunResult& run, double ScanRecord::*figure) {
        double sum = 0;
        for (const ScanRecord& s : run.scans) sum += s.*figure;
        return sum / static_cast<double>(run.scans.size());
    };
    // (The scan the stop cut counts at its own fill, far below a whole scan's: 0.007 of the difference.)
    EXPECT_NEAR(adaptive.fill,
                (m3_time * per_scan(m3, &ScanRecord::fill) + m2_time * per_scan(m2, &ScanRecord::fill)) / span, 0.015);
    EXPECT_NEAR(adaptive.colour_coverage, m3_time * per_scan(m3, &ScanRecord::colour_coverage) / span, 0.01);
    // At the budget: from 0.5 s a sequence gets 0.15 of the LEDs' light over what it would use.
    const auto at_budget = [&](const RunResult& run, const char* name) {
        const double light = led_light_share(pattern::make_sequence(pattern::parse_sequence_name(name)));
        return run.fill * ((0.5 - r.span_start_s) + (r.span_end_s - 0.5) * std::min(1.0, 0.15 / light)) / span;
    };
    EXPECT_NEAR(m3.fill_at_budget, at_budget(m3, "M3L45"), 0.01);
    EXPECT_NEAR(m2.fill_at_budget, at_budget(m2, "M2L45"), 0.01);
    EXPECT_DOUBLE_EQ(m3.score, m3.fill_at_budget);

    // The table: one CSV row per run, the policy's first, with its score.
    const std::string csv = table_csv({r});
    std::istringstream lines(csv);
    std::string header, row;
    std::getline(lines, header);
    EXPECT_EQ(header.rfind("scenario,sequence,score,", 0), 0u) << header;
    std::getline(lines, row);
    EXPECT_EQ(row.rfind(fmt::format("plane,adaptive,{:.5f},fill_at_budget,", adaptive.score), 0), 0u) << row;
    int rows = 1;
    while (std::getline(lines, row)) ++rows;
    EXPECT_EQ(rows, 3);
    // Every frame of every run over time, its RMSE from its own squared errors.
    std::istringstream scans(scans_csv(r));
    std::getline(scans, header);
    EXPECT_EQ(header.rfind("run,t_s,end_s,sequence,led_current,fill_rate,rmse_mm,", 0), 0u) << header;
    std::getline(scans, row);
    const ScanRecord& first = adaptive.scans.front();
    EXPECT_EQ(row,
              fmt::format("adaptive,{:.6f},{:.6f},M3L45,1.000,{:.4f},{:.3f},,{:.4f},{:.4f},1.000", first.t_s,
                          first.end_s, first.fill, std::sqrt(first.sq_error_mm2 / static_cast<double>(first.compared)),
                          first.colour_coverage, first.bus_load));
    std::size_t scan_rows = 1;
    while (std::getline(scans, row)) ++scan_rows;
    EXPECT_EQ(scan_rows, adaptive.scans.size() + m3.scans.size() + m2.scans.size());
    const std::string md = table_markdown({r});
    EXPECT_NE(md.find("| plane | fill_at_budget |"), std::string::npos) << md;
    const cv::Mat3b picture = plot(r);
    EXPECT_GT(picture.rows, 3 * 80);
}

TEST(AdaptiveEvaluation, ALowerLedCurrentIsSwitchedWithoutTheDarkAndKeepsTheDepthWithinTheBudget) {
    // The budget falls to 0.15 at 0.1 s; the policy lowers M3L45's LEDs to 15%: only their currents are written
    // (no stop), so the projector is never dark, and a line at 15% still lights a plane at 600 mm above the room's
    // light (0.02): depth within the budget, where the fixed run at full current has only 0.15 of its light.
    const Scenario dim = parse_scenario(R"(name: dim
scene: plane
duration_s: 0.3
metric: fill_at_budget
power: [{t_s: 0, value: 1}, {t_s: 0.1, value: 0.15}]
)",
                                        "test");
    const adapt::Policy policy = adapt::parse_policy(R"(
sequences: [M3L45]
hold_scans: 1
rules:
  - name: power low
    when: {signal: power, below: 0.2}
    use: M3L45
    led_current: 0.15
)",
                                                     "test");
    EvaluationOptions options;
    options.rig = test::small_rig(4);
    const ScenarioResult r = evaluate_scenario(dim, policy, options);
    ASSERT_EQ(r.runs.size(), 2u);
    const RunResult& adaptive = r.runs[0];
    const RunResult& fixed = r.runs[1];
    ASSERT_EQ(adaptive.switches.size(), 1u);
    EXPECT_EQ(adaptive.switches[0].text().substr(adaptive.switches[0].text().find(':') + 2),
              "M3L45 -> M3L45 at 15% LED: power low: power 0.15 < 0.2");
    EXPECT_EQ(adaptive.dark_s, 0);
    const double period =
        1e-6 * static_cast<double>(pattern::make_sequence(pattern::parse_sequence_name("M3L45")).duration_us);
    // Full current until the budget falls, 15% from a few scans after (the frame that tells it comes three scans
    // after its scan), and never a gap in the scans.
    int dimmed = 0;
    double first_dimmed = 1;
    for (std::size_t i = 0; i < adaptive.scans.size(); ++i) {
        const ScanRecord& s = adaptive.scans[i];
        if (s.t_s < 0.1) {
            EXPECT_EQ(s.led, 1.0) << s.t_s;
        }
        if (i > 0) {
            EXPECT_LT(s.t_s - adaptive.scans[i - 1].t_s, 2.5 * period) << s.t_s;
            EXPECT_LE(s.led, adaptive.scans[i - 1].led) << s.t_s;
        }
        if (s.led < 1) {
            EXPECT_EQ(s.led, 0.15);
            first_dimmed = std::min(first_dimmed, s.t_s);
            ++dimmed;
            // Dim lines answer later and fewer (docs/reconstruction.md): a third of the pixels keep their depth.
            EXPECT_GE(s.fill, 0.25) << s.t_s;
            EXPECT_LE(s.light, 0.15);
        }
    }
    EXPECT_LT(first_dimmed, 0.1 + 6 * period);
    EXPECT_GT(dimmed, 10);
    // Within the budget, from when both have settled: twice the fixed run's depth.
    const auto at_budget_after = [](const RunResult& run, double from) {
        double sum = 0;
        int n = 0;
        for (const ScanRecord& s : run.scans) {
            if (s.t_s < from) continue;
            sum += s.fill * std::min(1.0, s.budget / s.light);
            ++n;
        }
        return sum / n;
    };
    EXPECT_GT(at_budget_after(adaptive, 0.15), 1.5 * at_budget_after(fixed, 0.15));
    EXPECT_GT(adaptive.score, fixed.score);
}

TEST(AdaptiveEvaluation, TheMovingObjectsErrorIsOverTheBallAlone) {
    // The ball thrown before a wall 800 mm away, M3L45 alone: every scan sees the ball (its truth nearer than
    // 700 mm), and its depth there is within 1.5% of the ball's 600 mm.
    Scenario ball = builtin_scenarios()[0];
    ball.duration_s = 0.06;
    EvaluationOptions options;
    options.rig = test::small_rig(4);
    adapt::Policy only;
    only.sequences = {"M3L45"};
    only.fallback = "M3L45";
    const ScenarioResult r = evaluate_scenario(ball, only, options);
    ASSERT_EQ(r.runs.size(), 2u);
    const RunResult& run = r.runs[1];
    ASSERT_GE(run.scans.size(), 3u);
    std::size_t all = 0, moving = 0;
    for (const ScanRecord& s : run.scans) {
        EXPECT_GT(s.moving_compared, 20u) << s.t_s;
        EXPECT_LT(s.moving_compared, s.compared / 2) << s.t_s;  // the wall fills most of the view
        all += s.compared;
        moving += s.moving_compared;
    }
    EXPECT_GT(all, moving);
    EXPECT_LT(run.moving_rmse_mm, 9.0);
    EXPECT_DOUBLE_EQ(run.score, -run.moving_rmse_mm);
    EXPECT_DOUBLE_EQ(r.relative(run), 1.0);
}

}  // namespace
}  // namespace ergbd::scenario
