#pragma once
// A simulation written to a folder: the recording as the camera would write it, the rig, the ground truth, pictures
// to look at, and a manifest of everything that made it (docs/simulator.md lists the files).
//
//     const auto run = ergbd::sim::simulate_to_directory(scene, rig, sequence, options, "out/sim");
//     fmt::print("{} events, {} dropped\n", run.counts.sensor.read_out, run.counts.sensor.dropped);

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "ergbd/io/formats.hpp"
#include "ergbd/sim/simulate.hpp"

namespace ergbd::sim {

struct OutputOptions {
    EventFormat format = EventFormat::Evt2;  ///< as a Gen3 camera writes; Evt3 on request
    /// Called now and then with the share of the duration done (0-1).
    std::function<void(double)> progress{};
};

struct SimulationRun {
    SimulationCounts counts;
    double seconds = 0;        ///< wall time of it all
    double setup_seconds = 0;  ///< of which rendering the view and every pattern's light
    std::filesystem::path recording;
    std::vector<std::filesystem::path> files;  ///< everything written, the recording first
};

/// Simulates and writes `dir` (created if needed; files of the same names are replaced). Throws FileError when a
/// file cannot be written and std::invalid_argument for options out of range.
SimulationRun simulate_to_directory(const Scene& scene, const rig::Rig& rig, const pattern::Sequence& sequence,
                                    const SimulationOptions& options, const std::filesystem::path& dir,
                                    const OutputOptions& output = {});

/// The ground-truth images of `truth` in `dir`; returns the paths written.
std::vector<std::filesystem::path> write_ground_truth(const GroundTruth& truth, const std::filesystem::path& dir);

}  // namespace ergbd::sim
