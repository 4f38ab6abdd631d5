// The core of `ergbd reconstruct` in twenty lines: the recording examples/simulate writes (a plane 600 mm away,
// one line, M2L1) back to depth, frame by frame, with the rig and sequence it was made with.
//
//     build/examples/reconstruct simulated.raw

#include <cstdio>

#include "ergbd/io/reader.hpp"
#include "ergbd/reconstruct/reconstructor.hpp"

int main(int argc, char** argv) {
    auto reader = ergbd::open_reader(argc > 1 ? argv[1] : "simulated.raw");
    const auto sequence = ergbd::pattern::make_sequence(ergbd::pattern::parse_sequence_name("M2L1"));
    ergbd::reconstruct::Reconstructor rec(ergbd::rig::default_rig(), {sequence});
    double sum = 0;
    long points = 0, frames = 0;
    const auto use = [&](const std::vector<ergbd::frames::Frame>& made) {
        for (const auto& f : made) {  // depth (mm), points, colour, temporal map: one frame per scan
            for (const float z : cv::Mat1f(f.depth)) {
                sum += z;
                points += z > 0;
            }
            ++frames;
        }
    };
    ergbd::EventBatch batch;
    while (reader->read(batch)) {
        rec.push(batch);
        use(rec.take_frames());
    }
    rec.finish();
    use(rec.take_frames());
    std::printf("%ld frames, %ld points, mean depth %.1f mm, latency %.0f us\n", frames, points,
                sum / static_cast<double>(points), rec.latency().latency_us);
}
