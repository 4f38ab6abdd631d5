#include "ergbd/live/adaptive_twin.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <optional>

#include "ergbd/adapt/scan_meter.hpp"
#include "ergbd/pattern/lightcrafter.hpp"

namespace ergbd::live {

AdaptiveTwinRun run_adaptive_twin(const sim::Scene& scene, const rig::Rig& rig, const adapt::Policy& policy,
                                  const AdaptiveTwinOptions& options, const AdaptiveFrameCallback& on_frame) {
    policy.check();
    // What the projector holds: the policy's sequences (its fallback first; the reconstruction's candidates, which
    // the triggers tell apart), then each rule's choice of a sequence at a lower or higher LED current (the same
    // pulses: the reconstruction sees that sequence). With any such choice every program sets its currents, so
    // that a switch back restores them.
    std::vector<std::pair<std::string, double>> programs{{policy.fallback, 1.0}};
    for (const auto& choice : policy.choices()) {
        if (choice != programs.front()) programs.push_back(choice);
    }
    const bool currents = std::any_of(programs.begin(), programs.end(), [](const auto& p) { return p.second != 1; });
    std::vector<pattern::Sequence> set, candidates;
    for (const auto& [name, led] : programs) {
        pattern::SequenceSpec spec = pattern::parse_sequence_name(name);
        if (currents) {
            spec.led_current = std::array<int, 3>{};
            for (std::size_t c = 0; c < 3; ++c) {
                (*spec.led_current)[c] =
                    std::clamp(static_cast<int>(std::lround(led * pattern::kDefaultLedCurrent[c])), 1, 255);
            }
        }
        set.push_back(pattern::make_sequence(spec));
        if (led == 1) candidates.push_back(set.back());
    }
    const pattern::lcr4500::FlashSet flash = pattern::lcr4500::make_flash_set(set);
    const auto index_of = [&](const std::string& name, double led) {
        return static_cast<int>(std::find(programs.begin(), programs.end(), std::pair{name, led}) - programs.begin());
    };
    // When each program started showing (the first at 0): a frame's scan showed the last one started before it.
    std::vector<std::pair<timestamp_us, int>> shown{{0, 0}};
    const auto program_of = [&](const frames::Frame& f) {
        int k = 0;
        for (const auto& [from, program] : shown) {
            if (from <= f.start) k = program;
        }
        return k;
    };
    sim::Simulator twin(scene, rig, set, options.simulation);
    reconstruct::Reconstructor reconstruction(options.calibrated.value_or(rig), candidates, options.reconstruct);
    adapt::Controller controller(policy);
    adapt::ScanMeter meter(10, options.bus_capacity_ev_per_s);
    AdaptiveTwinRun run;
    EventBatch batch;
    // A moving scene's truth changes scan by scan, and a frame comes a few scans after its scan: the recent ones.
    std::deque<std::pair<int, sim::GroundTruth>> scan_truths;
    const auto keep_scan_truth = [&] {
        int k = -1;
        const sim::GroundTruth* t = twin.scan_ground_truth(k);
        if (t == nullptr || (!scan_truths.empty() && scan_truths.back().first == k)) return;
        scan_truths.emplace_back(k, sim::deep_copy(*t));
        if (scan_truths.size() > 16) scan_truths.pop_front();
    };
    const auto truth_of = [&](const frames::Frame& f) -> std::optional<sim::GroundTruth> {
        if (!scene.moves()) {
            sim::GroundTruth t = twin.ground_truth();
            t.depth_pattern = twin.depth_pattern(program_of(f));
            return t;
        }
        for (const auto& [k, t] : scan_truths) {
            if (k == f.last_scan) return t;
        }
        return std::nullopt;
    };
    const auto decide = [&](const frames::Frame& f) {
        ++run.frames;
        const int program = program_of(f);
        run.scan_sequences.push_back(candidates[static_cast<std::size_t>(f.sequence)].name);
        run.scan_led.push_back(programs[static_cast<std::size_t>(program)].second);
        if (on_frame) {
            const std::optional<sim::GroundTruth> truth = truth_of(f);
            on_frame(f, twin, truth ? &*truth : nullptr);
        }
        adapt::ScanStats stats = meter.measure(f);
        const double t_s = 1e-6 * static_cast<double>(f.end);
        stats.power = options.power(t_s);
        stats.colour_wanted = options.colour_wanted(t_s);
        run.scan_stats.push_back(stats);
        const adapt::Decision d = controller.decide(stats);
        if (!d.switched()) return;
        run.switches.push_back(d);
        const int to = index_of(d.to, d.to_led);
        const timestamp_us at = twin.now_us() + options.host_delay_us;
        if (d.to == d.from) {
            // The same sequence at another current: the currents alone are written while the projector runs on (the
            // twin starts the sequence again from its ID there, losing the scan showing).
            twin.switch_to(to, at + pattern::lcr4500::led_current_cost().total().count(), 0);
        } else {
            const auto dark = pattern::lcr4500::switch_cost(flash, twin.running(), to).total().count();
            twin.switch_to(to, at, dark);
            run.dark_us += dark;
        }
        shown.emplace_back(at, to);
    };
    while (twin.next(batch)) {
        keep_scan_truth();
        reconstruction.push(batch);
        for (const frames::Frame& f : reconstruction.take_frames()) {
            decide(f);
        }
    }
    reconstruction.finish();
    for (const frames::Frame& f : reconstruction.take_frames()) decide(f);
    run.counts = twin.counts();
    return run;
}

}  // namespace ergbd::live
