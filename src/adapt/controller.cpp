#include "ergbd/adapt/controller.hpp"

#include <algorithm>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "ergbd/pattern/sequence.hpp"

namespace ergbd::adapt {

double signal_value(const ScanStats& s, const std::string& signal) {
    if (signal == "bus_load") return s.bus_load;
    if (signal == "fill") return s.fill;
    if (signal == "motion_mm") return s.motion_mm;
    if (signal == "ambient") return s.ambient;
    if (signal == "power") return s.power;
    if (signal == "colour_wanted") return s.colour_wanted ? 1 : 0;
    throw std::invalid_argument(fmt::format("no signal '{}': expected one of {}", signal, fmt::join(kSignals, ", ")));
}

void Policy::check() const {
    if (sequences.empty()) throw std::invalid_argument("a policy holds at least one sequence");
    for (const std::string& name : sequences) (void)pattern::parse_sequence_name(name);  // throws naming it
    const auto held = [&](const std::string& name, const std::string& what) {
        if (std::find(sequences.begin(), sequences.end(), name) == sequences.end()) {
            throw std::invalid_argument(fmt::format("{} uses {}, which the projector does not hold ({})", what, name,
                                                    fmt::join(sequences, ", ")));
        }
    };
    held(fallback, "the fallback");
    for (const Rule& r : rules) {
        (void)signal_value({}, r.signal);
        held(r.use, fmt::format("rule '{}'", r.name));
        if (!(r.led_current > 0 && r.led_current <= 1.8)) {
            throw std::invalid_argument(fmt::format(
                "rule '{}': led_current {}: expected more than 0 and at most 1.8 (of the power-up current)", r.name,
                r.led_current));
        }
        if (r.above ? r.release > r.threshold : r.release < r.threshold) {
            throw std::invalid_argument(fmt::format("rule '{}': release {} is on the wrong side of its threshold {}",
                                                    r.name, r.release, r.threshold));
        }
    }
    if (hold_scans < 1) throw std::invalid_argument(fmt::format("hold_scans {}: expected at least 1", hold_scans));
}

std::vector<std::pair<std::string, double>> Policy::choices() const {
    std::vector<std::pair<std::string, double>> out;
    for (const std::string& name : sequences) out.emplace_back(name, 1.0);
    for (const Rule& r : rules) {
        if (std::find(out.begin(), out.end(), std::pair{r.use, r.led_current}) == out.end()) {
            out.emplace_back(r.use, r.led_current);
        }
    }
    return out;
}

Policy default_policy() {
    Policy p;
    p.sequences = {"M3L45-gap", "M3L45", "M3L23", "M2L45", "M2L23"};
    p.fallback = "M3L45-gap";
    p.rules = {
        {"power low", "power", false, 0.2, 0.3, "M3L45-gap", 0.33},
        {"bus saturated", "bus_load", true, 0.95, 0.8, "M2L45"},
        {"fast motion", "motion_mm", true, 20, 10, "M3L23"},
        {"no colour wanted", "colour_wanted", false, 0.5, 0.5, "M2L45"},
    };
    p.hold_scans = 3;
    p.check();
    return p;
}

Policy parse_policy(const std::string& yaml, const std::string& where) {
    YAML::Node root;
    try {
        root = YAML::Load(yaml);
    } catch (const YAML::Exception& e) {
        throw std::runtime_error(fmt::format("{}: line {}: {}", where, e.mark.line + 1, e.msg));
    }
    const auto at = [&](const YAML::Node& n) { return fmt::format("{}: line {}", where, n.Mark().line + 1); };
    Policy p;
    try {
        if (!root.IsMap()) throw std::runtime_error(fmt::format("{}: expected a map with 'sequences'", where));
        const YAML::Node sequences = root["sequences"];
        if (!sequences || !sequences.IsSequence())
            throw std::runtime_error(fmt::format("{}: expected a list 'sequences'", where));
        p.sequences = sequences.as<std::vector<std::string>>();
        p.fallback = root["fallback"] ? root["fallback"].as<std::string>() : p.sequences.front();
        if (root["hold_scans"]) p.hold_scans = root["hold_scans"].as<int>();
        for (const YAML::Node& r : root["rules"]) {
            Rule rule;
            rule.name = r["name"] ? r["name"].as<std::string>() : "";
            const YAML::Node when = r["when"];
            if (!when || !when["signal"] || (!when["above"] == !when["below"])) {
                throw std::runtime_error(
                    fmt::format("{}: rule '{}': expected 'when' with a signal and one of 'above' "
                                "or 'below'",
                                at(r), rule.name));
            }
            rule.signal = when["signal"].as<std::string>();
            rule.above = static_cast<bool>(when["above"]);
            rule.threshold = (rule.above ? when["above"] : when["below"]).as<double>();
            rule.release = when["release"] ? when["release"].as<double>() : rule.threshold;
            if (!r["use"]) throw std::runtime_error(fmt::format("{}: rule '{}': expected 'use'", at(r), rule.name));
            rule.use = r["use"].as<std::string>();
            if (r["led_current"]) rule.led_current = r["led_current"].as<double>();
            if (rule.name.empty()) rule.name = rule.signal;
            p.rules.push_back(rule);
        }
    } catch (const YAML::Exception& e) {
        throw std::runtime_error(fmt::format("{}: line {}: {}", where, e.mark.line + 1, e.msg));
    }
    try {
        p.check();
    } catch (const std::invalid_argument& e) {
        throw std::runtime_error(fmt::format("{}: {}", where, e.what()));
    }
    return p;
}

Policy load_policy(const std::filesystem::path& path) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error(fmt::format("{}: cannot read the policy", path.string()));
    std::stringstream text;
    text << in.rdbuf();
    return parse_policy(text.str(), path.string());
}

std::string Decision::text() const {
    const auto shown = [](const std::string& name, double led) {
        return led == 1 ? name : fmt::format("{} at {:.0f}% LED", name, 100 * led);
    };
    return fmt::format("scan {}: {} -> {}: {}", scan, shown(from, from_led), shown(to, to_led), reason);
}

Controller::Controller(Policy policy)
    : policy_(std::move(policy)),
      holding_(policy_.rules.size(), false),
      current_(policy_.fallback),
      last_switch_(std::numeric_limits<std::int64_t>::min() / 2) {
    policy_.check();
}

Decision Controller::decide(const ScanStats& stats) {
    // Each rule holds from when its signal passes the threshold until it passes back beyond the release.
    std::string why;
    const Rule* chosen = nullptr;
    for (std::size_t r = 0; r < policy_.rules.size(); ++r) {
        const Rule& rule = policy_.rules[r];
        const double v = signal_value(stats, rule.signal);
        const bool on = rule.above ? (holding_[r] ? v > rule.release : v > rule.threshold)
                                   : (holding_[r] ? v < rule.release : v < rule.threshold);
        holding_[r] = on;
        if (on && chosen == nullptr) {
            chosen = &rule;
            const bool past = rule.above ? v > rule.threshold : v < rule.threshold;
            why = fmt::format("{}: {} {:.3g} {} {:.3g}{}", rule.name, rule.signal, v, rule.above ? ">" : "<",
                              past ? rule.threshold : rule.release, past ? "" : ", its release");
        }
    }
    const std::string wanted = chosen != nullptr ? chosen->use : policy_.fallback;
    const double wanted_led = chosen != nullptr ? chosen->led_current : 1.0;
    if (chosen == nullptr) why = "no rule holds";
    Decision d{stats.scan, current_, current_, why, current_led_, current_led_};
    if (wanted != current_ || wanted_led != current_led_) {
        if (stats.scan - last_switch_ < policy_.hold_scans) {
            d.reason = fmt::format("{}, but held: {} scans since the last switch, {} wanted", why,
                                   stats.scan - last_switch_, policy_.hold_scans);
        } else {
            d.to = current_ = wanted;
            d.to_led = current_led_ = wanted_led;
            last_switch_ = stats.scan;
        }
    }
    return d;
}

}  // namespace ergbd::adapt
