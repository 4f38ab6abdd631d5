#pragma once
// The digital twin: a scene, a rig and a sequence in; CD events and TRIG_OUT edges out, batch by batch and in time
// order, as the camera would record them, with the ground truth they should decode to.
//
//     ergbd::sim::Simulator sim(ergbd::sim::builtin_scene("plane"), ergbd::rig::default_rig(),
//                               ergbd::pattern::make_sequence(ergbd::pattern::parse_sequence_name("M3L45")),
//                               {.duration_s = 0.05});
//     ergbd::EventBatch batch;
//     while (sim.next(batch)) writer->write(batch);
//
// The projector runs continuously: the recording starts at t = 0 while the end of a scan is still showing, the first
// ID pattern starts at first_scan_us, and scans follow back to back until duration_s. Between pattern switches the
// light of a static scene is constant, so the pixels are solved in closed form from one switch to the next
// (sim/sensor.hpp), one scan at a time; a moving scene is re-rendered every render_step_us, and mains flicker is
// followed in steps of a twentieth of its period. Memory is bounded by the events of a scan, not by the duration.
//
// The projector may hold several sequences (an adaptive policy's set): the first runs from the start, and
// switch_to() stops it at a given time (cutting the scan then showing), keeps the projector dark while its LUT is
// rewritten and validated, and starts another from its beginning; the ID pulses name each scan's sequence as before.

#include <cstdint>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "ergbd/io/events.hpp"
#include "ergbd/pattern/sequence.hpp"
#include "ergbd/rig/rig.hpp"
#include "ergbd/sim/scene.hpp"
#include "ergbd/sim/sensor.hpp"

namespace ergbd::sim {

struct SimulationOptions {
    double duration_s = 0.1;  ///< rig time simulated
    std::uint64_t seed = 1;   ///< everything random (mismatch, noise, latency, trigger jitter) follows from it
    SensorModel sensor{};
    int samples_per_side = 3;      ///< sub-pixel rays per pixel side (pattern edges, partial coverage)
    double trigger_jitter_us = 0;  ///< Gaussian sigma on each TRIG_OUT edge
    /// Moving scenes are re-rendered this often (each render at its step's middle), with this many rays a side.
    double render_step_us = 1000;
    int samples_per_side_dynamic = 1;
    timestamp_us first_scan_us = 1000;  ///< when the first ID pattern starts
};

/// What a decoder should find, per camera pixel (row-major images of the camera's size).
struct GroundTruth {
    cv::Mat1f depth;        ///< camera Z of the surface, mm; 0 where the pixel sees nothing
    cv::Mat3f albedo;       ///< linear RGB reflectance of the surface
    cv::Mat1f projector_x;  ///< orthogonal projector x lighting the pixel's centre; NaN if none
    cv::Mat1f projector_y;
    cv::Mat1b visible;  ///< 255 where the camera sees a surface the projector lights
    /// 1-based index m of the depth pattern (line or dot set) that lights the pixel most, among those whose light
    /// makes a pixel of nominal threshold fire within the exposure; 0 where none does. What the tagger should find.
    cv::Mat1w depth_pattern;
    cv::Mat3f white_light;  ///< linear RGB seen under the projector's full white plus the ambient (preview)
};

/// A copy of every image (GroundTruth's members share their pixels when copied).
GroundTruth deep_copy(const GroundTruth& gt);

/// Counts over the whole simulation.
struct SimulationCounts {
    SensorCounts sensor;
    std::uint64_t in_flight = 0;  ///< generated but still on their way to the bus when the recording ended
    std::uint64_t triggers = 0;   ///< trigger edges emitted
    int scans = 0;                ///< scans started
};

class Simulator {
public:
    /// Renders the view (Embree) and every pattern's irradiance. Throws std::invalid_argument for options out of
    /// range (the message names the option).
    Simulator(const Scene& scene, const rig::Rig& rig, const pattern::Sequence& sequence,
              const SimulationOptions& options);
    /// A projector holding several sequences, sequences.front() running from the start. Each distinct pattern's
    /// light is rendered once, however many sequences show it.
    Simulator(const Scene& scene, const rig::Rig& rig, const std::vector<pattern::Sequence>& sequences,
              const SimulationOptions& options);
    ~Simulator();
    Simulator(const Simulator&) = delete;
    Simulator& operator=(const Simulator&) = delete;

    /// Clears `batch` and fills it with what the camera records until the next pattern switch (CD events and
    /// trigger edges, time-ordered, after every earlier batch). Returns false, with an empty batch, at the end.
    bool next(EventBatch& batch);

    [[nodiscard]] double progress() const;      ///< share of the duration simulated, 0-1
    [[nodiscard]] timestamp_us now_us() const;  ///< everything before this time has been returned
    [[nodiscard]] timestamp_us end_us() const;
    [[nodiscard]] SimulationCounts counts() const;
    /// The truth of a still scene; its depth_pattern is that of the sequence running now.
    [[nodiscard]] const GroundTruth& ground_truth() const;
    /// A still scene's truth.depth_pattern under sequences()[index] (throws std::out_of_range for an index not held).
    [[nodiscard]] const cv::Mat1w& depth_pattern(int index) const;
    [[nodiscard]] const pattern::Sequence& sequence() const;  ///< the one running now (or, in a switch, next)
    [[nodiscard]] const std::vector<pattern::Sequence>& sequences() const;
    [[nodiscard]] int running() const;  ///< sequence()'s index in sequences()

    /// Switches to sequences()[index]: the sequence running is stopped at `at_us` (at or after now_us(); a scan
    /// then showing is cut short, its trigger line falling), the projector is dark for `dark_us` (its LEDs off
    /// while the LUT is rewritten and validated), and the new sequence starts from its ID. A later call before the
    /// stop replaces it. Throws std::invalid_argument for an index, a time or a duration out of range.
    void switch_to(int index, timestamp_us at_us, timestamp_us dark_us);
    /// The scan the next next() call starts (or continues), counting every scan from 0 whatever its sequence.
    [[nodiscard]] int next_scan() const;
    /// For a moving scene, the ground truth of the scan the last next() call simulated (at the scan's middle) and
    /// its index; nullptr (and -1) before the first scan and for static scenes, whose truth is ground_truth().
    [[nodiscard]] const GroundTruth* scan_ground_truth(int& scan) const;
    /// When scan k's ID pattern starts (k at most one past the scans of the sequence running now).
    [[nodiscard]] timestamp_us scan_start_us(int k) const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace ergbd::sim
