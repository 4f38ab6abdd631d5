// The core of `ergbd calibrate` in twenty lines: recordings of the blinking target, one pose each (the folder that
// `ergbd simulate --scene calibration` writes, or a real rig's), to a rig file.
//
//     build/examples/calibrate out/calib

#include <cstdio>
#include <filesystem>

#include "ergbd/calib/calibrate.hpp"

int main(int argc, char** argv) {
    const std::filesystem::path dir = argc > 1 ? argv[1] : "calibration";
    const ergbd::rig::CalibrationTarget target;  // 6 x 10 LEDs at 33.5 mm, 5 x 8 projected circles below them
    std::vector<ergbd::calib::View> views;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
        if (entry.path().extension() == ".raw") views.push_back(ergbd::calib::detect_view(entry.path(), target));
    }
    const ergbd::calib::Calibration c = ergbd::calib::calibrate(views, target);  // throws if it cannot be done
    ergbd::calib::save_calibration(c, dir / "calibrated.yaml");
    std::printf("%zu views, RMS camera %.3f px, projector %.3f px; baseline %.2f mm\n", views.size(), c.camera_rms,
                c.projector_rms, c.rig.baseline_mm());
}
