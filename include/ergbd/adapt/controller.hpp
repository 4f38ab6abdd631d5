#pragma once
// Adaptive structured light (the paper's "ASL"): after each scan the controller chooses the next scan's sequence
// from the set the projector holds, by rules over what a rig measures of its scans (bus load, depth fill, motion,
// ambient light) and what it is told (the power left, whether colour is wanted). A policy is a YAML file a user
// edits: the sequences, the default, the rules in priority order, each with a threshold and a release level (the
// hysteresis that keeps a signal hovering at a threshold from switching back and forth), and a minimum number of
// scans between two switches. Every decision carries its reason.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace ergbd::adapt {

/// What the rig measured of the scan just done, and what it is told from outside.
struct ScanStats {
    std::int64_t scan = 0;
    double bus_load = 0;   ///< events read per second of event time against the bus capacity, 0-1
    double fill = 1;       ///< the share of the lit pixels the scan gave a depth
    double motion_mm = 0;  ///< the median change of depth from the scan before, mm
    double ambient = 0;    ///< events per pixel per second during the blank ID pattern
    double power = 1;      ///< the power budget left, 0-1
    bool colour_wanted = true;
};

/// The signals a rule can test, by name.
inline constexpr const char* kSignals[] = {"bus_load", "fill", "motion_mm", "ambient", "power", "colour_wanted"};
/// A signal's value (colour_wanted: 0 or 1); throws std::invalid_argument for a name not in kSignals.
double signal_value(const ScanStats& stats, const std::string& signal);

struct Rule {
    std::string name;  ///< what the log calls it
    std::string signal;
    bool above = true;  ///< holds when the signal rises above `threshold` (false: falls below it)
    double threshold = 0;
    double release = 0;  ///< once holding, it lets go only past this (below it for `above`, above it otherwise)
    std::string use;     ///< the sequence it chooses
    /// and its LED currents, as a share of the power-up ones (pattern::kDefaultLedCurrent): a lower current draws
    /// less power, and changing only the current needs no stop of the projector
    double led_current = 1;
};

struct Policy {
    std::vector<std::string> sequences;  ///< what the projector holds, by name
    std::string fallback;                ///< when no rule holds
    std::vector<Rule> rules;             ///< in priority order: the first that holds chooses
    int hold_scans = 3;                  ///< at least this many scans between two switches
    /// Throws std::invalid_argument naming what is wrong (a sequence not held, an unknown signal, a release on the
    /// wrong side of its threshold).
    void check() const;
    /// What the projector may be asked to show: each sequence at its LED currents (1), and each rule's choice at its
    /// own, each once.
    [[nodiscard]] std::vector<std::pair<std::string, double>> choices() const;
};

/// The paper's priorities: lines before dots; when the power runs low, a lower LED current; when the bus saturates,
/// no colour flashes; when the scene moves fast, fewer lines (a faster scan); else M3L45-gap (the paper's M3L45 with
/// a dark gap after each pattern: a scan takes twice as long, but still scenes get the most depth and colour,
/// docs/adaptive.md).
Policy default_policy();
/// A policy file (docs/adaptive.md); throws std::runtime_error naming the file, the line and the key.
Policy load_policy(const std::filesystem::path& path);
Policy parse_policy(const std::string& yaml, const std::string& where);

struct Decision {
    std::int64_t scan = 0;
    std::string from, to;  ///< the sequence of the scan done, and of the next
    std::string reason;    ///< what holds (or held it back), e.g. "fast motion: motion_mm 38 > 20"
    double from_led = 1, to_led = 1;  ///< their LED currents (Rule::led_current)
    [[nodiscard]] bool switched() const { return from != to || from_led != to_led; }
    /// "scan 412: M3L45 -> M3L23: fast motion: motion_mm 38 > 20"; a current not the power-up one as
    /// "M3L45 at 15% LED"
    [[nodiscard]] std::string text() const;
};

class Controller {
public:
    explicit Controller(Policy policy);
    /// After each scan, in order: the sequence for the next.
    Decision decide(const ScanStats& stats);
    [[nodiscard]] const std::string& current() const { return current_; }
    [[nodiscard]] double current_led() const { return current_led_; }
    [[nodiscard]] const Policy& policy() const { return policy_; }

private:
    Policy policy_;
    std::vector<bool> holding_;  // per rule
    std::string current_;
    double current_led_ = 1;
    std::int64_t last_switch_;
};

}  // namespace ergbd::adapt
