// ergbd evaluate-adaptive: an adaptive policy against every fixed sequence of its set, scenario by scenario, in
// the twin: the table and a plot over time per scenario.

#include <memory>

#include <fmt/format.h>

#include "commands.hpp"
#include "ergbd/image/image_file.hpp"
#include "ergbd/io/text_file.hpp"
#include "ergbd/scenario/evaluation.hpp"

namespace ergbd::cli {
namespace {

struct EvaluateAdaptiveOptions {
    std::vector<std::string> scenarios;
    std::string policy = "default";
    std::string out, rig;
    std::uint64_t seed = 1;
    double duration_scale = 1;
};

void run_evaluate_adaptive(const EvaluateAdaptiveOptions& o) {
    const adapt::Policy policy = o.policy == "default" ? adapt::default_policy() : adapt::load_policy(o.policy);
    std::vector<scenario::Scenario> scenarios;
    if (o.scenarios.empty()) scenarios = scenario::builtin_scenarios();
    for (const auto& s : o.scenarios) scenarios.push_back(scenario::scenario_from_argument(s));
    const std::filesystem::path out = o.out;
    std::filesystem::create_directories(out);
    scenario::EvaluationOptions options;
    options.seed = o.seed;
    options.duration_scale = o.duration_scale;
    if (!o.rig.empty()) options.calibrated = rig::load_rig(o.rig);
    options.progress = [](const std::string& line) {
        fmt::print("{}\n", line);
        std::fflush(stdout);
    };
    std::vector<scenario::ScenarioResult> results;
    std::vector<std::string> plots;
    for (const scenario::Scenario& s : scenarios) {
        fmt::print("scenario {}: {} ({:.2f} s, judged by {})\n", s.name, s.description, s.duration_s * o.duration_scale,
                   scenario::metric_name(s.metric));
        results.push_back(scenario::evaluate_scenario(s, policy, options));
        for (const auto& d : results.back().runs.front().switches) fmt::print("  adaptive: {}\n", d.text());
        plots.push_back((out / (s.name + ".png")).string());
        image::write_image(plots.back(), scenario::plot(results.back()));
        write_text_file(out / (s.name + "_scans.csv"), scenario::scans_csv(results.back()));
    }
    write_text_file(out / "adaptive.md", scenario::table_markdown(results));
    write_text_file(out / "adaptive.csv", scenario::table_csv(results));
    fmt::print("\n{}\nwrote    {}, {}, {}\n", scenario::table_markdown(results), (out / "adaptive.md").string(),
               (out / "adaptive.csv").string(), fmt::join(plots, ", "));
}

}  // namespace

void add_evaluate_adaptive_command(CLI::App& app) {
    auto o = std::make_shared<EvaluateAdaptiveOptions>();
    CLI::App* cmd = app.add_subcommand(
        "evaluate-adaptive", "An adaptive policy against every fixed sequence of its set, on scenarios in the twin");
    cmd->footer(fmt::format(
        "Runs each scenario with the policy and with each sequence of its set held fixed (the projector holding the "
        "whole set, its switches as dark as a LightCrafter 4500's), scores every frame against the twin's truth, "
        "and judges each run by the scenario's metric over the same span: fill (the depth fill rate), moving_rmse "
        "(minus the RMSE on the moving object), fill_at_budget (the fill rate scaled by the share of a sequence's "
        "LED light the power budget allows) or colour_coverage. Writes OUT/adaptive.md and OUT/adaptive.csv (one row "
        "per scenario and run), OUT/SCENARIO.png (the sequence shown as a band, fill rate and bus load over time) and "
        "OUT/SCENARIO_scans.csv (every frame of every run: its time, sequence, fill rate, RMSE, colour coverage, bus "
        "load). "
        "Built-in scenarios: {}. A scenario file is YAML (docs/adaptive.md). The five built-in ones take about four "
        "minutes on two cores.\n\n"
        "Examples:\n  ergbd evaluate-adaptive --out out/adaptive\n"
        "  ergbd evaluate-adaptive --scenario power-drop --policy my_policy.yaml --out out/power",
        fmt::join(scenario::builtin_scenario_names(), ", ")));
    cmd->add_option("--scenario", o->scenarios, "Built-in scenario names or scenario files (default: all built-in)");
    cmd->add_option("--policy", o->policy, "Policy file, or 'default' (examples/policies/default.yaml)");
    cmd->add_option("--out", o->out, "Output folder")->required();
    cmd->add_option("--rig", o->rig,
                    "Calibrated rig the reconstruction uses (default: the twin's true rig, the same for every run)")
        ->check(CLI::ExistingFile);
    cmd->add_option("--seed", o->seed, "Seed of the twin");
    cmd->add_option("--duration-scale", o->duration_scale,
                    "Every scenario's duration and change times times this (a quick look: 0.25)")
        ->check(CLI::PositiveNumber);
    cmd->callback([o] { run_evaluate_adaptive(*o); });
}

}  // namespace ergbd::cli
