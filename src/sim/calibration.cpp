#include "ergbd/sim/calibration.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include <fmt/format.h>
#include <opencv2/core/persistence.hpp>

#include "ergbd/io/errors.hpp"
#include "ergbd/io/writer.hpp"
#include "ergbd/pattern/dmd.hpp"
#include "ergbd/sim/random.hpp"
#include "ergbd/sim/sensor.hpp"
#include "ergbd/sim/view.hpp"

namespace ergbd::sim {
namespace {

constexpr double kMarginPx = 12;       // every centre this far inside the camera's image
constexpr double kBoardMarginMm = 15;  // every circle this far inside the board
constexpr float kLedRadiance = 2.0f;   // an LED's diffuser: twice the projector's white at 600 mm
constexpr float kBoardAlbedo = 0.5f;   // matte grey
constexpr timestamp_us kFirstCycleUs = 1000;

constexpr double kGapMm = 20;  // between the LEDs' bottom row and the circles

double led_bottom(const rig::CalibrationTarget& t) {
    return (t.led_rows - 1) * t.led_pitch_mm;
}

// Where the projector's ray through projector point (u, v) meets the board, in board coordinates; false if it
// misses the plane (parallel, or behind the projector).
bool circle_on_board(const rig::Rig& rig, const BoardPose& pose, const cv::Point2f& uv, Eigen::Vector3d& board) {
    const Eigen::Vector3d origin = rig.projector_center();
    const Eigen::Vector3d dir = rig.R.transpose() * rig.projector.ray(uv.x, uv.y);
    const Eigen::Isometry3d to_board = pose.board_to_camera.inverse();
    const Eigen::Vector3d o = to_board * origin;
    const Eigen::Vector3d d = to_board.linear() * dir;
    if (std::abs(d.z()) < 1e-9) return false;
    const double s = -o.z() / d.z();
    if (!(s > 0)) return false;
    board = o + s * d;
    return true;
}

bool inside_image(const rig::Intrinsics& k, const cv::Point2f& p) {
    return p.x >= kMarginPx && p.y >= kMarginPx && p.x <= k.width - 1 - kMarginPx && p.y <= k.height - 1 - kMarginPx;
}

cv::Point2f project(const rig::Intrinsics& k, const Eigen::Vector3d& p) {
    const Eigen::Vector2d uv = k.project(p);
    return {static_cast<float>(uv.x()), static_cast<float>(uv.y())};
}

// The circle grid on the DMD: a mirror is on when its centre lies within a circle.
cv::Mat1b circle_image(const rig::CalibrationTarget& t) {
    cv::Mat1b native(pattern::Dmd::kRows, pattern::Dmd::kColumns, static_cast<unsigned char>(0));
    for (const cv::Point2f& c : t.circle_points()) {
        // Rows are one unit apart, columns two (dmd.hpp): the mirrors around the circle.
        const int r = static_cast<int>(std::ceil(t.circle_radius)) + 1;
        for (int row = std::max(0, static_cast<int>(c.y) - r);
             row <= std::min(pattern::Dmd::kRows - 1, static_cast<int>(c.y) + r); ++row) {
            for (int col = std::max(0, static_cast<int>(c.x / 2) - r);
                 col <= std::min(pattern::Dmd::kColumns - 1, static_cast<int>(c.x / 2) + r); ++col) {
                const pattern::OrthoPoint m = pattern::Dmd::mirror_center(col, row);
                if (std::hypot(m.x - c.x, m.y - c.y) <= t.circle_radius) native(row, col) = 255;
            }
        }
    }
    return native;
}

// Each pixel's share of its area that shows a lit LED, from S x S rays meeting the board plane.
std::vector<float> led_coverage(const rig::CalibrationTarget& t, const rig::Intrinsics& cam, const BoardPose& pose,
                                int S) {
    const Eigen::Isometry3d to_board = pose.board_to_camera.inverse();
    const Eigen::Vector3d n = pose.board_to_camera.linear().col(2);
    const double plane = n.dot(pose.board_to_camera.translation());
    std::vector<float> coverage(static_cast<std::size_t>(cam.width) * static_cast<std::size_t>(cam.height), 0.0f);
    const std::vector<cv::Point3f> leds = t.led_points();
    // Only pixels near an LED's image are traced.
    const double reach = t.led_pitch_mm * 0.5;
    for (const cv::Point3f& led : leds) {
        const Eigen::Vector3d centre = pose.board_to_camera * Eigen::Vector3d(led.x, led.y, led.z);
        const Eigen::Vector2d c = cam.project(centre);
        const double r_px = (t.led_radius_mm * 1.6) * cam.fx / centre.z() + 2;
        const int x0 = std::max(0, static_cast<int>(std::floor(c.x() - r_px)));
        const int x1 = std::min(cam.width - 1, static_cast<int>(std::ceil(c.x() + r_px)));
        const int y0 = std::max(0, static_cast<int>(std::floor(c.y() - r_px)));
        const int y1 = std::min(cam.height - 1, static_cast<int>(std::ceil(c.y() + r_px)));
        for (int y = y0; y <= y1; ++y) {
            for (int x = x0; x <= x1; ++x) {
                int hits = 0;
                for (int sy = 0; sy < S; ++sy) {
                    for (int sx = 0; sx < S; ++sx) {
                        const Eigen::Vector3d ray =
                            cam.ray(x - 0.5 + (sx + 0.5) / S, y - 0.5 + (sy + 0.5) / S);  // z = 1
                        const Eigen::Vector3d b = to_board * (ray * (plane / n.dot(ray)));
                        const double dx = b.x() - led.x, dy = b.y() - led.y;
                        if (std::abs(dx) < reach && std::abs(dy) < reach &&
                            dx * dx + dy * dy <= t.led_radius_mm * t.led_radius_mm)
                            ++hits;
                    }
                }
                coverage[static_cast<std::size_t>(y) * static_cast<std::size_t>(cam.width) +
                         static_cast<std::size_t>(x)] += static_cast<float>(hits) / static_cast<float>(S * S);
            }
        }
    }
    return coverage;
}

Scene board_scene(const rig::CalibrationTarget& t, const BoardPose& pose) {
    const cv::Rect2d r = board_rect(t);
    Object board;
    board.name = "calibration board";
    board.albedo = Eigen::Vector3f::Constant(kBoardAlbedo);
    for (const auto& [x, y] :
         {std::pair{r.x, r.y}, {r.x + r.width, r.y}, {r.x + r.width, r.y + r.height}, {r.x, r.y + r.height}}) {
        board.vertices.push_back((pose.board_to_camera * Eigen::Vector3d(x, y, 0)).cast<float>());
    }
    board.triangles = {{0, 1, 2}, {0, 2, 3}};
    Scene scene;
    scene.name = "calibration";
    scene.objects.push_back(std::move(board));
    return scene;
}

}  // namespace

cv::Rect2d board_rect(const rig::CalibrationTarget& t) {
    // Room below the LEDs for the projected grid at the far end of the working volume (about 0.46 mm a projector
    // unit at 1 m), tilted up to 35 degrees, and a margin all round.
    const double stretch = 0.46 / std::cos(35 * std::numbers::pi / 180);
    const double width = std::max((t.led_cols - 1) * t.led_pitch_mm, (t.circle_cols - 1) * t.circle_pitch * stretch);
    const double height = led_bottom(t) + kGapMm + (t.circle_rows - 1) * t.circle_pitch * stretch;
    constexpr double kMargin = 60;
    const double x0 = 0.5 * (t.led_cols - 1) * t.led_pitch_mm - width / 2 - kMargin;
    return {x0, -kMargin, width + 2 * kMargin, height + 2 * kMargin};
}

CalibrationViewTruth calibration_truth(const rig::CalibrationTarget& target, const rig::Rig& rig,
                                       const BoardPose& pose) {
    CalibrationViewTruth truth;
    truth.pose = pose;
    for (const cv::Point3f& p : target.led_points()) {
        truth.leds.push_back(project(rig.camera, pose.board_to_camera * Eigen::Vector3d(p.x, p.y, p.z)));
    }
    for (const cv::Point2f& uv : target.circle_points()) {
        Eigen::Vector3d b;
        if (!circle_on_board(rig, pose, uv, b)) {
            truth.circles.emplace_back(std::nanf(""), std::nanf(""));
            continue;
        }
        truth.circles.push_back(project(rig.camera, pose.board_to_camera * b));
    }
    return truth;
}

std::vector<BoardPose> calibration_poses(const rig::CalibrationTarget& target, const rig::Rig& rig, int n,
                                         std::uint64_t seed, const PoseRange& range) {
    if (n < 1 || n > 1000) throw std::invalid_argument(fmt::format("{} poses: expected 1 to 1000", n));
    if (!(range.near_mm > 0 && range.far_mm >= range.near_mm) ||
        !(range.min_tilt_deg >= 0 && range.max_tilt_deg >= range.min_tilt_deg && range.max_tilt_deg <= 80)) {
        throw std::invalid_argument("pose range: expected 0 < near <= far and 0 <= min tilt <= max tilt <= 80 degrees");
    }
    Random rng(seed ^ 0xca11b0a7dULL);
    const cv::Rect2d rect = board_rect(target);
    const Eigen::Vector3d projector_origin = rig.projector_center();
    const std::vector<cv::Point2f> circles = target.circle_points();
    const cv::Point2f grid_centre = 0.5f * (circles.front() + circles.back());
    const Eigen::Vector3d grid_ray = rig.R.transpose() * rig.projector.ray(grid_centre.x, grid_centre.y);
    std::vector<BoardPose> poses;
    constexpr double kDeg = std::numbers::pi / 180;
    for (int attempt = 0; static_cast<int>(poses.size()) < n; ++attempt) {
        if (attempt > 200 * n) {
            throw std::runtime_error(
                fmt::format("found {} of {} board poses that show the whole target to the camera "
                            "and the projector: the rig cannot see this target",
                            poses.size(), n));
        }
        // The middle of the board's circle area on the projector's ray through the grid's centre.
        const int k = static_cast<int>(poses.size());
        const double half = 0.5 * (range.far_mm - range.near_mm);
        const double z = range.near_mm + (k % 2 == 0 ? 0.0 : half) + rng.uniform() * half;
        const double s = (z - projector_origin.z()) / grid_ray.z();
        const Eigen::Vector3d at = projector_origin + s * grid_ray +
                                   Eigen::Vector3d((rng.uniform() - 0.5) * 60, (rng.uniform() - 0.5) * 30, 0);
        const double circle_height = (target.circle_rows - 1) * target.circle_pitch * z / rig.projector.fy;
        const Eigen::Vector3d aim(0.5 * (target.led_cols - 1) * target.led_pitch_mm,
                                  led_bottom(target) + kGapMm + target.led_radius_mm + 0.5 * circle_height, 0);
        const double tilt = (range.min_tilt_deg + (range.max_tilt_deg - range.min_tilt_deg) * rng.uniform()) * kDeg;
        const double axis_angle = 2 * std::numbers::pi * (k + rng.uniform()) / 5.0;
        const double roll = (rng.uniform() - 0.5) * std::min(20.0, 2 * range.max_tilt_deg) * kDeg;
        const Eigen::Matrix3d rot =
            (Eigen::AngleAxisd(tilt, Eigen::Vector3d(std::cos(axis_angle), std::sin(axis_angle), 0)) *
             Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()))
                .toRotationMatrix();
        BoardPose pose;
        pose.board_to_camera.linear() = rot;
        pose.board_to_camera.translation() = at - rot * aim;
        // The board facing both; every LED in the camera's image; every circle on the board below the LEDs and in
        // the camera's image.
        const Eigen::Vector3d normal = rot.col(2);
        if (!(normal.dot(at) > 0) || !(normal.dot(at - projector_origin) > 0)) continue;
        const CalibrationViewTruth truth = calibration_truth(target, rig, pose);
        bool ok = std::all_of(truth.leds.begin(), truth.leds.end(),
                              [&](const cv::Point2f& p) { return inside_image(rig.camera, p); });
        for (const cv::Point2f& uv : circles) {
            Eigen::Vector3d b;
            if (!ok || !circle_on_board(rig, pose, uv, b)) {
                ok = false;
                break;
            }
            ok = b.x() > rect.x + kBoardMarginMm && b.x() < rect.x + rect.width - kBoardMarginMm &&
                 b.y() > led_bottom(target) + kGapMm && b.y() < rect.y + rect.height - kBoardMarginMm &&
                 inside_image(rig.camera, project(rig.camera, pose.board_to_camera * b));
        }
        if (ok) poses.push_back(pose);
    }
    return poses;
}

CalibrationViewTruth simulate_calibration_view(const rig::CalibrationTarget& target, const rig::Rig& rig,
                                               const BoardPose& pose, const SimulationOptions& options,
                                               const std::filesystem::path& path) {
    options.sensor.check();
    if (!(options.duration_s > 0) || options.duration_s > 60) {
        throw std::invalid_argument(
            fmt::format("duration {} s: expected more than 0 and at most 60", options.duration_s));
    }
    if (options.samples_per_side < 1 || options.samples_per_side > 8) {
        throw std::invalid_argument(fmt::format("samples per side {}: expected 1 to 8", options.samples_per_side));
    }
    const Scene scene = board_scene(target, pose);
    const CameraView view = render_view(scene, rig, options.samples_per_side);
    const cv::Mat1b dark_image(pattern::Dmd::kRows, pattern::Dmd::kColumns, static_cast<unsigned char>(0));
    const std::vector<float> dark = pattern_irradiance(view, rig, scene, dark_image, pattern::Led::Off);
    const std::vector<float> circles = pattern_irradiance(view, rig, scene, circle_image(target), pattern::Led::White);
    const std::vector<float> leds = led_coverage(target, rig.camera, pose, options.samples_per_side);

    // One period of the blink cycle per pixel: circles, dark, LEDs, dark.
    const std::size_t pixels = dark.size();
    LightSchedule schedule;
    schedule.origin_us = static_cast<double>(kFirstCycleUs);
    schedule.period_us = target.cycle_us;
    schedule.start = dark;
    schedule.first.resize(pixels + 1);
    for (std::size_t i = 0; i < pixels; ++i) {
        schedule.first[i] = static_cast<std::uint32_t>(schedule.steps.size());
        if (circles[i] != dark[i]) {
            schedule.steps.push_back({0.0, circles[i]});
            schedule.steps.push_back({static_cast<double>(target.projector_on_us), dark[i]});
        }
        if (leds[i] > 0) {
            schedule.steps.push_back({static_cast<double>(target.led_start_us), dark[i] + kLedRadiance * leds[i]});
            schedule.steps.push_back({static_cast<double>(target.led_start_us + target.led_on_us), dark[i]});
        }
    }
    schedule.first[pixels] = static_cast<std::uint32_t>(schedule.steps.size());

    PixelArray array(options.sensor, rig.camera.width, rig.camera.height, options.seed);
    array.set_schedule(schedule, 0.0);
    Readout bus(options.sensor, rig.camera.width);
    auto writer = open_writer(path, EventFormat::Evt2,
                              {.geometry = {rig.camera.width, rig.camera.height}, .date = "2026-01-01 00:00:00"});
    const auto end = static_cast<timestamp_us>(std::llround(options.duration_s * 1e6));
    std::vector<PendingEvent> fired;
    std::vector<EventCD> read;
    std::size_t read_head = 0;
    EventBatch batch;
    std::vector<EventExtTrigger> edges;  // the projector's trigger: high while the circles show
    for (timestamp_us c = kFirstCycleUs; c < end; c += target.cycle_us) {
        edges.push_back({1, c, 0});
        if (c + target.projector_on_us < end) edges.push_back({0, c + target.projector_on_us, 0});
    }
    std::size_t next_edge = 0;
    for (timestamp_us t0 = 0; t0 < end;) {
        const timestamp_us t1 = std::min(end, t0 + target.cycle_us / 4);
        batch.clear();
        array.advance(static_cast<double>(t1), fired);
        bus.read_window(fired, t0, t1, read);
        while (read_head < read.size() && read[read_head].t < t1) batch.cd.push_back(read[read_head++]);
        if (read_head == read.size()) {
            read.clear();
            read_head = 0;
        }
        while (next_edge < edges.size() && edges[next_edge].t < t1) batch.triggers.push_back(edges[next_edge++]);
        writer->write(batch);
        t0 = t1;
    }
    writer->close();
    return calibration_truth(target, rig, pose);
}

CalibrationSet simulate_calibration_set(const rig::CalibrationTarget& target, const rig::Rig& rig, int poses,
                                        const SimulationOptions& options, const std::filesystem::path& dir,
                                        const std::function<void(double)>& progress) {
    const std::vector<BoardPose> drawn = calibration_poses(target, rig, poses, options.seed);
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw FileError(fmt::format("{}: cannot create the folder: {}", dir.string(), ec.message()));
    CalibrationSet set;
    for (std::size_t i = 0; i < drawn.size(); ++i) {
        SimulationOptions o = options;
        o.seed = options.seed * 1000 + i;
        set.recordings.push_back(dir / fmt::format("view_{:02}.raw", i + 1));
        set.views.push_back(simulate_calibration_view(target, rig, drawn[i], o, set.recordings.back()));
        if (progress) progress(static_cast<double>(i + 1) / static_cast<double>(drawn.size()));
    }
    set.rig = dir / "rig.yaml";
    rig::save_rig(rig, set.rig);
    set.truth = dir / "truth.yaml";
    cv::FileStorage fs(set.truth.string(), cv::FileStorage::WRITE);
    if (!fs.isOpened()) throw FileError(fmt::format("{}: cannot write", set.truth.string()));
    fs << "views"
       << "[";
    for (std::size_t i = 0; i < set.views.size(); ++i) {
        cv::Mat pose(4, 4, CV_64F);
        for (int r = 0; r < 4; ++r) {
            for (int c = 0; c < 4; ++c) pose.at<double>(r, c) = set.views[i].pose.board_to_camera.matrix()(r, c);
        }
        fs << "{"
           << "recording" << set.recordings[i].filename().string() << "board_to_camera" << pose << "leds"
           << set.views[i].leds << "circles" << set.views[i].circles << "}";
    }
    fs << "]";
    return set;
}

}  // namespace ergbd::sim
