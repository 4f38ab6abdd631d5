#include "ergbd/live/folder_sink.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "ergbd/colour/srgb.hpp"
#include "ergbd/frames/frame_files.hpp"
#include "ergbd/image/colour_map.hpp"
#include "ergbd/image/image_file.hpp"
#include "ergbd/io/errors.hpp"
#include "ergbd/io/text_file.hpp"

namespace ergbd::live {

std::string folder_files_help() {
    std::string help;
    for (const frames::FrameFile& f : frames::kFrameFiles) help += fmt::format("{}: {}; ", f.name, f.content);
    return fmt::format(
        "{}all of the last complete frame, but colour.png (and the cloud's colours): every pixel's latest colour over "
        "the run; {}: how old each is at the end; {}: what the run found and where its time went. With --every-frame, "
        "every frame's files (each with its own colour) in {}/",
        help, kColourAgeFile, kSummaryFile, kEveryFrameFolder);
}

namespace {

nlohmann::json summary_json(const RunReport& run, const std::optional<frames::Frame>& written,
                            const frames::PersistentColour& latest) {
    nlohmann::json outcomes;
    for (std::size_t o = 0; o < tag::kOutcomes; ++o) outcomes[std::string(tag::kOutcomeNames[o])] = run.outcomes[o];
    const auto& s = run.sequencer;
    nlohmann::json scans = nlohmann::json::object();
    for (std::size_t c = 0; c < run.scans_per_sequence.size(); ++c) {
        if (run.scans_per_sequence[c] > 0) scans[run.sequence_names[c]] = run.scans_per_sequence[c];
    }
    nlohmann::json frame, colour_coverage;
    if (written) {
        frame = {{"first_scan", written->first_scan},
                 {"last_scan", written->last_scan},
                 {"start_us", written->start},
                 {"end_us", written->end}};
        // Of the pixels the frame has a depth for: what a real run can count (it knows no visible pixels).
        const cv::Mat1b with_depth(written->depth > 0);
        colour_coverage = {{"frame", frames::colour_coverage(written->colour, with_depth)},
                           {"latest_over_the_run", latest.coverage(with_depth)}};
    }
    return {{"source", run.source},
            {"events", run.events},
            {"triggers", run.triggers},
            {"outcomes", outcomes},
            {"sequencer",
             {{"scans", s.scans},
              {"pulses", s.pulses},
              {"unknown_widths", s.unknown_widths},
              {"missed", s.missed},
              {"extra", s.extra},
              {"unsynced", s.unsynced},
              {"undecided", s.undecided},
              {"rejected", s.rejected},
              {"changes", s.changes},
              {"cut", s.cut},
              {"scans_per_sequence", scans}}},
            {"latency_us", run.latency.latency_us},
            {"latency_estimated", run.latency.estimated},
            {"latency_spread_us", run.latency.spread_us},
            {"frames", run.frames.frames},
            {"scans_dropped", run.scans_dropped},
            {"garbled_words_skipped", run.bad_words},
            {"scan_latency_ms",
             {{"p50", run.scan_latency_p50_ms}, {"p99", run.scan_latency_p99_ms}, {"max", run.scan_latency_max_ms}}},
            {"rejected_depth_events", run.frames.rejected},
            {"isolated_pixels", run.frames.isolated},
            {"frame_written", frame},
            {"colour_coverage", colour_coverage},
            {"stopped", run.stopped},
            {"seconds", run.seconds},
            {"setup_seconds", run.setup_seconds},
            {"source_seconds", run.source_seconds},
            {"tag_seconds", run.tag_seconds},
            {"frame_seconds", run.frame_seconds},
            {"sink_seconds", run.sink_seconds}};
}

}  // namespace

FolderSink::FolderSink(std::filesystem::path dir, FolderOptions options) : dir_(std::move(dir)), options_(options) {
    std::error_code ec;
    std::filesystem::create_directories(dir_, ec);
    if (ec) throw FileError(fmt::format("{}: cannot create the folder: {}", dir_.string(), ec.message()));
    for (const frames::FrameFile& f : frames::kFrameFiles) std::filesystem::remove(dir_ / f.name, ec);
    for (const auto name : {kSummaryFile, kColourAgeFile}) std::filesystem::remove(dir_ / name, ec);
    const auto every = dir_ / kEveryFrameFolder;
    if (options_.every_frame && std::filesystem::is_directory(every, ec)) {
        for (const auto& entry : std::filesystem::directory_iterator(every, ec)) {
            if (entry.path().filename().string().starts_with("scan_")) std::filesystem::remove(entry.path(), ec);
        }
    }
}

void FolderSink::take(const Output& output) {
    for (const frames::Frame& f : output.frames) {
        if (options_.every_frame) {
            const auto folder = dir_ / kEveryFrameFolder;
            std::filesystem::create_directories(folder);
            add(frames::write_frame(f, folder, fmt::format("scan_{:05d}_", f.last_scan)));
        }
        // The frame made at the end may hold a scan cut short: the last complete one goes to the top.
        if (!output.at_end) last_complete_ = f;
        last_any_ = f;
        latest_colour_.add(f);
    }
}

void FolderSink::finish(const RunReport& report) {
    written_ = last_complete_ ? last_complete_ : last_any_;
    if (written_) {
        // The colour as it stands at the end: each pixel's latest, so that a still scene's colour is whole.
        frames::Frame top = *written_;
        if (latest_colour_.frames() > 0) top.colour = latest_colour_.colour();
        add(frames::write_frame(top, dir_));
    }
    if (latest_colour_.frames() > 0) {
        const cv::Mat1f age = latest_colour_.age_s(latest_colour_.latest());
        double oldest = 0;
        cv::minMaxLoc(age, nullptr, &oldest);
        files_.push_back(dir_ / kColourAgeFile);
        image::write_image(files_.back(), image::colour_mapped(age, cv::Mat1b(age >= 0), 0, std::max(oldest, 1e-3),
                                                               "age of the colour (s)"));
    }
    files_.push_back(dir_ / kSummaryFile);
    write_text_file(files_.back(), summary_json(report, written_, latest_colour_).dump(2) + "\n");
}

void FolderSink::add(const std::vector<std::filesystem::path>& files) {
    files_.insert(files_.end(), files.begin(), files.end());
}

TaggedEventsSink::TaggedEventsSink(const std::filesystem::path& path) : writer_(path) {}

void TaggedEventsSink::take(const Output& output) {
    if (!output.tagged.empty()) writer_.write(output.tagged, output.colour);
}

void TaggedEventsSink::finish(const RunReport&) {
    writer_.close();
}

}  // namespace ergbd::live
