// The core of `ergbd run --follow` in twenty-odd lines: a RAW file that a recorder is still writing, followed as it
// grows, reconstructed on the pipeline's threads into a folder as `ergbd run` writes it, with a status line each
// second. Ends once the file has not grown for two seconds.
//
//     build/examples/live /data/live.raw rig.yaml M3L45 out/live

#include <cstdio>

#include "ergbd/live/folder_sink.hpp"
#include "ergbd/live/pipeline.hpp"

int main(int argc, char** argv) {
    if (argc != 5) {
        std::fprintf(stderr, "usage: live RECORDING RIG SEQUENCE OUT\n");
        return 1;
    }
    ergbd::StreamOptions stream;
    stream.idle_s = 2;
    auto source = ergbd::live::follow_source(argv[1], stream);
    const auto sequence = ergbd::pattern::make_sequence(ergbd::pattern::parse_sequence_name(argv[3]));
    ergbd::live::FolderSink folder(argv[4], {});
    ergbd::live::RunOptions options;
    options.on_status = [](const ergbd::live::Status& s) {
        std::fprintf(stderr, "%s\n", ergbd::live::status_line(s).c_str());
    };
    const auto report = ergbd::live::run(*source, ergbd::rig::load_rig(argv[2]), {sequence}, {&folder}, options);
    std::printf("%llu frames, %llu scans dropped, %llu events; the last frame: scan %lld\n",
                static_cast<unsigned long long>(report.frames.frames),
                static_cast<unsigned long long>(report.scans_dropped), static_cast<unsigned long long>(report.events),
                folder.frame() ? static_cast<long long>(folder.frame()->last_scan) : -1LL);
    return 0;
}
