#include "ergbd/scenario/evaluation.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "ergbd/eval/depth_metrics.hpp"
#include "ergbd/live/adaptive_twin.hpp"

namespace ergbd::scenario {
namespace {

// A policy that always runs `sequence`, the projector holding the same set.
adapt::Policy fixed_policy(const adapt::Policy& policy, const std::string& sequence) {
    adapt::Policy p = policy;
    p.fallback = sequence;
    p.rules.clear();
    return p;
}

// The pixels any sequence of the set lights on a still scene (a fill rate over one sequence's own lit pixels would
// favour a sequence that lights fewer).
cv::Mat1b lit_by_any(const sim::Simulator& twin, const sim::GroundTruth& truth) {
    cv::Mat1b lit(truth.depth.size(), static_cast<unsigned char>(0));
    for (int i = 0; i < static_cast<int>(twin.sequences().size()); ++i) lit.setTo(255, twin.depth_pattern(i) > 0);
    lit.setTo(0, truth.depth <= 0);
    return lit;
}

ScanRecord score_frame(const frames::Frame& f, const sim::GroundTruth& truth, const cv::Mat1b& lit,
                       const Scenario& scenario, const pattern::Sequence& seq) {
    ScanRecord r;
    r.t_s = 1e-6 * static_cast<double>(f.start);
    r.end_s = 1e-6 * static_cast<double>(f.end);
    r.sequence = seq.name;
    eval::GroundTruth gt;
    gt.depth = truth.depth;
    gt.lit = lit;
    gt.visible = truth.visible;
    const cv::Mat1f depth = f.depth;
    r.fill = eval::compare_depth(gt, depth).fill_rate;
    std::size_t visible = 0, coloured = 0;
    for (int y = 0; y < depth.rows; ++y) {
        for (int x = 0; x < depth.cols; ++x) {
            const float t = truth.depth(y, x);
            const float d = depth(y, x);
            if (truth.visible(y, x) != 0) {
                ++visible;
                if (f.colour.at<cv::Vec3f>(y, x)[0] >= 0) ++coloured;
            }
            if (!(t > 0 && d > 0)) continue;
            const double e2 = (static_cast<double>(d) - t) * (static_cast<double>(d) - t);
            r.sq_error_mm2 += e2;
            ++r.compared;
            if (t < scenario.object_nearer_than_mm) {
                r.moving_sq_error_mm2 += e2;
                ++r.moving_compared;
            }
        }
    }
    r.colour_coverage = visible > 0 ? static_cast<double>(coloured) / static_cast<double>(visible) : 0;
    r.light = led_light_share(seq);
    r.budget = value_at(scenario.power, r.t_s, 1.0);
    return r;
}

// A frame's fill rate within the power budget: a projector over it can run only budget / light of the time.
double fill_at_budget(const ScanRecord& s) {
    return s.fill * std::min(1.0, s.light > 0 ? s.budget / s.light : 1.0);
}

// The run's figures over [start, end): each frame weighted by its time within the span.
void summarise(RunResult& run, const Scenario& scenario, double start, double end) {
    double fill = 0, at_budget = 0, colour = 0, sq = 0, moving_sq = 0;
    std::size_t n = 0, moving_n = 0;
    int frames = 0;
    for (const ScanRecord& s : run.scans) {
        const double w = std::max(0.0, std::min(s.end_s, end) - std::max(s.t_s, start));
        if (w <= 0) continue;
        ++frames;
        fill += w * s.fill;
        at_budget += w * fill_at_budget(s);
        colour += w * s.colour_coverage;
        sq += s.sq_error_mm2;
        n += s.compared;
        moving_sq += s.moving_sq_error_mm2;
        moving_n += s.moving_compared;
    }
    const double span = end - start;
    run.fill = fill / span;
    run.fill_at_budget = at_budget / span;
    run.colour_coverage = colour / span;
    run.scan_rate_hz = frames / span;
    if (n > 0) run.rmse_mm = std::sqrt(sq / static_cast<double>(n));
    if (moving_n > 0) run.moving_rmse_mm = std::sqrt(moving_sq / static_cast<double>(moving_n));
    switch (scenario.metric) {
        case Metric::Fill:
            run.score = run.fill;
            break;
        case Metric::MovingRmse:
            run.score = std::isfinite(run.moving_rmse_mm) ? -run.moving_rmse_mm : -1e9;
            break;
        case Metric::FillAtBudget:
            run.score = run.fill_at_budget;
            break;
        case Metric::ColourCoverage:
            run.score = run.colour_coverage;
            break;
    }
}

RunResult run_one(const Scenario& scenario, const sim::Scene& scene, const adapt::Policy& policy,
                  const std::string& label, const EvaluationOptions& options) {
    const auto t0 = std::chrono::steady_clock::now();
    live::AdaptiveTwinOptions o;
    o.simulation.duration_s = scenario.duration_s;
    o.simulation.seed = options.seed;
    o.calibrated = options.calibrated;
    o.power = [&](double t) { return value_at(scenario.power, t, 1.0); };
    o.colour_wanted = [&](double t) { return value_at(scenario.colour_wanted, t, 1.0) >= 0.5; };
    RunResult run;
    run.label = label;
    cv::Mat1b lit;
    std::vector<std::size_t> frame_of_scan;  // each record's frame, in the order the policy saw them
    std::size_t frames = 0;
    const auto twin_run = live::run_adaptive_twin(
        scene, options.rig, policy, o,
        [&](const frames::Frame& f, const sim::Simulator& twin, const sim::GroundTruth* truth) {
            const std::size_t frame = frames++;
            if (truth == nullptr) return;
            const pattern::Sequence& seq = twin.sequences()[static_cast<std::size_t>(f.sequence)];
            if (f.start + seq.duration_us > twin.end_us()) return;  // the scan the recording's end cut
            if (scene.moves()) {
                cv::Mat1b mine(truth->depth_pattern > 0);
                mine.setTo(0, truth->depth <= 0);
                run.scans.push_back(score_frame(f, *truth, mine, scenario, seq));
            } else {
                if (lit.empty()) lit = lit_by_any(twin, *truth);
                run.scans.push_back(score_frame(f, *truth, lit, scenario, seq));
            }
            frame_of_scan.push_back(frame);
        });
    for (std::size_t k = 0; k < run.scans.size(); ++k) {
        const std::size_t frame = frame_of_scan[k];
        run.scans[k].bus_load = twin_run.scan_stats.at(frame).bus_load;
        run.scans[k].led = twin_run.scan_led.at(frame);
        run.scans[k].light *= run.scans[k].led;  // the LEDs' light in proportion to their current
    }
    run.switches = twin_run.switches;
    run.dropped_events = twin_run.counts.sensor.dropped;
    run.dark_s = 1e-6 * static_cast<double>(twin_run.dark_us);
    run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return run;
}

}  // namespace

double led_light_share(const pattern::Sequence& seq) {
    const std::array<double, 3> scale = seq.led_scale();
    double light = 0;
    for (const pattern::Pattern& p : seq.patterns) {
        if (p.kind == pattern::PatternKind::Blank) continue;  // every mirror off: the sequencer's LEDs are too
        const auto bits = static_cast<unsigned>(p.led);
        for (unsigned c = 0; c < 3; ++c) {
            if ((bits & (1u << c)) != 0) light += p.exposure_us * scale[c];
        }
    }
    return light / (3.0 * static_cast<double>(seq.duration_us));
}

const RunResult& ScenarioResult::best_fixed() const {
    const auto best = std::max_element(runs.begin() + 1, runs.end(),
                                       [](const RunResult& a, const RunResult& b) { return a.score < b.score; });
    return *best;
}

double ScenarioResult::relative(const RunResult& run) const {
    const double best = best_fixed().score;
    if (scenario.metric == Metric::MovingRmse) return run.score < 0 ? best / run.score : 0;
    return best > 0 ? run.score / best : 0;
}

ScenarioResult evaluate_scenario(const Scenario& scenario, const adapt::Policy& policy,
                                 const EvaluationOptions& options) {
    policy.check();
    if (!(options.duration_scale > 0)) {
        throw std::invalid_argument(fmt::format("duration scale {}: expected more than 0", options.duration_scale));
    }
    // Every time in the scenario scaled once; the runs and the plot see the scaled one.
    Scenario scaled = scenario;
    scaled.duration_s *= options.duration_scale;
    for (sim::AmbientChange& c : scaled.ambient_changes) c.t_s *= options.duration_scale;
    for (Step& s : scaled.power) s.t_s *= options.duration_scale;
    for (Step& s : scaled.colour_wanted) s.t_s *= options.duration_scale;
    const sim::Scene scene = scaled.make_scene();
    ScenarioResult result;
    result.scenario = scaled;
    const auto done = [&](const RunResult& r) {
        if (options.progress) {
            options.progress(fmt::format("{}: {}: {} frames, {} switches, {:.1f} s", scenario.name, r.label,
                                         r.scans.size(), r.switches.size(), r.wall_s));
        }
    };
    result.runs.push_back(run_one(scaled, scene, policy, "adaptive", options));
    done(result.runs.back());
    for (const std::string& name : policy.sequences) {
        result.runs.push_back(run_one(scaled, scene, fixed_policy(policy, name), name, options));
        done(result.runs.back());
    }
    // The same span for every run: from the first scan to where every sequence of the set has shown its last
    // whole scan (a run dark then scores nothing for that time).
    timestamp_us longest = 0;
    for (const std::string& name : policy.sequences) {
        longest = std::max(longest, pattern::make_sequence(pattern::parse_sequence_name(name)).duration_us);
    }
    result.span_start_s = 1e-6 * static_cast<double>(sim::SimulationOptions{}.first_scan_us);
    result.span_end_s = result.scenario.duration_s - 1e-6 * static_cast<double>(longest);
    if (!(result.span_end_s > result.span_start_s)) {
        throw std::runtime_error(fmt::format("scenario {}: no span that every run has frames for (duration {} s)",
                                             scenario.name, result.scenario.duration_s));
    }
    for (RunResult& r : result.runs) summarise(r, scaled, result.span_start_s, result.span_end_s);
    return result;
}

namespace {

std::string number(double v, int decimals) {
    return std::isfinite(v) ? fmt::format("{:.{}f}", v, decimals) : std::string("-");
}

// The best fixed run on each scenario, and whether the policy is within 5% of it.
bool within_floor(const ScenarioResult& r) {
    return r.relative(r.runs.front()) >= 0.95;
}

}  // namespace

std::string table_csv(const std::vector<ScenarioResult>& results) {
    std::string out =
        "scenario,sequence,score,metric,relative_to_best_fixed,fill_rate,fill_at_budget,rmse_mm,moving_rmse_mm,"
        "colour_coverage,scan_rate_hz,dropped_events,switches,dark_s,span_s,wall_s\n";
    for (const ScenarioResult& r : results) {
        for (const RunResult& run : r.runs) {
            out += fmt::format("{},{},{:.5f},{},{:.4f},{:.4f},{:.4f},{},{},{:.4f},{:.1f},{},{},{:.3f},{:.3f},{:.1f}\n",
                               r.scenario.name, run.label, run.score, metric_name(r.scenario.metric), r.relative(run),
                               run.fill, run.fill_at_budget, number(run.rmse_mm, 3), number(run.moving_rmse_mm, 3),
                               run.colour_coverage, run.scan_rate_hz, run.dropped_events, run.switches.size(),
                               run.dark_s, r.span_end_s - r.span_start_s, run.wall_s);
        }
    }
    return out;
}

std::string scans_csv(const ScenarioResult& result) {
    const auto rms = [](double sq, std::size_t n) {
        return n > 0 ? fmt::format("{:.3f}", std::sqrt(sq / static_cast<double>(n))) : std::string();
    };
    std::string out =
        "run,t_s,end_s,sequence,led_current,fill_rate,rmse_mm,moving_rmse_mm,colour_coverage,bus_load,budget\n";
    for (const RunResult& run : result.runs) {
        for (const ScanRecord& s : run.scans) {
            out += fmt::format("{},{:.6f},{:.6f},{},{:.3f},{:.4f},{},{},{:.4f},{:.4f},{:.3f}\n", run.label, s.t_s,
                               s.end_s, s.sequence, s.led, s.fill, rms(s.sq_error_mm2, s.compared),
                               rms(s.moving_sq_error_mm2, s.moving_compared), s.colour_coverage, s.bus_load, s.budget);
        }
    }
    return out;
}

std::string table_markdown(const std::vector<ScenarioResult>& results) {
    std::string out =
        "| scenario | sequence | score | relative | fill rate | fill at budget | RMSE mm | moving RMSE mm | colour "
        "coverage | scans/s | dropped events | switches | dark s |\n"
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
    for (const ScenarioResult& r : results) {
        for (const RunResult& run : r.runs) {
            const bool best = &run == &r.best_fixed();
            out += fmt::format(
                "| {} | {}{} | {:.4f} | {:.3f} | {:.3f} | {:.3f} | {} | {} | {:.3f} | {:.1f} | {} | {} | "
                "{:.2f} |\n",
                r.scenario.name, run.label, best ? " (best fixed)" : "", run.score, r.relative(run), run.fill,
                run.fill_at_budget, number(run.rmse_mm, 2), number(run.moving_rmse_mm, 2), run.colour_coverage,
                run.scan_rate_hz, run.dropped_events, run.switches.size(), run.dark_s);
        }
    }
    out += "\n| scenario | metric | adaptive | best fixed | within 5% |\n| --- | --- | --- | --- | --- |\n";
    for (const ScenarioResult& r : results) {
        out += fmt::format("| {} | {} | {:.4f} | {} {:.4f} | {} |\n", r.scenario.name, metric_name(r.scenario.metric),
                           r.runs.front().score, r.best_fixed().label, r.best_fixed().score,
                           within_floor(r) ? "yes" : "no");
    }
    if (!results.empty()) {
        out += "\nMean relative score over the scenarios (1: as good as the best fixed sequence of each):\n\n";
        out += "| run | mean relative |\n| --- | --- |\n";
        for (std::size_t i = 0; i < results.front().runs.size(); ++i) {
            double sum = 0;
            for (const ScenarioResult& r : results) sum += r.relative(r.runs[i]);
            out += fmt::format("| {} | {:.3f} |\n", results.front().runs[i].label,
                               sum / static_cast<double>(results.size()));
        }
    }
    return out;
}

cv::Mat3b plot(const ScenarioResult& result) {
    constexpr int kWidth = 1000, kLeft = 110, kRight = 20, kRow = 90, kBand = 14, kTop = 48;
    const int rows = static_cast<int>(result.runs.size());
    cv::Mat3b img(kTop + rows * kRow + 50, kWidth, cv::Vec3b(255, 255, 255));
    const double t0 = 0, t_end = result.scenario.duration_s;
    const auto x_of = [&](double t) {
        return kLeft + static_cast<int>(std::lround((t - t0) / (t_end - t0) * (kWidth - kLeft - kRight)));
    };
    // One colour per sequence of the set (BGR).
    static const cv::Scalar kColours[] = {{180, 119, 31}, {14, 127, 255},  {44, 160, 44},
                                          {40, 39, 214},  {189, 103, 148}, {75, 86, 140}};
    std::vector<std::string> names;
    for (std::size_t i = 1; i < result.runs.size(); ++i) names.push_back(result.runs[i].label);
    const auto colour_of = [&](const std::string& name) {
        const auto k = static_cast<std::size_t>(std::find(names.begin(), names.end(), name) - names.begin());
        return kColours[k % std::size(kColours)];
    };
    const auto text = [&](const std::string& s, cv::Point at, double scale, cv::Scalar c) {
        cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, scale, c, 1, cv::LINE_AA);
    };
    text(fmt::format("{}: {} (judged by {})", result.scenario.name, result.scenario.description,
                     metric_name(result.scenario.metric)),
         {10, 16}, 0.45, {0, 0, 0});
    // In green, what the scenario's metric weighs per frame (the fill rate for the moving object's error).
    const Metric metric = result.scenario.metric;
    const auto figure = [&](const ScanRecord& s) {
        if (metric == Metric::ColourCoverage) return s.colour_coverage;
        if (metric == Metric::FillAtBudget) return fill_at_budget(s);
        return s.fill;
    };
    const char* green = metric == Metric::ColourCoverage ? "colour coverage"
                        : metric == Metric::FillAtBudget ? "fill rate at the budget"
                                                         : "fill rate";
    text(fmt::format("band: the sequence (thin: a lower LED current; black: dark) | green: {} | orange: the depth "
                     "patterns' bus load | grey: the power budget",
                     green),
         {10, 32}, 0.38, {60, 60, 60});
    for (int r = 0; r < rows; ++r) {
        const RunResult& run = result.runs[static_cast<std::size_t>(r)];
        const int top = kTop + r * kRow;
        const int plot_top = top + kBand + 4, plot_bottom = top + kRow - 12;
        text(run.label, {10, top + 12}, 0.45, {0, 0, 0});
        text(fmt::format("score {:.3f}", run.score), {10, top + 32}, 0.4, {60, 60, 60});
        cv::rectangle(img, {x_of(t0), top}, {x_of(t_end), top + kBand}, {0, 0, 0}, cv::FILLED);
        for (std::size_t i = 0; i < run.scans.size(); ++i) {
            const ScanRecord& s = run.scans[i];
            // Up to the next scan where they follow on (a frame's span ends with its last pattern's start).
            double end = s.end_s;
            if (i + 1 < run.scans.size() && run.scans[i + 1].t_s - s.end_s < 2e-3) end = run.scans[i + 1].t_s;
            // At a lower LED current, a thinner band.
            const int bottom = s.led < 1 ? top + kBand / 2 : top + kBand;
            cv::rectangle(img, {x_of(s.t_s), top}, {std::max(x_of(end) - 1, x_of(s.t_s)), bottom},
                          colour_of(s.sequence), cv::FILLED);
        }
        cv::rectangle(img, {x_of(t0), plot_top}, {x_of(t_end), plot_bottom}, {200, 200, 200}, 1);
        const auto y_of = [&](double v) {
            return plot_bottom - static_cast<int>(std::lround(std::clamp(v, 0.0, 1.0) * (plot_bottom - plot_top)));
        };
        if (!result.scenario.power.empty()) {
            for (int x = x_of(t0); x < x_of(t_end); x += 6) {
                const double t = t0 + (x - kLeft) * (t_end - t0) / (kWidth - kLeft - kRight);
                const int y = y_of(value_at(result.scenario.power, t, 1.0));
                cv::line(img, {x, y}, {x + 3, y}, {150, 150, 150});
            }
        }
        for (std::size_t i = 1; i < run.scans.size(); ++i) {
            const ScanRecord& a = run.scans[i - 1];
            const ScanRecord& b = run.scans[i];
            if (b.t_s - a.end_s > 0.02) continue;  // no line across the dark
            const int xa = x_of(0.5 * (a.t_s + a.end_s)), xb = x_of(0.5 * (b.t_s + b.end_s));
            cv::line(img, {xa, y_of(figure(a))}, {xb, y_of(figure(b))}, {40, 160, 40}, 1, cv::LINE_AA);
            cv::line(img, {xa, y_of(a.bus_load)}, {xb, y_of(b.bus_load)}, {0, 140, 255}, 1, cv::LINE_AA);
        }
    }
    const int axis = kTop + rows * kRow + 5;
    const double tick = t_end > 1.5 ? 0.5 : (t_end > 0.3 ? 0.1 : 0.05);
    for (double t = 0; t <= t_end + 1e-9; t += tick) {
        cv::line(img, {x_of(t), axis}, {x_of(t), axis + 5}, {0, 0, 0});
        text(fmt::format("{:.2f} s", t), {x_of(t) - 14, axis + 20}, 0.35, {0, 0, 0});
    }
    int x = kLeft;
    for (const std::string& name : names) {
        cv::rectangle(img, {x, axis + 26}, {x + 12, axis + 34}, colour_of(name), cv::FILLED);
        text(name, {x + 16, axis + 34}, 0.35, {0, 0, 0});
        int baseline = 0;
        x += 30 + cv::getTextSize(name, cv::FONT_HERSHEY_SIMPLEX, 0.35, 1, &baseline).width;
    }
    return img;
}

}  // namespace ergbd::scenario
