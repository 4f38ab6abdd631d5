#include "ergbd/compare/compare.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <optional>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "ergbd/colour/srgb.hpp"
#include "ergbd/image/colour_map.hpp"
#include "ergbd/image/depth_image.hpp"
#include "ergbd/io/errors.hpp"
#include "ergbd/io/reader.hpp"
#include "ergbd/pattern/session.hpp"
#include "ergbd/reconstruct/reconstructor.hpp"
#include "ergbd/reconstruct/candidates.hpp"

namespace ergbd::compare {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// Every frame E-RGB-D makes of the recording, and its time per frame: the median time between frames once the
// stream runs (decode included; the first frames, which come after the latency estimate and the tables are built
// in one go, are not counted).
struct ErgbdRun {
    std::vector<frames::Frame> frames;
    double ms_per_frame = 0;
};
ErgbdRun run_ergbd(const std::filesystem::path& recording, const rig::Rig& rig,
                   const std::vector<pattern::Sequence>& candidates, const reconstruct::ReconstructOptions& options,
                   const std::function<bool(const frames::Frame&)>& wanted) {
    ErgbdRun run;
    auto reader = open_reader(recording);
    reconstruct::Reconstructor rec(rig, candidates, options);
    std::vector<double> gaps;
    std::optional<Clock::time_point> last;
    const auto take = [&] {
        std::vector<frames::Frame> made = rec.take_frames();
        if (made.empty()) return;
        if (last) gaps.push_back(ms_since(*last) / static_cast<double>(made.size()));
        last = Clock::now();
        // Only the last two frames with a ground truth are kept (the last may be the recording's partial scan), so
        // that the frames' memory is reused as it would be in a stream.
        for (auto& f : made) {
            if (wanted(f)) run.frames.push_back(std::move(f));
        }
        while (run.frames.size() > 2) run.frames.erase(run.frames.begin());
    };
    EventBatch batch;
    while (reader->read(batch)) {
        rec.push(batch);
        take();
    }
    rec.finish();
    if (!gaps.empty()) {
        std::nth_element(gaps.begin(), gaps.begin() + static_cast<long>(gaps.size() / 2), gaps.end());
        run.ms_per_frame = gaps[gaps.size() / 2];
    }
    take();  // the last, partial scan: not timed
    return run;
}

// The camera time map of one scan, from the same tagging (sequencer, latency) E-RGB-D uses.
std::optional<cv::Mat1f> time_map_of(const std::filesystem::path& recording, const rig::Rig& rig,
                                     const std::vector<pattern::Sequence>& candidates,
                                     reconstruct::ReconstructOptions options, std::int64_t scan) {
    options.keep_tagged = true;
    auto reader = open_reader(recording);
    reconstruct::Reconstructor rec(rig, candidates, options);
    esl::TimeMapBuilder maps(rig.camera.width, rig.camera.height, candidates);
    std::optional<cv::Mat1f> found;
    const auto pick = [&] {
        for (auto& m : maps.maps()) {
            if (m.scan == scan) found = m.time;
        }
        maps.maps().clear();
    };
    const auto take = [&] {
        maps.set_latency(rec.latency().latency_us);
        maps.add(rec.tagged());
        static_cast<void>(rec.take_frames());
        pick();
    };
    EventBatch batch;
    while (!found && reader->read(batch)) {
        rec.push(batch);
        take();
    }
    if (!found) {
        rec.finish();
        take();
        maps.finish();
        pick();
    }
    return found;
}

MethodScore score(const eval::GroundTruth& truth, cv::Mat1f depth, double ms) {
    MethodScore s;
    s.depth = eval::compare_depth(truth, depth);
    s.depth_esl_protocol = eval::compare_depth_within(truth, depth);
    s.ms_per_frame = ms;
    s.depth_map = std::move(depth);
    return s;
}

}  // namespace

CaseResult compare_folder(const std::filesystem::path& dir, const std::string& scene, const CompareOptions& options) {
    const auto recording = dir / "recording.raw";
    const rig::Rig rig = rig::load_rig(dir / "rig.yaml");
    const std::vector<pattern::Sequence> candidates = reconstruct::default_candidates(recording, nullptr);
    if (candidates.size() != 1) {
        throw InputError((dir / pattern::kSessionFile).string(), std::nullopt,
                         "expected the simulator's session file naming the recording's sequence");
    }
    const pattern::Sequence& sequence = candidates.front();
    CaseResult result;
    result.scene = scene;
    result.sequence = sequence.name;
    result.dynamic = std::filesystem::exists(dir / "scans");

    reconstruct::ReconstructOptions ro;
    ro.range = options.esl.range;  // both methods keep the same depths
    const auto has_truth = [&](const frames::Frame& f) {
        return !result.dynamic ||
               std::filesystem::exists(dir / "scans" / fmt::format("scan_{:05d}_depth.png", f.first_scan));
    };
    ErgbdRun ergbd = run_ergbd(recording, rig, candidates, ro, has_truth);
    // The last frame of a complete scan (the recording may end within the last one).
    const frames::Frame* chosen = ergbd.frames.size() == 2 ? &ergbd.frames.front() : nullptr;
    if (chosen == nullptr) {
        throw InputError(recording.string(), std::nullopt,
                         "no complete scan to compare (is the recording shorter than a scan?)");
    }
    result.scan = chosen->first_scan;
    result.truth = eval::load_ground_truth(dir, result.dynamic ? static_cast<int>(result.scan) : -1);
    result.ergbd = score(result.truth, chosen->depth.clone(), ergbd.ms_per_frame);
    result.colour = colour::to_srgb8(chosen->colour);
    const eval::ColourMetrics colour = eval::compare_colour(result.truth, result.colour);
    result.ergbd.colour_rmse = colour.compared > 0 ? colour.rmse : -1;

    const std::optional<cv::Mat1f> time = time_map_of(recording, rig, candidates, ro, result.scan);
    if (!time) throw InputError(recording.string(), std::nullopt, fmt::format("scan {} has no time map", result.scan));
    const esl::Esl esl(rig, sequence, options.esl);  // its tables, once per rig and sequence (not timed, as ours)
    auto start = Clock::now();
    cv::Mat1f init = esl.initial(*time);
    const double init_ms = ms_since(start);
    start = Clock::now();
    cv::Mat1f full = esl.regularise(esl.refine(*time, init));
    const double full_ms = init_ms + ms_since(start);
    result.esl_init = score(result.truth, std::move(init), init_ms);
    result.esl = score(result.truth, std::move(full), full_ms);
    return result;
}

namespace {

std::vector<std::string> header() {
    return {"scene",
            "sequence",
            "scan",
            "colour RMSE E-RGB-D",
            "depth RMSE E-RGB-D (mm)",
            "depth RMSE ESL-init (mm)",
            "depth RMSE ESL (mm)",
            "median abs. error E-RGB-D (mm)",
            "median abs. error ESL-init (mm)",
            "median abs. error ESL (mm)",
            "fill E-RGB-D (%)",
            "fill ESL-init (%)",
            "fill ESL (%)",
            "ms/frame E-RGB-D",
            "ms/frame ESL-init",
            "ms/frame ESL",
            "ESL / E-RGB-D time",
            "depth RMSE E-RGB-D within 20-120 cm (mm)",
            "depth RMSE ESL within 20-120 cm (mm)",
            "fill E-RGB-D within 20-120 cm (%)",
            "fill ESL within 20-120 cm (%)"};
}

std::vector<std::string> row(const CaseResult& c) {
    const auto mm = [](const MethodScore& m) { return fmt::format("{:.2f}", m.depth.rmse_mm); };
    const auto median = [](const MethodScore& m) { return fmt::format("{:.2f}", m.depth.median_abs_mm); };
    const auto fill = [](const MethodScore& m) { return fmt::format("{:.1f}", 100 * m.depth.fill_rate); };
    const auto ms = [](const MethodScore& m) { return fmt::format("{:.1f}", m.ms_per_frame); };
    const auto own_mm = [](const MethodScore& m) { return fmt::format("{:.2f}", m.depth_esl_protocol.rmse_mm); };
    const auto own_fill = [](const MethodScore& m) {
        return fmt::format("{:.1f}", 100 * m.depth_esl_protocol.fill_rate);
    };
    return {c.scene + (c.dynamic ? " (moving)" : ""),
            c.sequence,
            std::to_string(c.scan),
            c.ergbd.colour_rmse >= 0 ? fmt::format("{:.1f}", c.ergbd.colour_rmse) : "-",
            mm(c.ergbd),
            mm(c.esl_init),
            mm(c.esl),
            median(c.ergbd),
            median(c.esl_init),
            median(c.esl),
            fill(c.ergbd),
            fill(c.esl_init),
            fill(c.esl),
            ms(c.ergbd),
            ms(c.esl_init),
            ms(c.esl),
            fmt::format("{:.0f}x", c.esl.ms_per_frame / std::max(1e-9, c.ergbd.ms_per_frame)),
            own_mm(c.ergbd),
            own_mm(c.esl),
            own_fill(c.ergbd),
            own_fill(c.esl)};
}

}  // namespace

std::string table_markdown(const std::vector<CaseResult>& cases) {
    const auto line = [](const std::vector<std::string>& cells) {
        std::string s = "|";
        for (const auto& c : cells) s += " " + c + " |";
        return s + "\n";
    };
    std::string out = line(header());
    out += line(std::vector<std::string>(header().size(), "---"));
    for (const auto& c : cases) out += line(row(c));
    return out;
}

std::string table_csv(const std::vector<CaseResult>& cases) {
    const auto line = [](const std::vector<std::string>& cells) {
        std::string s;
        for (std::size_t i = 0; i < cells.size(); ++i) s += (i ? "," : "") + cells[i];
        return s + "\n";
    };
    std::string out = line(header());
    for (const auto& c : cases) out += line(row(c));
    return out;
}

cv::Mat3b picture_grid(const std::vector<CaseResult>& cases) {
    std::vector<cv::Mat3b> rows;
    for (const CaseResult& c : cases) {
        const auto [lo, hi] = image::depth_display_range(c.truth.depth);
        const double error_scale = std::max(1.0, 0.02 * c.ergbd.depth.mean_gt_mm);
        const auto depth_cell = [&](const cv::Mat1f& d, const std::string& label) {
            return image::colour_mapped(d, cv::Mat1b(d > 0), lo, hi, label);
        };
        const auto error_cell = [&](const MethodScore& m, const std::string& name) {
            cv::Mat1f error(m.depth_map.size(), 0.0f);
            const cv::Mat1b both((m.depth_map > 0) & (c.truth.depth > 0));
            cv::absdiff(m.depth_map, c.truth.depth, error);
            return image::colour_mapped(error, both, 0, error_scale,
                                        fmt::format("{} |error| (mm), RMSE {:.2f}", name, m.depth.rmse_mm));
        };
        std::vector<cv::Mat3b> cells = {
            depth_cell(c.truth.depth, fmt::format("{} {}: ground truth (mm)", c.scene, c.sequence)),
            depth_cell(c.ergbd.depth_map, fmt::format("E-RGB-D, {:.1f} ms", c.ergbd.ms_per_frame)),
            depth_cell(c.esl_init.depth_map, fmt::format("ESL-init, {:.0f} ms", c.esl_init.ms_per_frame)),
            depth_cell(c.esl.depth_map, fmt::format("ESL, {:.0f} ms", c.esl.ms_per_frame)),
            error_cell(c.ergbd, "E-RGB-D"),
            error_cell(c.esl, "ESL")};
        // The colour image, padded to the colour-mapped cells' height (they have a scale bar below).
        cv::Mat3b colour(cells.front().rows, cells.front().cols, cv::Vec3b(255, 255, 255));
        c.colour.copyTo(colour(cv::Rect(0, 0, c.colour.cols, c.colour.rows)));
        cv::putText(colour, "E-RGB-D colour", cv::Point(4, colour.rows - 8), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                    cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
        cells.insert(cells.begin() + 1, colour);
        cv::Mat3b r;
        cv::hconcat(cells, r);
        rows.push_back(r);
    }
    cv::Mat3b grid;
    if (!rows.empty()) cv::vconcat(rows, grid);
    return grid;
}

}  // namespace ergbd::compare
