#pragma once
// Scenarios for judging adaptive policies in the twin: a scene, what changes over its time (the room's light, the
// power budget, whether colour is wanted; motion is the scene's own), and the metric the scenario is judged by. A
// scenario is YAML (docs/adaptive.md); the built-in ones are the five, written in the same YAML.
//
//     name: power-drop
//     description: the battery runs low halfway
//     scene: duck             # a built-in scene or a scene file
//     duration_s: 2
//     metric: fill_at_budget  # fill, moving_rmse, fill_at_budget or colour_coverage
//     power: [{t_s: 0, value: 1}, {t_s: 1, value: 0.15}]

#include <filesystem>
#include <string>
#include <vector>

#include "ergbd/sim/scene.hpp"

namespace ergbd::scenario {

/// What a scenario judges a run by; every score is higher-is-better.
enum class Metric {
    Fill,            ///< the depth fill rate (ESL's: within 1% of the mean depth) over the scenario's time
    MovingRmse,      ///< minus the depth RMSE (mm) over the moving object's pixels, all scans pooled
    FillAtBudget,    ///< the fill rate, scaled by the share of its light a scan's sequence can have within the budget
    ColourCoverage,  ///< the share of the visible pixels a scan colours, over the scenario's time
};
std::string_view metric_name(Metric metric);

/// A value changing in steps: `value` from `t_s` on.
struct Step {
    double t_s = 0;
    double value = 0;
};
/// The value of the last step at or before t; `otherwise` before the first (or with none).
double value_at(const std::vector<Step>& steps, double t_s, double otherwise);

struct Scenario {
    std::string name;
    std::string description;
    std::string scene = "duck";  ///< a built-in scene's name or a scene file
    double depth_mm = 600;       ///< for the built-in scenes that take one
    double duration_s = 2;
    Metric metric = Metric::Fill;
    std::vector<sim::AmbientChange> ambient_changes;  ///< the room's light switched, on top of the scene's
    std::vector<Step> power;                          ///< the power budget told to the rig, 0-1 (none: 1)
    std::vector<Step> colour_wanted;                  ///< 0 or 1 (none: 1)
    /// MovingRmse: the moving object is where the truth's depth is nearer than this (the still scene behind it).
    double object_nearer_than_mm = 0;

    /// The scene, with the scenario's light changes. Throws std::runtime_error naming the scene.
    [[nodiscard]] sim::Scene make_scene() const;
};

/// The five: "ball" (a ball thrown through the view), "room-light" (the room's light switched on halfway),
/// "near-object" (a wall 300 mm away filling the view: the bus saturates), "power-drop" (the budget falls halfway),
/// "colour" (a still colour checker, colour wanted).
std::vector<Scenario> builtin_scenarios();
std::vector<std::string> builtin_scenario_names();
/// Throws std::runtime_error naming `where`, the line and the key for a scenario that is not well formed.
Scenario parse_scenario(const std::string& yaml, const std::string& where);
Scenario load_scenario(const std::filesystem::path& path);
/// A built-in name, or a file.
Scenario scenario_from_argument(const std::string& name_or_path);

}  // namespace ergbd::scenario
