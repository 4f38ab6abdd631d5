// Decoding speed: EVT 2.0 and EVT 3.0, from memory and from a file, on a generated recording of 10 million events
// and on the real recordings; AEDAT 4.0 on a generated LZ4 recording of 4 million events. Events per second is the
// figure. Baselines run beside: a memcpy of the same bytes (decoding can never beat reading its input once), for
// EVT 3.0 the textbook switch-per-word decoder, for AEDAT 4.0 the LZ4 frames decompressed and nothing else. And the
// conversion to CSV, on one thread and with the decoding on a second.
//
//     make bench     (or build/bench/ergbd_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only)

#include <bit>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <benchmark/benchmark.h>

#include "aedat4_builder.hpp"
#include "ergbd/io/random_events.hpp"
#include "ergbd/io/read_ahead.hpp"
#include "ergbd/io/reader.hpp"
#include "ergbd/io/writer.hpp"

namespace {

using namespace ergbd;

std::vector<std::uint8_t> read_bytes(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

struct Input {
    std::string name;
    std::filesystem::path path;
    std::vector<std::uint8_t> bytes;
    std::uint64_t events = 0;
};

// A generated recording: 10 million events on a 640x480 sensor, a third of them in runs along rows (as moving
// edges give), written once to a temporary file in the format asked for.
Input generated(EventFormat format) {
    constexpr std::size_t kEvents = 10'000'000;
    Input in;
    in.name = std::string("generated_10M_") + std::string(format_name(format));
    in.path = std::filesystem::temp_directory_path() / ("ergbd_bench_" + in.name + ".raw");
    RandomEventsOptions options;
    options.seed = 42;
    options.trigger_period_us = 250;
    RandomEvents generator(options);
    auto writer = open_writer(in.path, format, {.geometry = options.geometry});
    EventBatch batch;
    for (std::size_t done = 0; done < kEvents; done += batch.cd.size()) {
        generator.next(batch, std::min<std::size_t>(1'000'000, kEvents - done));
        writer->write(batch);
        in.events += batch.size();
    }
    writer->close();
    in.bytes = read_bytes(in.path);
    return in;
}

// The same kind of events as AEDAT 4.0 with LZ4, as DV records a DVXplorer: packets of about a thousand events (the
// real file's), the trigger edges in packets of their own every ten event packets, times in Unix microseconds.
Input generated_aedat4() {
    constexpr std::size_t kEvents = 4'000'000;
    constexpr std::size_t kPerPacket = 1000;
    namespace a4 = test::aedat4;
    Input in;
    in.name = "generated_4M_aedat4_lz4";
    in.path = std::filesystem::temp_directory_path() / "ergbd_bench_generated_4M.aedat4";
    RandomEventsOptions options;
    options.seed = 42;
    options.trigger_period_us = 250;
    options.start_t = 1'605'537'493'718'345;
    RandomEvents generator(options);
    a4::FileBuilder file(a4::Compression::Lz4, {{0, "EVTS", "events", options.geometry}, {1, "TRIG", "triggers", {}}});
    EventBatch batch;
    std::vector<a4::Trigger> triggers;
    for (std::size_t packet = 0; packet * kPerPacket < kEvents; ++packet) {
        generator.next(batch, kPerPacket);
        file.events(0, batch.cd);
        for (const auto& e : batch.triggers) triggers.push_back({e.t, static_cast<std::int8_t>(e.p == 1 ? 1 : 2)});
        if (packet % 10 == 9) {
            file.triggers(1, triggers);
            triggers.clear();
        }
        in.events += batch.size();
    }
    in.bytes = file.bytes();
    std::ofstream(in.path, std::ios::binary)
        .write(reinterpret_cast<const char*>(in.bytes.data()), static_cast<std::streamsize>(in.bytes.size()));
    return in;
}

// The AEDAT 4.0 baseline: each packet's LZ4 frame decompressed into one reused buffer, no flatbuffer read.
void lz4_baseline(benchmark::State& state, const Input* in) {
    LZ4F_dctx* ctx = nullptr;
    LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION);
    std::vector<std::uint8_t> out(std::size_t{1} << 20);
    const std::size_t first = open_memory_reader(in->bytes)->info().data_offset;
    const std::size_t end = in->bytes.size();
    for (auto _ : state) {
        for (std::size_t at = first; at + 8 <= end;) {
            std::uint32_t size;
            std::memcpy(&size, in->bytes.data() + at + 4, 4);
            std::size_t dst = out.size();
            std::size_t src = size;
            if (LZ4F_decompress(ctx, out.data(), &dst, in->bytes.data() + at + 8, &src, nullptr) != 0) break;
            benchmark::ClobberMemory();
            at += 8 + size;
        }
    }
    LZ4F_freeDecompressionContext(ctx);
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * in->events));
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * in->bytes.size()));
}

Input real(const std::string& file) {
    Input in;
    in.name = file;
    in.path = std::filesystem::path(ERGBD_REAL_DATA_DIR) / file;
    in.bytes = read_bytes(in.path);
    in.events = read_all(in.path).cd.size();
    return in;
}

std::uint64_t drain(EventReader& reader, EventBatch& batch) {
    std::uint64_t n = 0;
    while (reader.read(batch)) n += batch.size();
    return n;
}

void decode_memory(benchmark::State& state, const Input* in) {
    EventBatch batch;
    for (auto _ : state) {
        auto reader = open_memory_reader(in->bytes);
        benchmark::DoNotOptimize(drain(*reader, batch));
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * in->events));
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * in->bytes.size()));
}

void decode_file(benchmark::State& state, const Input* in) {
    EventBatch batch;
    for (auto _ : state) {
        auto reader = open_reader(in->path);
        benchmark::DoNotOptimize(drain(*reader, batch));
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * in->events));
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * in->bytes.size()));
}

// `ergbd convert FILE /dev/null --format csv`: decoding and formatting on one thread, then with the decoding on a
// thread of its own (read_ahead), as the command runs it.
void convert_to_csv(benchmark::State& state, const Input* in, bool ahead) {
    EventBatch batch;
    for (auto _ : state) {
        auto reader = ahead ? read_ahead(open_reader(in->path)) : open_reader(in->path);
        auto writer = open_writer("/dev/null", EventFormat::Csv, {.geometry = reader->info().geometry});
        while (reader->read(batch)) writer->write(batch);
        writer->close();
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * in->events));
}

// The baseline: copying the encoded bytes once, in the same chunks a reader takes.
void memcpy_baseline(benchmark::State& state, const Input* in) {
    std::vector<std::uint8_t> chunk(std::size_t{1} << 20);
    for (auto _ : state) {
        for (std::size_t at = 0; at < in->bytes.size(); at += chunk.size()) {
            const std::size_t n = std::min(chunk.size(), in->bytes.size() - at);
            std::memcpy(chunk.data(), in->bytes.data() + at, n);
            benchmark::ClobberMemory();
        }
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * in->events));
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * in->bytes.size()));
}

// The second baseline, for EVT 3.0: the textbook decoder, one switch per word, as in OpenEB's standalone sample,
// without geometry checks or word counts, into the same batch buffer. ergbd's decoder does more per word (checks,
// counts, EM rows) and should still be faster.
void switch_decoder_baseline(benchmark::State& state, const Input* in) {
    const std::size_t data_offset = open_memory_reader(in->bytes)->info().data_offset;
    std::vector<EventCD> out(kDefaultBatchEvents + 12);
    for (auto _ : state) {
        std::int64_t base = 0;
        std::int64_t time = 0;
        std::uint16_t y = 0;
        std::uint16_t x_base = 0;
        std::int16_t polarity = 0;
        std::size_t n = 0;
        std::uint64_t total = 0;
        for (std::size_t at = data_offset; at + 2 <= in->bytes.size(); at += 2) {
            std::uint16_t w;
            std::memcpy(&w, in->bytes.data() + at, 2);
            switch (w >> 12) {
                case 0x0:
                    y = w & 0x7FF;
                    break;
                case 0x2:
                    out[n++] = {static_cast<std::uint16_t>(w & 0x7FF), y, static_cast<std::int16_t>((w >> 11) & 1),
                                time};
                    break;
                case 0x3:
                    x_base = w & 0x7FF;
                    polarity = static_cast<std::int16_t>((w >> 11) & 1);
                    break;
                case 0x4:
                case 0x5: {
                    unsigned valid = w & ((w >> 12) == 0x4 ? 0xFFFu : 0xFFu);
                    for (; valid != 0; valid &= valid - 1) {
                        out[n++] = {static_cast<std::uint16_t>(x_base + std::countr_zero(valid)), y, polarity, time};
                    }
                    x_base = static_cast<std::uint16_t>(x_base + ((w >> 12) == 0x4 ? 12 : 8));
                    break;
                }
                case 0x6:
                    time = base + (w & 0xFFF);
                    break;
                case 0x8:
                    base = std::int64_t{w & 0xFFF} << 12;
                    time = base;
                    break;
                default:
                    break;
            }
            if (n >= kDefaultBatchEvents) {
                total += n;
                n = 0;
            }
        }
        benchmark::DoNotOptimize(total += n);
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * in->events));
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * in->bytes.size()));
}

}  // namespace

int main(int argc, char** argv) {
    benchmark::Initialize(&argc, argv);
    static const std::vector<Input> inputs = {
        generated(EventFormat::Evt2),  generated(EventFormat::Evt3),       generated_aedat4(),
        real("gen3_evt2_faery.raw"),   real("gen3_evt2_expelliarmus.raw"), real("gen41_evt3_expelliarmus.raw"),
        real("dvxplorer_tonic.aedat4")};
    for (const Input& in : inputs) {
        benchmark::RegisterBenchmark(("baseline_memcpy/" + in.name).c_str(), memcpy_baseline, &in)
            ->Unit(benchmark::kMillisecond);
        if (in.name.find("evt3") != std::string::npos) {
            benchmark::RegisterBenchmark(("baseline_switch_decoder/" + in.name).c_str(), switch_decoder_baseline, &in)
                ->Unit(benchmark::kMillisecond);
        }
        if (in.name.find("aedat4") != std::string::npos) {
            benchmark::RegisterBenchmark(("baseline_lz4/" + in.name).c_str(), lz4_baseline, &in)
                ->Unit(benchmark::kMillisecond);
        }
        benchmark::RegisterBenchmark(("decode_memory/" + in.name).c_str(), decode_memory, &in)
            ->Unit(benchmark::kMillisecond);
        benchmark::RegisterBenchmark(("decode_file/" + in.name).c_str(), decode_file, &in)
            ->Unit(benchmark::kMillisecond);
        if (in.name.starts_with("generated")) {
            benchmark::RegisterBenchmark(("convert_csv_one_thread/" + in.name).c_str(), convert_to_csv, &in, false)
                ->Unit(benchmark::kMillisecond);
            benchmark::RegisterBenchmark(("convert_csv_read_ahead/" + in.name).c_str(), convert_to_csv, &in, true)
                ->Unit(benchmark::kMillisecond);
        }
    }
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    for (const Input& in : inputs) {
        if (in.name.starts_with("generated")) std::filesystem::remove(in.path);
    }
    return 0;
}
