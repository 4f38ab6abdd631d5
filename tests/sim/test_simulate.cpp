// The whole simulator: events against the geometry, triggers against the sequence's timeline, the bus's limits,
// the written recording against the simulated events, and reproducibility.

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <optional>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core/utility.hpp>

#include "ergbd/io/reader.hpp"
#include "ergbd/sim/output.hpp"
#include "sim/line_geometry.hpp"
#include "test_support.hpp"

namespace ergbd::sim {
namespace {

pattern::Sequence one_line_sequence() {
    pattern::SequenceSpec spec = pattern::parse_sequence_name("M2L1");
    spec.first_column = 480;
    spec.line_width = 3;
    return pattern::make_sequence(spec);
}

EventBatch simulate_all(Simulator& sim) {
    EventBatch all;
    EventBatch batch;
    timestamp_us last = 0;
    while (sim.next(batch)) {
        for (const auto& e : batch.cd) {
            EXPECT_GE(e.t, last);  // time order across batches
            last = e.t;
        }
        all.cd.insert(all.cd.end(), batch.cd.begin(), batch.cd.end());
        all.triggers.insert(all.triggers.end(), batch.triggers.begin(), batch.triggers.end());
    }
    return all;
}

TEST(Simulator, EventsOfALineLandOnTheColumnTheGeometryPredicts) {
    const rig::Rig rig = rig::default_rig();
    const pattern::Sequence seq = one_line_sequence();
    SimulationOptions options;
    options.sensor = SensorModel::preset("ideal");
    options.duration_s = 1e-6 * static_cast<double>(options.first_scan_us + seq.duration_us);
    Simulator sim(builtin_scene("plane", 600), rig, seq, options);
    const EventBatch events = simulate_all(sim);
    // The line pattern is the scan's second: its ON events, counted per pixel.
    const timestamp_us on = sim.scan_start_us(0) + seq.patterns[0].period_us;
    std::map<int, std::map<int, int>> on_events;  // row -> column -> count
    for (const auto& e : events.cd) {
        if (e.p == 1 && e.t >= on && e.t < on + seq.patterns[1].exposure_us) ++on_events[e.y][e.x];
    }
    testing::expect_line_on_predicted_columns(rig, seq.lines[0].center_x(), 600.0, [&](int v) {
        double sum = 0;
        double n = 0;
        for (const auto& [x, count] : on_events[v]) {
            sum += x * count;
            n += count;
        }
        return std::pair{sum, n};
    });
    // The ground truth: the plane's depth wherever the camera sees it, and the line as depth pattern 1 where it
    // fires pixels.
    const GroundTruth& truth = sim.ground_truth();
    for (int y = 0; y < truth.depth.rows; y += 5) {
        for (int x = 0; x < truth.depth.cols; x += 5) ASSERT_NEAR(truth.depth(y, x), 600.0f, 1e-3f);
    }
    for (const auto& [y, row] : on_events) {
        for (const auto& [x, count] : row) EXPECT_EQ(truth.depth_pattern(y, x), 1) << x << "," << y;
    }
}

TEST(Simulator, TwoTriggerEdgesPerPatternAtTheTimelinesTimes) {
    const pattern::Sequence seq = pattern::make_sequence(pattern::parse_sequence_name("M3L23"));
    SimulationOptions options;
    options.sensor = SensorModel::preset("ideal");
    options.sensor.readout_rate_ev_per_s = 1e3;  // the pixels do not matter here
    options.sensor.queue_capacity = 1;
    options.duration_s = 0.03;
    Simulator sim(builtin_scene("plane", 600), rig::default_rig(), seq, options);
    const EventBatch events = simulate_all(sim);
    std::vector<pattern::TriggerEdge> expected;
    for (int k = 0; sim.scan_start_us(k) < sim.end_us(); ++k) {
        for (const auto& edge : seq.trigger_edges(sim.scan_start_us(k))) {
            if (edge.t < sim.end_us()) expected.push_back(edge);
        }
    }
    ASSERT_EQ(events.triggers.size(), expected.size());
    for (std::size_t i = 0; i < expected.size(); ++i) {
        EXPECT_EQ(events.triggers[i].t, expected[i].t) << i;
        EXPECT_EQ(events.triggers[i].p, expected[i].rising ? 1 : 0) << i;
        EXPECT_EQ(events.triggers[i].id, 0) << i;
    }
    // Pulse widths: the ID's names mode 3 (270 us), every other pattern 235 us.
    for (std::size_t i = 0; i + 1 < events.triggers.size(); i += 2) {
        const timestamp_us width = events.triggers[i + 1].t - events.triggers[i].t;
        const bool id = (i / 2) % seq.patterns.size() == 0;
        EXPECT_EQ(width, id ? 270 : 235) << i;
    }
    EXPECT_EQ(sim.counts().triggers, expected.size());
}

TEST(Simulator, ASceneLitAllAtOnceSaturatesTheBusAndTheDropsAreCounted) {
    SimulationOptions options;  // the default sensor: 50 Mev/s
    options.duration_s = 0.02;
    Simulator sim(builtin_scene("plane", 600), rig::default_rig(),
                  pattern::make_sequence(pattern::parse_sequence_name("M1")), options);
    const EventBatch events = simulate_all(sim);
    const SimulationCounts c = sim.counts();
    EXPECT_GT(c.sensor.dropped, c.sensor.generated / 4);
    EXPECT_GT(c.sensor.delayed, 0u);
    EXPECT_EQ(events.cd.size(), c.sensor.read_out);
    EXPECT_EQ(c.sensor.generated, c.sensor.read_out + c.sensor.dropped + c.in_flight);
    // Never more than 50 events in a microsecond, and the bus is busy at that rate for a while.
    std::map<timestamp_us, int> per_us;
    for (const auto& e : events.cd) ++per_us[e.t];
    int full = 0;
    for (const auto& [t, n] : per_us) {
        ASSERT_LE(n, 50) << t;
        full += n == 50;
    }
    EXPECT_GT(full, 1000);
}

TEST(Simulator, ALowerLedCurrentGivesTheLineFewerEvents) {
    // A log pixel answers the contrast of its step: a quarter of the LED's light over the same ambient is a smaller
    // step, so fewer threshold crossings on the lit line (the ideal sensor: no noise, no bus limit).
    const auto on_events = [](std::optional<std::array<int, 3>> current) {
        pattern::SequenceSpec spec = pattern::parse_sequence_name("M2L1");
        spec.first_column = 480;
        spec.led_current = current;
        SimulationOptions options;
        options.duration_s = 0.01;
        options.sensor = SensorModel::preset("ideal");
        Scene scene = builtin_scene("plane", 600);
        scene.ambient = 0.05;
        Simulator sim(scene, rig::default_rig(), pattern::make_sequence(spec), options);
        const EventBatch events = simulate_all(sim);
        return std::count_if(events.cd.begin(), events.cd.end(), [](const EventCD& e) { return e.p == 1; });
    };
    const auto full = on_events(std::nullopt);
    const auto quarter = on_events(std::array{26, 34, 33});
    EXPECT_GT(full, 1000);
    EXPECT_LT(quarter, 0.8 * static_cast<double>(full)) << quarter << " of " << full;
    EXPECT_GT(quarter, 0);
}

TEST(Simulator, TheSameSeedGivesTheSameEventsWhateverTheNumberOfThreads) {
    // The pixels are solved in stripes on OpenCV's threads and their events joined in stripe order. Three threads
    // first (once limited to one, TBB keeps the limit), then one: the same events, in the same order.
    const int threads = cv::getNumThreads();
    SimulationOptions options;
    options.duration_s = 0.03;
    const auto run = [&](int n) {
        cv::setNumThreads(n);
        Simulator sim(builtin_scene("duck"), rig::default_rig(),
                      pattern::make_sequence(pattern::parse_sequence_name("M3L45")), options);
        EventBatch events = simulate_all(sim);
        return std::pair{std::move(events), sim.counts()};
    };
    const auto [three, three_counts] = run(3);
    const auto [one, one_counts] = run(1);
    cv::setNumThreads(threads);
    ASSERT_GT(one.cd.size(), 100'000u);
    ASSERT_EQ(one.cd.size(), three.cd.size());
    EXPECT_TRUE(std::equal(one.cd.begin(), one.cd.end(), three.cd.begin()));
    EXPECT_EQ(one_counts.sensor.generated, three_counts.sensor.generated);
    EXPECT_EQ(one_counts.sensor.dropped, three_counts.sensor.dropped);
}

TEST(Simulator, AMovingScenesPathGivesAStillScenesEventsWhenNothingMoves) {
    // A moving scene is re-rendered and re-scheduled scan by scan; a still one has one periodic schedule. A scene
    // whose box is keyframed in place takes the first path under the second's light (up to the rounding of moving
    // the box by nothing): the same events, from the first scan on and before it (the projector runs continuously).
    SimulationOptions options;
    options.duration_s = 0.02;
    options.samples_per_side_dynamic = options.samples_per_side;
    const pattern::Sequence seq = pattern::make_sequence(pattern::parse_sequence_name("M3L45"));
    const Scene still = builtin_scene("duck");
    Scene held = still;
    Motion::Keyframe start;
    Motion::Keyframe later;
    later.t_s = 1;
    held.objects.back().motion.keyframes = {start, later};
    ASSERT_TRUE(held.moves());
    Simulator a(still, rig::default_rig(), seq, options);
    Simulator b(held, rig::default_rig(), seq, options);
    const EventBatch ea = simulate_all(a);
    const EventBatch eb = simulate_all(b);
    ASSERT_GT(ea.cd.size(), 250'000u);
    const double generated = static_cast<double>(a.counts().sensor.generated);
    EXPECT_NEAR(static_cast<double>(b.counts().sensor.generated), generated, 1e-3 * generated);
    EXPECT_NEAR(static_cast<double>(eb.cd.size()), static_cast<double>(ea.cd.size()),
                1e-3 * static_cast<double>(ea.cd.size()));
    // Per pixel, in the first two milliseconds (before the first scan and its ID flash) and overall.
    cv::Mat1i count_a(480, 640, 0);
    cv::Mat1i count_b(480, 640, 0);
    std::array<int, 2> early{0, 0};
    for (const auto& e : ea.cd) {
        ++count_a(e.y, e.x);
        early[0] += e.t < 2000;
    }
    for (const auto& e : eb.cd) {
        ++count_b(e.y, e.x);
        early[1] += e.t < 2000;
    }
    EXPECT_NEAR(early[1], early[0], early[0] / 200);
    EXPECT_LT(cv::countNonZero(count_a != count_b), 640 * 480 / 200);
}

using test::read_bytes;

class SimulatorFiles : public test::ScratchDir, public ::testing::WithParamInterface<EventFormat> {};

TEST_P(SimulatorFiles, TheRecordingDecodesToTheSimulatedEventsAndTheSameSeedGivesTheSameBytes) {
    const Scene scene = builtin_scene("colorchecker", 600);
    const rig::Rig rig = rig::default_rig();
    const pattern::Sequence seq = pattern::make_sequence(pattern::parse_sequence_name("M3L23"));
    SimulationOptions options;
    options.duration_s = 0.02;
    options.seed = 11;
    options.trigger_jitter_us = 2;
    const std::filesystem::path& dir = dir_;
    OutputOptions output;
    output.format = GetParam();
    const SimulationRun a = simulate_to_directory(scene, rig, seq, options, dir / "a", output);
    const SimulationRun b = simulate_to_directory(scene, rig, seq, options, dir / "b", output);
    SimulationOptions other = options;
    other.seed = 12;
    const SimulationRun c = simulate_to_directory(scene, rig, seq, other, dir / "c", output);

    const Recording recording = read_all(a.recording);
    Simulator sim(scene, rig, seq, options);
    const EventBatch events = simulate_all(sim);
    ASSERT_GT(events.cd.size(), 100'000u);
    ASSERT_EQ(recording.cd.size(), events.cd.size());
    for (std::size_t i = 0; i < events.cd.size(); ++i) ASSERT_EQ(recording.cd[i], events.cd[i]) << i;
    ASSERT_EQ(recording.triggers.size(), events.triggers.size());
    for (std::size_t i = 0; i < events.triggers.size(); ++i) ASSERT_EQ(recording.triggers[i], events.triggers[i]);

    EXPECT_EQ(read_bytes(a.recording), read_bytes(b.recording));
    EXPECT_NE(read_bytes(a.recording), read_bytes(c.recording));
    for (const char* name : {"depth.png", "albedo.png", "depth_pattern.png", "preview_events.png"}) {
        EXPECT_EQ(read_bytes(dir / "a" / name), read_bytes(dir / "b" / name)) << name;
    }
    // The manifest's counts are the run's.
    const auto manifest_bytes = read_bytes(dir / "a" / "manifest.json");
    const auto manifest = nlohmann::json::parse(manifest_bytes.begin(), manifest_bytes.end());
    EXPECT_EQ(manifest["seed"], 11);
    EXPECT_EQ(manifest["counts"]["read_out"], a.counts.sensor.read_out);
    EXPECT_EQ(manifest["counts"]["dropped"], a.counts.sensor.dropped);
    EXPECT_EQ(manifest["counts"]["generated"], a.counts.sensor.generated);
    EXPECT_EQ(manifest["sensor"]["threshold_on"], 0.25);
}

INSTANTIATE_TEST_SUITE_P(Formats, SimulatorFiles, ::testing::Values(EventFormat::Evt2, EventFormat::Evt3),
                         [](const auto& param) { return param.param == EventFormat::Evt2 ? "Evt2" : "Evt3"; });

TEST(Simulator, BadOptionsAreRefusedByName) {
    const Scene scene = builtin_scene("plane", 600);
    const pattern::Sequence seq = one_line_sequence();
    auto refused = [&](auto change, const std::string& word) {
        SimulationOptions o;
        change(o);
        try {
            Simulator sim(scene, rig::default_rig(), seq, o);
            ADD_FAILURE() << "accepted: " << word;
        } catch (const std::invalid_argument& e) {
            EXPECT_NE(std::string(e.what()).find(word), std::string::npos) << e.what();
        }
    };
    refused([](SimulationOptions& o) { o.duration_s = 0; }, "duration");
    refused([](SimulationOptions& o) { o.duration_s = std::nan(""); }, "duration");
    refused([](SimulationOptions& o) { o.samples_per_side = 0; }, "samples per side");
    refused([](SimulationOptions& o) { o.trigger_jitter_us = -3; }, "trigger jitter");
    refused([](SimulationOptions& o) { o.sensor.threshold_on = 0; }, "threshold_on");
    refused([](SimulationOptions& o) { o.sensor.refractory_us = std::nan(""); }, "refractory_us");
}

}  // namespace
}  // namespace ergbd::sim
