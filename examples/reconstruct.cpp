// The core of `ergbd reconstruct` in twenty lines: a recording, the rig and the sequence it was made with, to a
// frame per scan; the last complete one written as `ergbd reconstruct` writes it.
//
//     build/examples/reconstruct out/demo/sim/recording.raw out/demo/sim/rig.yaml M3L45 out/mine

#include <cstdio>
#include <filesystem>
#include <optional>

#include "ergbd/frames/frame_files.hpp"
#include "ergbd/io/reader.hpp"
#include "ergbd/reconstruct/reconstructor.hpp"

int main(int argc, char** argv) {
    if (argc != 5) {
        std::fprintf(stderr, "usage: reconstruct RECORDING RIG SEQUENCE OUT\n");
        return 1;
    }
    auto reader = ergbd::open_reader(argv[1]);  // RAW, DAT or CSV
    const auto sequence = ergbd::pattern::make_sequence(ergbd::pattern::parse_sequence_name(argv[3]));
    ergbd::reconstruct::Reconstructor rec(ergbd::rig::load_rig(argv[2]), {sequence});
    std::optional<ergbd::frames::Frame> last;  // depth (mm), colour, points, temporal map
    int frames = 0;
    const auto take = [&] {
        for (ergbd::frames::Frame& f : rec.take_frames()) {
            last = std::move(f);
            ++frames;
        }
    };
    ergbd::EventBatch batch;
    while (reader->read(batch)) {  // in time order, memory bounded by the batch
        rec.push(batch);           // triggers -> patterns, events -> depth or colour, scans -> frames
        take();
    }
    rec.finish();  // the scan the recording ends in may be cut short: keep the last complete frame
    if (!last) take();
    if (!last) return 1;  // no scan in the recording
    std::filesystem::create_directories(argv[4]);
    ergbd::frames::write_frame(*last, argv[4]);  // depth.png, colour.png, cloud.ply, ...
    std::printf("%d complete frames; the last, scan %lld: %d pixels with depth, mean %.1f mm; written to %s\n", frames,
                static_cast<long long>(last->last_scan), cv::countNonZero(last->depth),
                cv::mean(last->depth, last->depth > 0)[0], argv[4]);
}
