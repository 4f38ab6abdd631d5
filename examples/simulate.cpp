// The core of `ergbd simulate` in twenty lines: a plane 600 mm away, one line stepping across it (M2L1), 10 ms of
// rig time through the default event-camera model, written as the camera would, and the rig beside it (rig.yaml).
//
//     build/examples/simulate out/simulated.raw

#include <cstdio>
#include <filesystem>

#include "ergbd/io/writer.hpp"
#include "ergbd/sim/simulate.hpp"

int main(int argc, char** argv) {
    const char* path = argc > 1 ? argv[1] : "simulated.raw";
    const auto rig = ergbd::rig::default_rig();
    const auto sequence = ergbd::pattern::make_sequence(ergbd::pattern::parse_sequence_name("M2L1"));
    ergbd::sim::Simulator sim(ergbd::sim::builtin_scene("plane", 600), rig, sequence, {.duration_s = 0.01});
    auto writer =
        ergbd::open_writer(path, ergbd::EventFormat::Evt2, {.geometry = {rig.camera.width, rig.camera.height}});
    ergbd::EventBatch batch;
    while (sim.next(batch)) writer->write(batch);  // one scan per batch, CD events and trigger edges in time order
    writer->close();
    ergbd::rig::save_rig(rig, std::filesystem::path(path).parent_path() / "rig.yaml");
    const auto c = sim.counts();
    std::printf("%s: %llu CD events (%llu generated, %llu dropped by the bus), %llu trigger edges, %d scans\n", path,
                static_cast<unsigned long long>(c.sensor.read_out), static_cast<unsigned long long>(c.sensor.generated),
                static_cast<unsigned long long>(c.sensor.dropped), static_cast<unsigned long long>(c.triggers),
                c.scans);
}
