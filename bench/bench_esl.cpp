// E-RGB-D against ESL, wall time per depth frame in the same run (both on OpenCV's threads): the paper's speed
// comparison as a benchmark. The recording: 55 ms of M3L45 on the default scene ('duck'); the frame: its third scan
// (scan 2).
//   - ErgbdScan: tagging that scan's events (sequencer slots given, latency known) and making its frame (votes,
//     sub-pixel refinement, filters, colour), decode excluded.
//   - EslInit: ESL-init from the scan's camera time map; EslFull: ESL-init, refinement and regularisation.
// The time map's making is not counted for ESL (as in the paper); the tables of both are built beforehand.
//
//     make bench BENCH_ARGS='--benchmark_filter=Esl\|ErgbdScan'

#include <optional>

#include <benchmark/benchmark.h>

#include "ergbd/esl/esl.hpp"
#include "ergbd/frames/scan_accumulator.hpp"
#include "ergbd/reconstruct/reconstructor.hpp"
#include "ergbd/sim/simulate.hpp"

namespace {

using namespace ergbd;

struct Scan {
    rig::Rig rig = rig::default_rig();
    pattern::Sequence sequence = pattern::make_sequence(pattern::parse_sequence_name("M3L45"));
    std::vector<EventCD> cd;  // the events of scan 2 (after the latency offset)
    std::vector<trigger::PatternSlot> slots;
    double latency_us = 0;
    cv::Mat1f time;  // its camera time map
    Scan() {
        sim::SimulationOptions o;
        o.duration_s = 0.055;
        sim::Simulator s(sim::builtin_scene("duck"), rig, sequence, o);
        reconstruct::ReconstructOptions ro;
        ro.keep_tagged = true;
        reconstruct::Reconstructor rec(rig, {sequence}, ro);
        esl::TimeMapBuilder maps(rig.camera.width, rig.camera.height, {sequence});
        EventBatch b;
        std::vector<EventExtTrigger> triggers;
        while (s.next(b)) {
            rec.push(b);
            triggers.insert(triggers.end(), b.triggers.begin(), b.triggers.end());
            maps.set_latency(rec.latency().latency_us);
            maps.add(rec.tagged());
            for (const auto& te : rec.tagged()) {
                if (te.scan == 2) cd.push_back({te.x, te.y, te.p, te.t});
            }
            static_cast<void>(rec.take_frames());
        }
        rec.finish();
        maps.finish();
        for (auto& m : maps.maps()) {
            if (m.scan == 2) time = m.time;
        }
        latency_us = rec.latency().latency_us;
        trigger::Sequencer seq({sequence});
        seq.push(triggers);
        seq.finish();
        slots.assign(seq.slots().begin(), seq.slots().end());
    }
};

const Scan& scan() {
    static const Scan s;
    return s;
}

void BM_ErgbdScan(benchmark::State& state) {
    const Scan& s = scan();
    const auto tables = std::make_shared<depth::Lookups>(s.rig, std::vector{s.sequence});
    static_cast<void>(tables->get(0));  // built before the clock runs, as ESL's
    frames::ScanAccumulator acc(tables);
    std::vector<tag::TaggedEvent> out;
    for (auto _ : state) {
        // A fresh tagger each time: it forgets the slots it has passed.
        state.PauseTiming();
        tag::Tagger tagger(tables, {.latency_us = s.latency_us});
        for (const auto& slot : s.slots) tagger.add_slot(slot);
        out.clear();
        state.ResumeTiming();
        tagger.tag(s.cd, out);
        acc.add(out);
        acc.finish();  // closes the scan: its frame
        benchmark::DoNotOptimize(acc.take_frames().back().depth.data);
    }
}
BENCHMARK(BM_ErgbdScan)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_EslInit(benchmark::State& state) {
    const Scan& s = scan();
    const esl::Esl e(s.rig, s.sequence);
    for (auto _ : state) benchmark::DoNotOptimize(e.initial(s.time).data);
}
BENCHMARK(BM_EslInit)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_EslFull(benchmark::State& state) {
    const Scan& s = scan();
    const esl::Esl e(s.rig, s.sequence);
    for (auto _ : state) benchmark::DoNotOptimize(e.regularise(e.refine(s.time, e.initial(s.time))).data);
}
BENCHMARK(BM_EslFull)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
