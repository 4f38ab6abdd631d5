#include "ergbd/scenario/scenario.hpp"

#include <algorithm>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

namespace ergbd::scenario {
namespace {

constexpr std::pair<Metric, const char*> kMetrics[] = {{Metric::Fill, "fill"},
                                                       {Metric::MovingRmse, "moving_rmse"},
                                                       {Metric::FillAtBudget, "fill_at_budget"},
                                                       {Metric::ColourCoverage, "colour_coverage"}};

// The issue's five, in the YAML a user writes. The durations are what the twin on two cores runs in a few minutes
// for the policy and four fixed sequences; a switch darkens the projector for 0.4-0.7 s, so shorter ones would only
// measure the switch.
constexpr const char* kBuiltin[] = {
    R"(name: ball
description: a 40 mm ball thrown across the view before a wall 800 mm away
scene: ball
duration_s: 0.2
metric: moving_rmse
object_nearer_than_mm: 700
)",
    R"(name: room-light
description: the room's light switched on halfway (ambient 0.02 to 0.3 of the projector's white)
scene: duck
duration_s: 2
metric: fill
ambient_changes: [{t_s: 1, ambient: 0.3}]
)",
    R"(name: near-object
description: a wall 300 mm away fills the view; the colour flashes saturate the bus
scene: plane
depth_mm: 300
duration_s: 2
metric: fill
)",
    R"(name: power-drop
description: the power budget falls from 1 to 0.15 halfway
scene: duck
duration_s: 2
metric: fill_at_budget
power: [{t_s: 0, value: 1}, {t_s: 1, value: 0.15}]
)",
    R"(name: colour
description: a still colour checker, colour wanted throughout
scene: colorchecker
duration_s: 1
metric: colour_coverage
)",
};

std::vector<Step> steps(const YAML::Node& n, const std::string& where) {
    std::vector<Step> out;
    if (!n.IsSequence()) throw std::runtime_error(fmt::format("{}: expected a list of {{t_s, value}}", where));
    for (const YAML::Node& s : n) {
        if (!s["t_s"] || !s["value"]) {
            throw std::runtime_error(fmt::format("{}, line {}: expected t_s and value", where, s.Mark().line + 1));
        }
        out.push_back({s["t_s"].as<double>(), s["value"].as<double>()});
        if (out.size() > 1 && !(out.back().t_s >= out[out.size() - 2].t_s)) {
            throw std::runtime_error(fmt::format("{}, line {}: t_s {} before the step above: expected time order",
                                                 where, s.Mark().line + 1, out.back().t_s));
        }
    }
    return out;
}

}  // namespace

std::string_view metric_name(Metric metric) {
    for (const auto& [m, name] : kMetrics) {
        if (m == metric) return name;
    }
    return "?";
}

double value_at(const std::vector<Step>& steps, double t_s, double otherwise) {
    double v = otherwise;
    for (const Step& s : steps) {
        if (s.t_s <= t_s) v = s.value;
    }
    return v;
}

sim::Scene Scenario::make_scene() const {
    sim::Scene out = sim::scene_from_argument(scene, depth_mm);
    out.ambient_changes.insert(out.ambient_changes.end(), ambient_changes.begin(), ambient_changes.end());
    std::stable_sort(out.ambient_changes.begin(), out.ambient_changes.end(),
                     [](const auto& a, const auto& b) { return a.t_s < b.t_s; });
    try {
        sim::check_ambient_changes(out, fmt::format("scenario {}: scene {}", name, scene));
    } catch (const std::invalid_argument& e) {
        throw std::runtime_error(e.what());
    }
    return out;
}

Scenario parse_scenario(const std::string& yaml, const std::string& where) {
    YAML::Node root;
    try {
        root = YAML::Load(yaml);
    } catch (const YAML::Exception& e) {
        throw std::runtime_error(fmt::format("{}: line {}: {}", where, e.mark.line + 1, e.msg));
    }
    const auto at = [&](const YAML::Node& n, const char* key) {
        return fmt::format("{}: line {}: {}", where, n.Mark().line + 1, key);
    };
    Scenario s;
    try {
        if (!root.IsMap()) throw std::runtime_error(fmt::format("{}: expected a map with 'name' and 'scene'", where));
        static const std::vector<std::string> keys{
            "name",   "description",     "scene", "depth_mm",      "duration_s",
            "metric", "ambient_changes", "power", "colour_wanted", "object_nearer_than_mm"};
        for (const auto& kv : root) {
            const auto key = kv.first.as<std::string>();
            if (std::find(keys.begin(), keys.end(), key) == keys.end()) {
                throw std::runtime_error(fmt::format("{}: unknown key; expected one of {}", at(kv.first, key.c_str()),
                                                     fmt::join(keys, ", ")));
            }
        }
        if (!root["name"] || !root["scene"])
            throw std::runtime_error(fmt::format("{}: expected 'name' and 'scene'", where));
        s.name = root["name"].as<std::string>();
        s.scene = root["scene"].as<std::string>();
        if (root["description"]) s.description = root["description"].as<std::string>();
        if (root["depth_mm"]) s.depth_mm = root["depth_mm"].as<double>();
        if (root["duration_s"]) s.duration_s = root["duration_s"].as<double>();
        if (!(s.duration_s > 0 && s.duration_s <= 3600)) {
            throw std::runtime_error(fmt::format("{}: {}: expected more than 0 and at most 3600",
                                                 at(root["duration_s"], "duration_s"), s.duration_s));
        }
        if (const YAML::Node m = root["metric"]) {
            const auto name = m.as<std::string>();
            const auto* found =
                std::find_if(std::begin(kMetrics), std::end(kMetrics), [&](const auto& k) { return name == k.second; });
            if (found == std::end(kMetrics)) {
                throw std::runtime_error(
                    fmt::format("{} '{}': expected fill, moving_rmse, fill_at_budget or "
                                "colour_coverage",
                                at(m, "metric"), name));
            }
            s.metric = found->first;
        }
        if (const YAML::Node c = root["ambient_changes"]) {
            if (!c.IsSequence()) throw std::runtime_error(at(c, "ambient_changes") + ": expected a list");
            for (const YAML::Node& a : c) {
                if (!a["t_s"] || !a["ambient"]) {
                    throw std::runtime_error(at(a, "ambient_changes") + ": expected t_s and ambient");
                }
                s.ambient_changes.push_back({a["t_s"].as<double>(), a["ambient"].as<double>()});
            }
        }
        if (const YAML::Node p = root["power"]) s.power = steps(p, at(p, "power"));
        if (const YAML::Node c = root["colour_wanted"]) s.colour_wanted = steps(c, at(c, "colour_wanted"));
        if (const YAML::Node o = root["object_nearer_than_mm"]) s.object_nearer_than_mm = o.as<double>();
        if (s.metric == Metric::MovingRmse && !(s.object_nearer_than_mm > 0)) {
            throw std::runtime_error(fmt::format(
                "{}: metric moving_rmse: expected object_nearer_than_mm (where the moving object is)", where));
        }
    } catch (const YAML::Exception& e) {
        throw std::runtime_error(fmt::format("{}: line {}: {}", where, e.mark.line + 1, e.msg));
    }
    return s;
}

Scenario load_scenario(const std::filesystem::path& path) {
    std::ifstream in(path);
    if (!in || std::filesystem::is_directory(path)) {
        throw std::runtime_error(fmt::format("{}: cannot read the scenario file (does it exist?)", path.string()));
    }
    std::ostringstream text;
    text << in.rdbuf();
    return parse_scenario(text.str(), path.string());
}

std::vector<Scenario> builtin_scenarios() {
    std::vector<Scenario> out;
    for (const char* yaml : kBuiltin) out.push_back(parse_scenario(yaml, "built-in scenario"));
    return out;
}

std::vector<std::string> builtin_scenario_names() {
    std::vector<std::string> names;
    for (const Scenario& s : builtin_scenarios()) names.push_back(s.name);
    return names;
}

Scenario scenario_from_argument(const std::string& name_or_path) {
    for (Scenario& s : builtin_scenarios()) {
        if (s.name == name_or_path) return s;
    }
    if (std::filesystem::exists(name_or_path)) return load_scenario(name_or_path);
    throw std::runtime_error(fmt::format("no built-in scenario or file '{}': expected one of {}, or a YAML file",
                                         name_or_path, fmt::join(builtin_scenario_names(), ", ")));
}

}  // namespace ergbd::scenario
