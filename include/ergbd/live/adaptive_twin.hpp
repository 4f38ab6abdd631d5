#pragma once
// The adaptive loop in the twin, on one thread and deterministic: the twin simulates a scan, the reconstruction
// makes its frame, the policy decides from it, and a switch stops the twin's projector `host_delay_us` after the
// frame was made (the host's reaction: a scan then showing is cut), dark for as long as a LightCrafter 4500's
// switch takes. The same seed gives the same scans, decisions and frames: what an evaluation of policies needs
// (the threaded `ergbd run --sim --adaptive` lets its decisions land where its queues let them).
//
//     ergbd::live::AdaptiveTwinOptions o;
//     o.simulation.duration_s = 2;
//     const auto run = ergbd::live::run_adaptive_twin(ergbd::sim::builtin_scene("duck"), ergbd::rig::default_rig(),
//                                                     ergbd::adapt::default_policy(), o,
//                                                     [](const ergbd::frames::Frame& f) { /* each frame */ });

#include <functional>
#include <optional>
#include <vector>

#include "ergbd/adapt/controller.hpp"
#include "ergbd/frames/frame.hpp"
#include "ergbd/reconstruct/reconstructor.hpp"
#include "ergbd/sim/simulate.hpp"

namespace ergbd::live {

struct AdaptiveTwinOptions {
    sim::SimulationOptions simulation;
    reconstruct::ReconstructOptions reconstruct;
    /// The rig the reconstruction uses, as a calibration gives it; the twin's true rig if none.
    std::optional<rig::Rig> calibrated;
    timestamp_us host_delay_us = 2000;  ///< from a frame made to the stop reaching the projector
    double bus_capacity_ev_per_s = 50e6;
    /// What the rig is told, over the run's time (seconds): the power left and whether colour is wanted.
    std::function<double(double t_s)> power = [](double) { return 1.0; };
    std::function<bool(double t_s)> colour_wanted = [](double) { return true; };
};

struct AdaptiveTwinRun {
    std::vector<adapt::Decision> switches;     ///< each switch made, with its reason
    std::vector<std::string> scan_sequences;   ///< per frame, the sequence its scan showed
    std::vector<double> scan_led;              ///< per frame, the LED currents its scan showed (Rule::led_current)
    std::vector<adapt::ScanStats> scan_stats;  ///< per frame, what the policy saw
    int frames = 0;
    timestamp_us dark_us = 0;  ///< the projector dark for the switches (none for a change of LED current alone)
    sim::SimulationCounts counts;
};

/// Runs the loop over the twin of `scene` whose projector holds the policy's sequences (its fallback first, the
/// reconstruction taking them all as candidates, with `options.calibrated` or the true rig). `on_frame` sees each
/// frame, the twin, and the ground truth of the frame's scan (its depth_pattern that of the scan's sequence; nullptr
/// for a moving scene's scan whose truth has gone: the twin keeps the last 16), before the policy decides.
using AdaptiveFrameCallback =
    std::function<void(const frames::Frame&, const sim::Simulator&, const sim::GroundTruth* truth)>;
AdaptiveTwinRun run_adaptive_twin(const sim::Scene& scene, const rig::Rig& rig, const adapt::Policy& policy,
                                  const AdaptiveTwinOptions& options, const AdaptiveFrameCallback& on_frame = {});

}  // namespace ergbd::live
