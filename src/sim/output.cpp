#include "ergbd/sim/output.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "ergbd/colour/srgb.hpp"
#include "ergbd/image/colour_map.hpp"
#include "ergbd/image/image_file.hpp"
#include "ergbd/io/errors.hpp"
#include "ergbd/io/text_file.hpp"
#include "ergbd/io/writer.hpp"
#include "ergbd/pattern/dmd.hpp"
#include "ergbd/pattern/export.hpp"
#include "ergbd/pattern/session.hpp"
#include "ergbd/version.hpp"

namespace ergbd::sim {
namespace {

using image::write_image;

// The scale that maps the 99th percentile of the brightest channel to white: a preview exposed like a camera would.
float auto_exposure(const cv::Mat3f& linear) {
    std::vector<float> peak;
    peak.reserve(linear.total());
    for (auto it = linear.begin(); it != linear.end(); ++it) {
        const float m = std::max({(*it)[0], (*it)[1], (*it)[2]});
        if (m > 0) peak.push_back(m);
    }
    if (peak.empty()) return 1.0f;
    auto nth = peak.begin() + static_cast<std::ptrdiff_t>(0.99 * static_cast<double>(peak.size() - 1));
    std::nth_element(peak.begin(), nth, peak.end());
    return *nth > 0 ? 1.0f / *nth : 1.0f;
}

// One scan of events as a picture: each pixel coloured by when in the scan its first ON event came (TURBO, early
// blue to late red), grey where only OFF events came, black where none did; a time scale below.
class EventPreview {
public:
    EventPreview(int width, int height, timestamp_us t0, timestamp_us t1)
        : first_on_(height, width, -1.0f), off_(height, width, static_cast<uchar>(0)), t0_(t0), t1_(t1) {}

    void add(const EventBatch& batch) {
        for (const EventCD& e : batch.cd) {
            if (e.t < t0_ || e.t >= t1_) continue;
            if (e.p == 1) {
                float& first = first_on_(e.y, e.x);
                if (first < 0) first = static_cast<float>(e.t - t0_);
            } else {
                off_(e.y, e.x) = 1;
            }
        }
    }

    [[nodiscard]] cv::Mat3b render() const {
        const double span = static_cast<double>(t1_ - t0_);
        const cv::Mat1f ms(first_on_ / 1000.0f);
        cv::Mat3b out = image::colour_mapped(ms, cv::Mat1b(first_on_ >= 0), 0, span / 1000.0,
                                             fmt::format("first ON event (ms) in the scan from t = {} us", t0_));
        for (int y = 0; y < first_on_.rows; ++y) {
            for (int x = 0; x < first_on_.cols; ++x) {
                if (first_on_(y, x) < 0 && off_(y, x)) out(y, x) = cv::Vec3b(110, 110, 110);
            }
        }
        return out;
    }

private:
    cv::Mat1f first_on_;
    cv::Mat1b off_;
    timestamp_us t0_;
    timestamp_us t1_;
};

nlohmann::json sensor_json(const SensorModel& m) {
    return {{"threshold_on", m.threshold_on},
            {"threshold_off", m.threshold_off},
            {"threshold_sigma", m.threshold_sigma},
            {"refractory_us", m.refractory_us},
            {"latency_us", m.latency_us},
            {"jitter_us", m.jitter_us},
            {"tau_us", m.tau_us},
            {"dark_irradiance", m.dark_irradiance},
            {"background_rate_hz", m.background_rate_hz},
            {"hot_pixel_fraction", m.hot_pixel_fraction},
            {"hot_pixel_rate_hz", m.hot_pixel_rate_hz},
            {"off_events", m.off_events},
            // JSON has no infinity: an unlimited bus is null.
            {"readout_rate_ev_per_s",
             std::isfinite(m.readout_rate_ev_per_s) ? nlohmann::json(m.readout_rate_ev_per_s) : nlohmann::json()},
            {"queue_capacity", m.queue_capacity == std::numeric_limits<std::size_t>::max()
                                   ? nlohmann::json()
                                   : nlohmann::json(m.queue_capacity)}};
}

nlohmann::json scene_json(const Scene& scene) {
    nlohmann::json objects = nlohmann::json::array();
    for (const Object& o : scene.objects) {
        objects.push_back({{"name", o.name},
                           {"triangles", o.triangles.size()},
                           {"albedo_linear_rgb", {o.albedo[0], o.albedo[1], o.albedo[2]}}});
    }
    return {{"name", scene.name},
            {"ambient", scene.ambient},
            {"flicker_hz", scene.flicker_hz},
            {"flicker_depth", scene.flicker_depth},
            {"objects", objects}};
}

// Whether the sequence's name makes it again, exactly.
bool named_sequence(const pattern::Sequence& seq) {
    try {
        const pattern::Sequence again = pattern::make_sequence(pattern::parse_sequence_name(seq.name));
        return pattern::sequence_json(again) == pattern::sequence_json(seq);
    } catch (const pattern::SequenceError&) {
        return false;
    }
}

}  // namespace

std::vector<std::filesystem::path> write_ground_truth(const GroundTruth& truth, const std::filesystem::path& dir) {
    std::vector<std::filesystem::path> files;
    auto save = [&](const std::string& name, const cv::Mat& image) {
        files.push_back(dir / name);
        write_image(files.back(), image);
    };
    const cv::Size size = truth.depth.size();
    cv::Mat1w depth_mm(size);
    cv::Mat1f projector_x(size);
    cv::Mat1f projector_y(size);
    cv::Mat1w column(size);
    for (int y = 0; y < size.height; ++y) {
        for (int x = 0; x < size.width; ++x) {
            depth_mm(y, x) = static_cast<std::uint16_t>(std::clamp(std::lround(truth.depth(y, x)), 0L, 65535L));
            const float px = truth.projector_x(y, x);
            const float py = truth.projector_y(y, x);
            const bool lit = !std::isnan(px);
            projector_x(y, x) = lit ? px : -1.0f;
            projector_y(y, x) = lit ? py : -1.0f;
            column(y, x) = 0;
            if (lit) {
                const auto [c, r] = pattern::Dmd::mirror_at(px, py);
                if (c >= 0 && c < pattern::Dmd::kColumns) column(y, x) = static_cast<std::uint16_t>(c + 1);
            }
        }
    }
    save("depth.png", depth_mm);
    save("depth.tiff", truth.depth);
    save("albedo.png", colour::to_srgb8(truth.albedo));
    save("projector_x.tiff", projector_x);
    save("projector_y.tiff", projector_y);
    save("projector_column.png", column);
    save("depth_pattern.png", truth.depth_pattern);
    save("visible.png", truth.visible);
    return files;
}

SimulationRun simulate_to_directory(const Scene& scene, const rig::Rig& rig, const pattern::Sequence& sequence,
                                    const SimulationOptions& options, const std::filesystem::path& dir,
                                    const OutputOptions& output) {
    const auto start = std::chrono::steady_clock::now();
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw FileError(fmt::format("{}: cannot create the folder: {}", dir.string(), ec.message()));

    Simulator sim(scene, rig, sequence, options);
    SimulationRun run;
    run.setup_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    run.recording = dir / "recording.raw";
    // A fixed date in the header: the same seed gives the same bytes.
    auto writer = open_writer(run.recording, output.format,
                              {.geometry = {rig.camera.width, rig.camera.height}, .date = "1970-01-01 00:00:00"});
    // The preview shows the second scan (the first one's pixels start at rest), or the first if there is one only.
    const timestamp_us scan_us = sequence.duration_us;
    const int preview_scan = sim.scan_start_us(2) <= sim.end_us() ? 1 : 0;
    EventPreview preview(rig.camera.width, rig.camera.height, sim.scan_start_us(preview_scan),
                         sim.scan_start_us(preview_scan) + scan_us);
    EventBatch batch;
    int scans_written = 0;
    std::vector<std::filesystem::path> scan_files;
    while (sim.next(batch)) {
        writer->write(batch);
        preview.add(batch);
        int k = -1;
        if (const GroundTruth* gt = sim.scan_ground_truth(k); gt != nullptr && k >= scans_written) {
            // A moving scene: each scan's own ground truth, at its middle.
            const auto scans = dir / "scans";
            std::filesystem::create_directories(scans);
            const std::string stem = fmt::format("scan_{:05d}_", k);
            cv::Mat1w depth_mm;
            gt->depth.convertTo(depth_mm, CV_16U);  // rounds, saturates
            for (const auto& [name, image] : {std::pair<std::string, cv::Mat>{"depth.png", depth_mm},
                                              {"depth_pattern.png", gt->depth_pattern},
                                              {"visible.png", gt->visible}}) {
                scan_files.push_back(scans / (stem + name));
                write_image(scan_files.back(), image);
            }
            scans_written = k + 1;
        }
        if (output.progress) output.progress(sim.progress());
    }
    writer->close();
    run.counts = sim.counts();
    run.files.push_back(run.recording);

    auto add = [&](const std::string& name) -> const std::filesystem::path& {
        run.files.push_back(dir / name);
        return run.files.back();
    };
    rig::save_rig(rig, add("rig.yaml"));
    // The session a rig would leave: the sequence by its name (a sequence from a file has none that says it all).
    if (named_sequence(sequence)) {
        pattern::write_session(add(std::string(pattern::kSessionFile)), {.sequences = {sequence.name},
                                                                         .rig = "rig.yaml",
                                                                         .created = "1970-01-01T00:00:00Z",
                                                                         .writer = "ergbd simulate",
                                                                         .folder = {}});
    }
    for (const auto& f : write_ground_truth(sim.ground_truth(), dir)) run.files.push_back(f);
    const GroundTruth& truth = sim.ground_truth();
    write_image(add("preview_scene.png"), colour::to_srgb8(truth.white_light, auto_exposure(truth.white_light)));
    write_image(add("preview_events.png"), preview.render());
    run.files.insert(run.files.end(), scan_files.begin(), scan_files.end());

    const SimulationCounts& c = run.counts;
    nlohmann::json manifest = {
        {"ergbd_version", kVersion},
        {"recording",
         {{"file", "recording.raw"},
          {"format", std::string(format_name(output.format))},
          {"width", rig.camera.width},
          {"height", rig.camera.height},
          {"duration_us", sim.end_us()},
          {"trigger_channel", 0}}},
        {"seed", options.seed},
        {"duration_s", options.duration_s},
        {"samples_per_side", options.samples_per_side},
        {"trigger_jitter_us", options.trigger_jitter_us},
        {"first_scan_us", options.first_scan_us},
        {"scan_us", scan_us},
        {"scene", scene_json(scene)},
        {"sensor", sensor_json(options.sensor)},
        {"sequence", nlohmann::json::parse(pattern::sequence_json(sequence))},
        {"counts",
         {{"generated", c.sensor.generated},
          {"noise", c.sensor.noise},
          {"delayed", c.sensor.delayed},
          {"dropped", c.sensor.dropped},
          {"read_out", c.sensor.read_out},
          {"in_flight", c.in_flight},
          {"triggers", c.triggers},
          {"scans", c.scans}}},
        {"preview_events_scan", preview_scan},
        {"scan_ground_truth", scans_written},  // moving scenes: scans/scan_NNNNN_{depth,depth_pattern,visible}.png
    };
    nlohmann::json files = nlohmann::json::array();
    for (const auto& f : run.files) files.push_back(std::filesystem::relative(f, dir).string());
    files.push_back("manifest.json");
    manifest["files"] = files;
    write_text_file(add("manifest.json"), manifest.dump(2) + "\n");
    run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return run;
}

}  // namespace ergbd::sim
