// ergbd calibrate: the rig (camera, projector, their pose) from recordings of the blinking calibration target.

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>

#include <fmt/format.h>
#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>

#include "commands.hpp"
#include "ergbd/calib/calibrate.hpp"
#include "ergbd/image/image_file.hpp"
#include "ergbd/io/errors.hpp"

namespace ergbd::cli {
namespace {

struct CalibrateOptions {
    std::vector<std::string> recordings;
    std::string out;
    std::string board = "6x10";
    double pitch_mm = 33.5;
    std::string circles = "5x8";
    double circle_pitch = 90;
    double circle_offset = 230;
    int cycle_us = 2000;
    int led_start_us = 1000;
    int min_views = 4;
    std::string truth;
};

// "ROWSxCOLS" -> rows, cols.
std::pair<int, int> parse_grid(const std::string& text, const char* option) {
    int rows = 0, cols = 0;
    char x = 0, extra = 0;
    if (std::sscanf(text.c_str(), "%d%c%d%c", &rows, &x, &cols, &extra) != 3 || (x != 'x' && x != 'X') || rows < 2 ||
        cols < 2 || rows > 100 || cols > 100) {
        throw std::invalid_argument(fmt::format("{} {}: expected ROWSxCOLS, 2 to 100 each (e.g. 6x10)", option, text));
    }
    return {rows, cols};
}

// Recording files; a folder stands for the .raw files in it.
std::vector<std::filesystem::path> expand(const std::vector<std::string>& args) {
    std::vector<std::filesystem::path> files;
    for (const std::string& a : args) {
        if (!std::filesystem::is_directory(a)) {
            files.emplace_back(a);
            continue;
        }
        std::vector<std::filesystem::path> in_dir;
        for (const auto& entry : std::filesystem::directory_iterator(a)) {
            if (entry.path().extension() == ".raw") in_dir.push_back(entry.path());
        }
        std::sort(in_dir.begin(), in_dir.end());
        if (in_dir.empty()) throw FileError(fmt::format("{}: no .raw recordings in this folder", a));
        files.insert(files.end(), in_dir.begin(), in_dir.end());
    }
    return files;
}

void compare_with_truth(const rig::Rig& rig, const rig::Rig& truth) {
    const auto pct = [](double a, double b) { return 100.0 * (a - b) / b; };
    const double rotation_deg = Eigen::AngleAxisd(rig.R * truth.R.transpose()).angle() * 180.0 / std::numbers::pi;
    fmt::print("against the true rig:\n");
    fmt::print("  camera     fx {:+.3f}%  fy {:+.3f}%  cx {:+.2f} px  cy {:+.2f} px\n",
               pct(rig.camera.fx, truth.camera.fx), pct(rig.camera.fy, truth.camera.fy),
               rig.camera.cx - truth.camera.cx, rig.camera.cy - truth.camera.cy);
    fmt::print("  projector  fx {:+.3f}%  fy {:+.3f}%  cx {:+.2f} px  cy {:+.2f} px\n",
               pct(rig.projector.fx, truth.projector.fx), pct(rig.projector.fy, truth.projector.fy),
               rig.projector.cx - truth.projector.cx, rig.projector.cy - truth.projector.cy);
    fmt::print("  pose       baseline {:+.3f}%  rotation {:.4f} deg  T {:.2f} mm from the true T\n",
               pct(rig.baseline_mm(), truth.baseline_mm()), rotation_deg, (rig.T - truth.T).norm());
}

void run_calibrate(const CalibrateOptions& o) {
    rig::CalibrationTarget target;
    std::tie(target.led_rows, target.led_cols) = parse_grid(o.board, "--board");
    std::tie(target.circle_rows, target.circle_cols) = parse_grid(o.circles, "--circles");
    if (!(o.pitch_mm > 0) || !(o.circle_pitch > 0))
        throw std::invalid_argument("--pitch and --circle-pitch: expected > 0");
    target.led_pitch_mm = o.pitch_mm;
    target.circle_pitch = o.circle_pitch;
    target.circle_offset_y = o.circle_offset;
    if (o.cycle_us < 2 || o.led_start_us <= 0 || o.led_start_us >= o.cycle_us) {
        throw std::invalid_argument(fmt::format("--cycle-us {} and --led-start-us {}: expected 0 < LED start < cycle",
                                                o.cycle_us, o.led_start_us));
    }
    target.cycle_us = o.cycle_us;
    target.led_start_us = o.led_start_us;

    std::vector<calib::View> views;
    for (const auto& file : expand(o.recordings)) {
        views.push_back(calib::detect_view(file, target));
        fmt::print("read {}: {}\n", file.string(),
                   views.back().rejected.empty() ? "both grids found" : views.back().rejected);
        std::fflush(stdout);
    }
    calib::CalibrationOptions options;
    options.min_views = o.min_views;
    calib::Calibration c;
    try {
        c = calib::calibrate(views, target, options);
    } catch (const calib::CalibrationError& e) {
        fmt::print(stderr, "ergbd: calibration not written: {}\n", e.what());
        throw ExitCode{1};
    }
    calib::save_calibration(c, o.out);

    fmt::print("\n{:<24} {:>5} {:>8} {:>11} {:>14}  {}\n", "view", "LEDs", "circles", "camera px", "projector px",
               "status");
    for (const calib::View& v : c.views) {
        if (v.rejected.empty()) {
            fmt::print("{:<24} {:>5} {:>8} {:>11.3f} {:>14.3f}  used\n", v.name, v.leds.size(), v.circles.size(),
                       v.camera_rms, v.projector_rms);
        } else {
            fmt::print("{:<24} {:>5} {:>8} {:>11} {:>14}  {}\n", v.name, v.leds.size(), v.circles.size(), "-", "-",
                       v.rejected);
        }
    }
    const rig::Rig& r = c.rig;
    fmt::print(
        "\nRMS reprojection error: camera {:.3f} px (LEDs), projector {:.3f} px (circles), both in the pose fit "
        "{:.3f} px\n",
        c.camera_rms, c.projector_rms, c.stereo_rms);
    fmt::print("camera     {}x{}  fx {:.2f}  fy {:.2f}  cx {:.2f}  cy {:.2f}  k1 {:.4f}  k2 {:.4f}\n", r.camera.width,
               r.camera.height, r.camera.fx, r.camera.fy, r.camera.cx, r.camera.cy, r.camera.dist[0], r.camera.dist[1]);
    fmt::print("projector  {}x{}  fx {:.2f}  fy {:.2f}  cx {:.2f}  cy {:.2f}  k1 {:.4f}  k2 {:.4f}\n",
               r.projector.width, r.projector.height, r.projector.fx, r.projector.fy, r.projector.cx, r.projector.cy,
               r.projector.dist[0], r.projector.dist[1]);
    fmt::print("pose       baseline {:.2f} mm  T [{:.2f}, {:.2f}, {:.2f}] mm\n", r.baseline_mm(), r.T.x(), r.T.y(),
               r.T.z());
    if (!o.truth.empty()) compare_with_truth(r, rig::load_rig(o.truth));

    const std::filesystem::path out = o.out;
    const auto stem = (out.parent_path() / out.stem()).string();
    const auto first_used =
        std::find_if(c.views.begin(), c.views.end(), [](const calib::View& v) { return v.rejected.empty(); });
    const std::string detections = stem + "_detections.png", residuals = stem + "_residuals.png";
    image::write_image(detections, calib::detection_picture(*first_used, target));
    image::write_image(residuals, calib::residual_picture(c));
    fmt::print("wrote {}, {} (detections on {}), {}\n", o.out, detections, first_used->name, residuals);
}

}  // namespace

void add_calibrate_command(CLI::App& app) {
    auto o = std::make_shared<CalibrateOptions>();
    CLI::App* cmd = app.add_subcommand("calibrate",
                                       "Calibrate the rig (camera, projector, their pose) from recordings of the "
                                       "blinking LED board and the projected circle grid");
    cmd->footer(
        "Each recording shows the target in one pose: a board of blinking LEDs and, below them, the projector's "
        "blinking circle grid, one after the other in each cycle of the projector's trigger (include/ergbd/rig/"
        "calibration_target.hpp; `ergbd simulate --scene calibration` makes a set). Writes the rig YAML with the "
        "reprojection "
        "errors per view, OUT_detections.png (one view's blink frames and centres) and OUT_residuals.png. Nothing is "
        "written when there are too few usable views or the poses cannot fix the focal length.\n\n"
        "Examples:\n  ergbd simulate --scene calibration --out out/calib\n"
        "  ergbd calibrate out/calib --out out/calib/calibrated.yaml --truth out/calib/rig.yaml");
    cmd->add_option("recordings", o->recordings, "Recordings, one pose each (a folder: its .raw files)")
        ->required()
        ->check(CLI::ExistingPath);
    cmd->add_option("--out", o->out, "The rig YAML to write")->required();
    cmd->add_option("--board", o->board, "LED grid, ROWSxCOLS")->capture_default_str();
    cmd->add_option("--pitch", o->pitch_mm, "LED pitch, mm")->capture_default_str();
    cmd->add_option("--circles", o->circles, "Projected circle grid, ROWSxCOLS")->capture_default_str();
    cmd->add_option("--circle-pitch", o->circle_pitch, "Projected circle pitch, projector units")
        ->capture_default_str();
    cmd->add_option("--circle-offset", o->circle_offset, "The circle grid's centre below the DMD's, projector units")
        ->capture_default_str();
    cmd->add_option("--cycle-us", o->cycle_us, "The blink cycle: from one rising trigger edge to the next, us")
        ->capture_default_str();
    cmd->add_option("--led-start-us", o->led_start_us,
                    "Where in the cycle the LEDs' phase begins (before it: the circles'), us")
        ->capture_default_str();
    cmd->add_option("--min-views", o->min_views, "Views with both grids needed")->capture_default_str();
    cmd->add_option("--truth", o->truth, "A rig to compare the result with (a simulated set's rig.yaml)");
    cmd->callback([o] { run_calibrate(*o); });
}

}  // namespace ergbd::cli
