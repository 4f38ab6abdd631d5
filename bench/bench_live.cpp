// The live runtime's speed: 1 s of the default scene (M3L45 on 'duck', 15 M events, simulated once and written as
// EVT 2.0) through `ergbd run --replay --max-speed`'s pipeline (reading, tagging, frames and sinks on their own
// threads), beside the baseline in the same run: the same file through one Reconstructor on the calling thread.
// Counter: seconds of recording per second of wall time (the floor: 1.67, a second in 0.6 s).
//
//     make bench BENCH_ARGS='--benchmark_filter=Live'

#include <filesystem>

#include <benchmark/benchmark.h>

#include "ergbd/live/pipeline.hpp"
#include "ergbd/sim/output.hpp"

namespace {

using namespace ergbd;

struct Recorded {
    std::filesystem::path dir = std::filesystem::temp_directory_path() / "ergbd_bench_live";
    std::filesystem::path file;
    rig::Rig rig = rig::default_rig();
    pattern::Sequence sequence = pattern::make_sequence(pattern::parse_sequence_name("M3L45"));
    Recorded() {
        sim::SimulationOptions o;
        o.duration_s = 1.0;
        file = sim::simulate_to_directory(sim::builtin_scene("duck"), rig, sequence, o, dir).recording;
    }
    ~Recorded() { std::filesystem::remove_all(dir); }
};

const Recorded& recorded() {
    static const Recorded r;
    return r;
}

// Counts the frames, as a sink that does nothing else.
class CountingSink final : public live::Sink {
public:
    std::size_t frames = 0;
    void take(const live::Output& output) override { frames += output.frames.size(); }
    void finish(const live::RunReport&) override {}
};

void BM_LiveReplayAtFullSpeed(benchmark::State& state) {
    const Recorded& r = recorded();
    double data_s = 0;
    for (auto _ : state) {
        auto source = live::replay_source(r.file, {.speed = 1, .max_speed = true});
        CountingSink sink;
        const live::RunReport report = live::run(*source, r.rig, {r.sequence}, {&sink});
        data_s += report.data_seconds();
        benchmark::DoNotOptimize(sink.frames);
    }
    state.counters["recording_s_per_s"] = benchmark::Counter(data_s, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_LiveReplayAtFullSpeed)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

void BM_LiveBaselineOneThread(benchmark::State& state) {
    const Recorded& r = recorded();
    double data_s = 0;
    for (auto _ : state) {
        auto reader = open_reader(r.file);
        reconstruct::Reconstructor rec(r.rig, {r.sequence});
        EventBatch b;
        timestamp_us first = -1, last = 0;
        std::size_t frames = 0;
        while (reader->read(b)) {
            if (!b.cd.empty()) {
                if (first < 0) first = b.cd.front().t;
                last = b.cd.back().t;
            }
            rec.push(b);
            frames += rec.take_frames().size();
        }
        rec.finish();
        frames += rec.take_frames().size();
        data_s += 1e-6 * static_cast<double>(last - first);
        benchmark::DoNotOptimize(frames);
    }
    state.counters["recording_s_per_s"] = benchmark::Counter(data_s, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_LiveBaselineOneThread)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

}  // namespace
