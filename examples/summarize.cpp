// What `ergbd info` does at its core, in twenty lines of the library: stream a recording, gather statistics.
//     build/examples/summarize ../shared/data/real/imx636_evt3_trigger.raw
#include <cstdio>

#include "ergbd/io/reader.hpp"
#include "ergbd/io/recording_stats.hpp"

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: summarize RECORDING\n");
        return 1;
    }
    try {
        auto reader = ergbd::open_reader(argv[1]);
        ergbd::RecordingStats stats;
        ergbd::EventBatch batch;
        while (reader->read(batch)) stats.add(batch);  // memory: one batch, whatever the file's size
        std::printf("%s: %s, %llu CD events (%llu ON), %llu trigger edges over %lld us\n", argv[1],
                    reader->info().geometry.str().c_str(), static_cast<unsigned long long>(stats.cd_events()),
                    static_cast<unsigned long long>(stats.cd_on),
                    static_cast<unsigned long long>(stats.trigger_events()), static_cast<long long>(stats.duration()));
    } catch (const std::exception& e) {  // InputError names the file, the byte and what was expected
        std::fprintf(stderr, "%s\n", e.what());
        return 2;
    }
}
