// Reconstruction speed: the tagging on one core, the frames' passes on OpenCV's threads (rows in parallel). The
// recording: 50 ms of M3L45 on the default scene ('duck'), simulated once.
//   - Tag: the sequencer and the per-event tagging (pattern, depth and 3D point, colour channel), decode excluded
//     (the floor: at least 50 Mev/s).
//   - TagAndAccumulate: the same plus the per-pixel scan state (votes, colour answers) and the frames of every scan.
//   - ReconstructRecording: everything from the EVT 2.0 bytes in memory, decode included.
//   - TagBaselineCopy: the events copied into the same output records, nothing else (the memory traffic alone).
// Counters: events per second of wall time.
//
//     make bench BENCH_ARGS='--benchmark_filter=Tag\|Reconstruct'

#include <filesystem>
#include <fstream>

#include <benchmark/benchmark.h>

#include "ergbd/io/reader.hpp"
#include "ergbd/io/writer.hpp"
#include "ergbd/reconstruct/reconstructor.hpp"
#include "ergbd/sim/simulate.hpp"

namespace {

using namespace ergbd;

struct Recording {
    rig::Rig rig = rig::default_rig();
    pattern::Sequence sequence = pattern::make_sequence(pattern::parse_sequence_name("M3L45"));
    std::vector<EventCD> cd;
    std::vector<EventExtTrigger> triggers;
    std::vector<trigger::PatternSlot> slots;
    double latency_us = 0;
    std::vector<std::uint8_t> raw;  // the same events as EVT 2.0
    Recording() {
        sim::SimulationOptions o;
        o.duration_s = 0.05;
        sim::Simulator s(sim::builtin_scene("duck"), rig, sequence, o);
        const auto path = std::filesystem::temp_directory_path() / "ergbd_bench_reconstruct.raw";
        {
            auto writer = open_writer(path, EventFormat::Evt2, {.geometry = {rig.camera.width, rig.camera.height}});
            EventBatch b;
            while (s.next(b)) {
                cd.insert(cd.end(), b.cd.begin(), b.cd.end());
                triggers.insert(triggers.end(), b.triggers.begin(), b.triggers.end());
                writer->write(b);
            }
            writer->close();
        }
        std::ifstream in(path, std::ios::binary);
        const std::vector<char> bytes(std::istreambuf_iterator<char>(in), {});
        raw.assign(bytes.begin(), bytes.end());
        std::filesystem::remove(path);
        trigger::Sequencer seq({sequence});
        seq.push(triggers);
        seq.finish();
        slots.assign(seq.slots().begin(), seq.slots().end());
        latency_us = tag::estimate_latency(cd, slots, {sequence}).latency_us;
    }
};

const Recording& recording() {
    static const Recording r;
    return r;
}

void count_events(benchmark::State& state, const Recording& r) {
    state.counters["events_per_s"] = benchmark::Counter(
        static_cast<double>(r.cd.size()) * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

// points: each depth event's 3D point (what a reader of the tagged events wants), or its depth alone (what the
// frames need).
void tag_events(benchmark::State& state, bool points) {
    const Recording& r = recording();
    const auto tables = std::make_shared<depth::Lookups>(r.rig, std::vector{r.sequence});
    static_cast<void>(tables->get(0));  // the tables, built once per rig and sequence
    tag::TaggerOptions options;
    options.latency_us = r.latency_us;
    options.points = points;
    std::vector<tag::TaggedEvent> out;
    out.reserve(r.cd.size());
    for (auto _ : state) {
        state.PauseTiming();
        trigger::Sequencer seq({r.sequence});
        tag::Tagger tagger(tables, options);
        out.clear();
        state.ResumeTiming();
        seq.push(r.triggers);
        seq.finish();
        for (const auto& slot : seq.slots()) tagger.add_slot(slot);
        tagger.tag(r.cd, out);
        benchmark::DoNotOptimize(out.data());
    }
    count_events(state, r);
}
void BM_Tag(benchmark::State& state) {
    tag_events(state, true);
}
BENCHMARK(BM_Tag)->Unit(benchmark::kMillisecond)->UseRealTime();
void BM_TagDepthAlone(benchmark::State& state) {
    tag_events(state, false);
}
BENCHMARK(BM_TagDepthAlone)->Unit(benchmark::kMillisecond)->UseRealTime();

// The baseline: the same events copied into the same output records, nothing looked up.
void BM_TagBaselineCopy(benchmark::State& state) {
    const Recording& r = recording();
    std::vector<tag::TaggedEvent> out(r.cd.size());
    for (auto _ : state) {
        for (std::size_t i = 0; i < r.cd.size(); ++i) {
            out[i].t = r.cd[i].t;
            out[i].x = r.cd[i].x;
            out[i].y = r.cd[i].y;
            out[i].p = r.cd[i].p;
        }
        benchmark::DoNotOptimize(out.data());
        benchmark::ClobberMemory();
    }
    count_events(state, r);
}
BENCHMARK(BM_TagBaselineCopy)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_TagAndAccumulate(benchmark::State& state) {
    const Recording& r = recording();
    const auto tables = std::make_shared<depth::Lookups>(r.rig, std::vector{r.sequence});
    static_cast<void>(tables->get(0));
    std::vector<tag::TaggedEvent> out;
    out.reserve(r.cd.size());
    for (auto _ : state) {
        state.PauseTiming();
        tag::Tagger tagger(tables, {.latency_us = r.latency_us});
        frames::ScanAccumulator acc(tables);
        out.clear();
        state.ResumeTiming();
        for (const auto& slot : r.slots) tagger.add_slot(slot);
        tagger.tag(r.cd, out);
        acc.add(out);
        acc.finish();
        benchmark::DoNotOptimize(acc.take_frames().size());
    }
    count_events(state, r);
}
BENCHMARK(BM_TagAndAccumulate)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ReconstructRecording(benchmark::State& state) {
    const Recording& r = recording();
    for (auto _ : state) {
        auto reader = open_memory_reader(r.raw, "bench.raw");
        reconstruct::Reconstructor rec(r.rig, {r.sequence});
        EventBatch b;
        while (reader->read(b)) {
            rec.push(b);
            static_cast<void>(rec.take_frames());
        }
        rec.finish();
        benchmark::DoNotOptimize(rec.take_frames().size());
    }
    count_events(state, r);
}
BENCHMARK(BM_ReconstructRecording)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
