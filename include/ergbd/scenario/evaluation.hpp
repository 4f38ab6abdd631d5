#pragma once
// A policy judged in the twin: each scenario run with the policy and with every fixed sequence of its set (the
// projector holding them all, the reconstruction taking them all as candidates, as on a rig), each frame scored
// against the twin's truth, and each run by the scenario's metric over the same span of time. What
// `ergbd evaluate-adaptive` writes: a table (Markdown, CSV) and a plot over time per scenario.
//
//     const auto result = ergbd::scenario::evaluate_scenario(ergbd::scenario::scenario_from_argument("power-drop"),
//                                                            ergbd::adapt::default_policy(), {});
//     for (const auto& run : result.runs) fmt::print("{}: {:.3f}\n", run.label, run.score);

#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "ergbd/adapt/controller.hpp"
#include "ergbd/pattern/sequence.hpp"
#include "ergbd/rig/rig.hpp"
#include "ergbd/scenario/scenario.hpp"

namespace ergbd::scenario {

/// One frame of a run against the twin's truth of its scan.
struct ScanRecord {
    double t_s = 0, end_s = 0;  ///< the scan's span
    std::string sequence;
    double fill = 0;  ///< ESL's fill rate over the pixels any sequence of the set lights
    double sq_error_mm2 = 0;
    std::size_t compared = 0;  ///< pixels with a depth and a truth (sq_error_mm2 their sum)
    double moving_sq_error_mm2 = 0;
    std::size_t moving_compared = 0;  ///< of them, on the moving object
    double colour_coverage = 0;       ///< the visible pixels with a colour
    double bus_load = 0;              ///< as the policy saw it
    double led = 1;                   ///< its LED currents against the power-up ones (adapt::Rule::led_current)
    double light = 0;                 ///< led_light_share() of its sequence, times `led`
    double budget = 1;                ///< the power budget then
};

struct RunResult {
    std::string label;  ///< "adaptive", or the fixed sequence
    std::vector<ScanRecord> scans;
    std::vector<adapt::Decision> switches;
    /// Over the scenario's span, the same for every run (from the first scan's start to where every sequence of the
    /// set has shown its last whole scan): time-weighted means, the projector's dark time counting as nothing; RMSE
    /// over the pooled pixels.
    double score = 0;
    double fill = 0, fill_at_budget = 0, colour_coverage = 0;
    double rmse_mm = std::numeric_limits<double>::quiet_NaN();
    double moving_rmse_mm = std::numeric_limits<double>::quiet_NaN();
    double scan_rate_hz = 0;
    std::uint64_t dropped_events = 0;  ///< lost at the camera's full bus queue
    double dark_s = 0;                 ///< the projector dark for switches
    double wall_s = 0;                 ///< the run's wall time on this machine
};

struct ScenarioResult {
    Scenario scenario;                        ///< as run: its times scaled by EvaluationOptions::duration_scale
    std::vector<RunResult> runs;              ///< the policy's first, then each fixed sequence in the policy's order
    double span_start_s = 0, span_end_s = 0;  ///< what the scores are over
    [[nodiscard]] const RunResult& best_fixed() const;
    /// A run's score against the best fixed run's (for RMSE, the best's RMSE over the run's): 1 is as good.
    [[nodiscard]] double relative(const RunResult& run) const;
};

struct EvaluationOptions {
    rig::Rig rig = rig::default_rig();   ///< the twin's true rig
    std::optional<rig::Rig> calibrated;  ///< what the reconstruction uses (a calibration's); else the true rig
    std::uint64_t seed = 1;
    double duration_scale = 1;  ///< every scenario's duration and change times scaled (quick looks, tests)
    std::function<void(const std::string&)> progress;  ///< a line per run done
};

/// The LEDs' light a sequence's patterns use (exposure times LEDs lit times their current), against all three LEDs
/// at their power-up current all the time: the share of the projector's full draw, 0-1.
double led_light_share(const pattern::Sequence& sequence);

/// Throws std::invalid_argument for a policy that does not check, std::runtime_error for a scenario's scene.
ScenarioResult evaluate_scenario(const Scenario& scenario, const adapt::Policy& policy,
                                 const EvaluationOptions& options = {});

/// One row per scenario and run: scenario, sequence ("adaptive" for the policy's run), score, then the other
/// figures.
std::string table_csv(const std::vector<ScenarioResult>& results);
/// Every frame of every run of a scenario, over time: run, t_s, end_s, sequence, led_current, fill_rate, rmse_mm,
/// moving_rmse_mm, colour_coverage, bus_load, budget (a figure with no pixels to it empty).
std::string scans_csv(const ScenarioResult& result);
/// The same as Markdown, with a verdict per scenario (within 5% of the best fixed) and the mean relative score over
/// the scenarios of each run.
std::string table_markdown(const std::vector<ScenarioResult>& results);
/// Per run: the sequence shown as a band over time (black where the projector is dark), the fill rate and the bus
/// load as curves.
cv::Mat3b plot(const ScenarioResult& result);

}  // namespace ergbd::scenario
