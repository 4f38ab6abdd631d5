// The adaptive loop closed in the twin: the policy decides from the reconstruction's frames, the twin's projector
// switches as a LightCrafter 4500 would (dark while its LUT is rewritten), and the reconstruction, from the events
// and triggers alone, follows the change.

#include <gtest/gtest.h>

#include <numeric>

#include "ergbd/live/adaptive_sink.hpp"
#include "ergbd/live/adaptive_twin.hpp"
#include "ergbd/live/pipeline.hpp"
#include "ergbd/pattern/lightcrafter.hpp"
#include "ergbd/sim/scene.hpp"

namespace ergbd::adapt {
namespace {

// Keeps the frames' sequences and spans.
class FrameLog final : public live::Sink {
public:
    void take(const live::Output& output) override {
        for (const frames::Frame& f : output.frames) frames.push_back({f.sequence, f.start, f.end});
    }
    void finish(const live::RunReport&) override {}
    struct Span {
        int sequence = 0;
        timestamp_us start = 0, end = 0;
    };
    std::vector<Span> frames;
};

// A rule that always holds: the first decision switches M3L45 to M3L23, and the hold keeps it there.
Policy always_m3l23() {
    return parse_policy(R"(
sequences: [M3L45, M3L23]
fallback: M3L45
rules:
  - name: always
    when: {signal: fill, below: 2}
    use: M3L23
)",
                        "test");
}

pattern::lcr4500::SwitchCost m3l45_to_m3l23() {
    const auto flash =
        pattern::lcr4500::make_flash_set({pattern::make_sequence(pattern::parse_sequence_name("M3L45")),
                                          pattern::make_sequence(pattern::parse_sequence_name("M3L23"))});
    return pattern::lcr4500::switch_cost(pattern::lcr4500::switch_stream(flash.programs[1]), flash.programs[0],
                                         flash.programs[1]);
}

TEST(TwinLoop, TheTwinSwitchesAsThePolicyDecidesAndTheReconstructionFollows) {
    const Policy policy = always_m3l23();
    std::vector<pattern::Sequence> set;
    for (const auto& name : policy.sequences) set.push_back(pattern::make_sequence(pattern::parse_sequence_name(name)));
    sim::SimulationOptions options;
    options.duration_s = 0.9;
    auto source = live::simulator_source(sim::builtin_scene("plane", 600), rig::default_rig(), set, options);
    live::AdaptiveSink adaptive(policy, 1.0, true, 50e6, [&](const Decision& d) { source->request(d.to); });
    FrameLog log;
    live::RunOptions run_options;
    const live::RunReport report = live::run(*source, rig::default_rig(), set, {&adaptive, &log}, run_options);

    EXPECT_EQ(adaptive.switches(), 1u);
    ASSERT_EQ(source->switches(), 1);
    // Dark as long as the LightCrafter's switch takes by its model: the stream's reports, the waits, the images.
    const auto cost = m3l45_to_m3l23();
    EXPECT_EQ(source->dark_us(), cost.total().count());
    EXPECT_GT(cost.total().count(), 100'000);  // a tenth of a second at least: stop, validation, images

    // Frames of M3L45, then (after the dark) only of M3L23; no frame spans the dark.
    ASSERT_GE(log.frames.size(), 10u);
    std::size_t k = 0;
    while (k < log.frames.size() && log.frames[k].sequence == 0) ++k;
    ASSERT_GT(k, 0u);
    ASSERT_LT(k, log.frames.size());
    for (std::size_t i = k; i < log.frames.size(); ++i) EXPECT_EQ(log.frames[i].sequence, 1) << "frame " << i;
    const timestamp_us gap = log.frames[k].start - log.frames[k - 1].end;
    EXPECT_GE(gap, cost.total().count());
    EXPECT_LE(gap, cost.total().count() + 2 * set[0].duration_us);  // the scan cut by the stop, at most
    EXPECT_EQ(report.sequencer.changes, 1u);
    EXPECT_EQ(report.scans_per_sequence[1], log.frames.size() - k);
    // Every event accounted for, the cut scan's among them.
    EXPECT_EQ(std::accumulate(report.outcomes.begin(), report.outcomes.end(), std::uint64_t{0}), report.events);
}

TEST(AdaptiveTwin, TheSameSeedGivesTheSameRunAndTheStopComesTheHostsDelayAfterTheFrame) {
    live::AdaptiveTwinOptions options;
    options.simulation.duration_s = 0.75;
    std::vector<timestamp_us> starts, made;  // each frame's start, and when the twin had simulated to then
    const auto run = live::run_adaptive_twin(sim::builtin_scene("plane", 600), rig::default_rig(), always_m3l23(),
                                             options, [&](const frames::Frame& f, const sim::Simulator& twin, const sim::GroundTruth*) {
                                                 starts.push_back(f.start);
                                                 made.push_back(twin.now_us());
                                             });
    ASSERT_EQ(run.switches.size(), 1u);
    EXPECT_EQ(run.switches[0].text(), "scan 0: M3L45 -> M3L23: always: fill 1 < 2");
    const auto cost = m3l45_to_m3l23();
    EXPECT_EQ(run.dark_us, cost.total().count());
    // Scan 0's frame is made when the twin has simulated three scans: scan 1's patterns match M3L23's up to its end,
    // so only scan 2's ID tells it, and scan 0 closes when scan 1's events come through. The stop lands the host's
    // delay after, cutting the scan showing, and M3L23 starts after the dark.
    const timestamp_us d0 = pattern::make_sequence(pattern::parse_sequence_name("M3L45")).duration_us;
    EXPECT_EQ(made[0], options.simulation.first_scan_us + 3 * d0);
    const timestamp_us stop = made[0] + options.host_delay_us;
    std::size_t k = 0;
    while (k < run.scan_sequences.size() && run.scan_sequences[k] == "M3L45") ++k;
    ASSERT_LT(k, run.scan_sequences.size());
    EXPECT_LE(k, 4u);  // scans 0 to 2, and the cut scan 3 if its patterns already told it from M3L23
    EXPECT_EQ(starts[k], stop + cost.total().count());
    for (std::size_t i = k; i < run.scan_sequences.size(); ++i) EXPECT_EQ(run.scan_sequences[i], "M3L23");
    // Deterministic: the same again.
    const auto again =
        live::run_adaptive_twin(sim::builtin_scene("plane", 600), rig::default_rig(), always_m3l23(), options);
    EXPECT_EQ(again.scan_sequences, run.scan_sequences);
    EXPECT_EQ(again.counts.sensor.read_out, run.counts.sensor.read_out);
}

}  // namespace
}  // namespace ergbd::adapt
