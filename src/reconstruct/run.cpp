#include "ergbd/reconstruct/run.hpp"

#include <chrono>
#include <memory>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include "ergbd/frames/frame_files.hpp"
#include "ergbd/io/reader.hpp"
#include "ergbd/io/text_file.hpp"
#include "ergbd/pattern/session.hpp"
#include "ergbd/tag/tagged_event_writer.hpp"

namespace ergbd::reconstruct {

std::vector<std::string> project_sequence_names() {
    std::vector<std::string> names{"M1", "M1-gap"};
    for (const char* base : {"M2L1", "M3L23", "M3L45", "M3D45", "M4L23"}) {
        for (const char* spread : {"", "-wide", "-dense"}) {
            for (const char* gap : {"", "-gap"}) names.push_back(fmt::format("{}{}{}", base, spread, gap));
        }
    }
    return names;
}

std::vector<pattern::Sequence> project_sequences() {
    std::vector<pattern::Sequence> out;
    for (const std::string& name : project_sequence_names()) {
        out.push_back(pattern::make_sequence(pattern::parse_sequence_name(name)));
    }
    return out;
}

std::vector<pattern::Sequence> default_candidates(const std::filesystem::path& recording, std::string* source) {
    const auto session = recording.parent_path() / pattern::kSessionFile;
    if (std::filesystem::exists(session)) {
        const auto s = pattern::load_session(session);
        if (source) *source = fmt::format("{} (from {})", fmt::join(s.sequences, ", "), session.string());
        return pattern::session_sequences(s);
    }
    if (source) *source = "found from the trigger pulses among the project's named sequences (no session file)";
    return project_sequences();
}

std::filesystem::path default_rig(const std::filesystem::path& recording, std::string* source) {
    const auto session = recording.parent_path() / pattern::kSessionFile;
    if (std::filesystem::exists(session)) {
        const auto rig = pattern::session_rig(pattern::load_session(session));
        if (source) *source = "the session file's";
        if (!rig.empty()) return rig;
    }
    const auto beside = recording.parent_path() / "rig.yaml";
    if (source) *source = "the rig.yaml beside the recording";
    return std::filesystem::exists(beside) ? beside : std::filesystem::path();
}

std::string output_files_help() {
    std::string help;
    for (const frames::FrameFile& f : frames::kFrameFiles) help += fmt::format("{}: {}; ", f.name, f.content);
    return fmt::format(
        "{}all of the last complete frame. {}: what the run found and where its time went. With --every-frame, "
        "every frame's files in {}/",
        help, kSummaryFile, kEveryFrameFolder);
}

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::unique_ptr<EventReader> open_for(const std::filesystem::path& recording, const rig::Rig& rig) {
    auto reader = open_reader(recording);
    const Geometry g = reader->info().geometry;
    if (g.known() && (g.width != rig.camera.width || g.height != rig.camera.height)) {
        throw InputError(recording.string(), std::nullopt,
                         fmt::format("the sensor is {} but the rig's camera is {}x{}", g.str(), rig.camera.width,
                                     rig.camera.height));
    }
    return reader;
}

// A new run into a folder removes what an earlier one wrote there that this one would write: no stale depth.png
// beside a new summary.json when this run finds no scan.
void remove_earlier_outputs(const std::filesystem::path& dir, const OutputOptions& output) {
    std::error_code ec;
    for (const frames::FrameFile& f : frames::kFrameFiles) std::filesystem::remove(dir / f.name, ec);
    std::filesystem::remove(dir / kSummaryFile, ec);
    if (output.events) std::filesystem::remove(*output.events, ec);
    const auto every = dir / kEveryFrameFolder;
    if (output.every_frame && std::filesystem::is_directory(every, ec)) {
        for (const auto& entry : std::filesystem::directory_iterator(every, ec)) {
            if (entry.path().filename().string().starts_with("scan_")) std::filesystem::remove(entry.path(), ec);
        }
    }
}

// Where the stream's results go as they come: the tagged events, every frame if asked, and the frame for the top
// of the folder (the last complete one: a frame made at the end may hold a scan cut short).
class FolderOutput {
public:
    FolderOutput(const std::filesystem::path& dir, const OutputOptions& options, ReconstructionRun& run)
        : dir_(dir), options_(options), run_(run) {
        if (options.events) events_.emplace(*options.events);
    }

    void take(Reconstructor& rec, bool at_end) {
        if (events_ && !rec.tagged().empty()) timed([&] { events_->write(rec.tagged(), rec.last_colour()); });
        for (frames::Frame& f : rec.take_frames()) {
            if (options_.every_frame) {
                timed([&] {
                    const auto folder = dir_ / kEveryFrameFolder;
                    std::filesystem::create_directories(folder);
                    add(frames::write_frame(f, folder, fmt::format("scan_{:05d}_", f.last_scan)));
                });
            }
            if (!at_end) last_complete_ = f;
            last_any_ = std::move(f);
        }
    }

    void finish() {
        if (events_) timed([&] { events_->close(); });
        run_.frame = last_complete_ ? last_complete_ : last_any_;
        if (run_.frame) timed([&] { add(frames::write_frame(*run_.frame, dir_)); });
        if (options_.events) run_.files.push_back(*options_.events);
    }

    template <class Write>
    void timed(Write&& write) {
        const auto t0 = Clock::now();
        write();
        run_.write_seconds += seconds_since(t0);
    }

private:
    void add(const std::vector<std::filesystem::path>& files) {
        run_.files.insert(run_.files.end(), files.begin(), files.end());
    }
    std::filesystem::path dir_;
    const OutputOptions& options_;
    ReconstructionRun& run_;
    std::optional<tag::TaggedEventWriter> events_;
    std::optional<frames::Frame> last_complete_, last_any_;
};

// Decodes, pushes and hands the results over, batch by batch; the run's counts at the end.
void stream(EventReader& reader, Reconstructor& rec, FolderOutput& out, const OutputOptions& options,
            ReconstructionRun& run) {
    EventBatch batch;
    while (true) {
        const auto t0 = Clock::now();
        const bool more = reader.read(batch);
        run.decode_seconds += seconds_since(t0);
        if (!more) break;
        if (!batch.cd.empty()) {
            if (run.events == 0) run.first_t = batch.cd.front().t;
            run.last_t = batch.cd.back().t;
        }
        run.events += batch.cd.size();
        run.triggers += batch.triggers.size();
        rec.push(batch);
        out.take(rec, false);
        if (options.progress && reader.info().size_bytes > 0) {
            options.progress(static_cast<double>(reader.bytes_consumed()) /
                             static_cast<double>(reader.info().size_bytes));
        }
    }
    rec.finish();
    out.take(rec, true);
    run.outcomes = rec.tagger().outcomes();
    run.sequencer = rec.sequencer().counts();
    run.scans_per_sequence = rec.sequencer().scans_per_candidate();
    run.latency = rec.latency();
    run.frames = rec.frame_stats();
    run.peak_pending = rec.peak_pending();
}

nlohmann::json summary_json(const std::filesystem::path& recording, const ReconstructionRun& run,
                            const std::vector<pattern::Sequence>& sequences) {
    nlohmann::json outcomes;
    for (std::size_t o = 0; o < tag::kOutcomes; ++o) outcomes[std::string(tag::kOutcomeNames[o])] = run.outcomes[o];
    const auto& s = run.sequencer;
    nlohmann::json scans;
    for (std::size_t c = 0; c < run.scans_per_sequence.size(); ++c) {
        if (run.scans_per_sequence[c] > 0) scans[sequences[c].name] = run.scans_per_sequence[c];
    }
    nlohmann::json frame;
    if (run.frame) {
        frame = {{"first_scan", run.frame->first_scan},
                 {"last_scan", run.frame->last_scan},
                 {"start_us", run.frame->start},
                 {"end_us", run.frame->end}};
    }
    return {{"recording", recording.string()},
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
              {"scans_per_sequence", scans}}},
            {"latency_us", run.latency.latency_us},
            {"latency_estimated", run.latency.estimated},
            {"latency_spread_us", run.latency.spread_us},
            {"frames", run.frames.frames},
            {"rejected_depth_events", run.frames.rejected},
            {"isolated_pixels", run.frames.isolated},
            {"frame_written", frame},
            {"seconds", run.seconds},
            {"setup_seconds", run.setup_seconds},
            {"event_seconds", run.event_seconds()},
            {"decode_seconds", run.decode_seconds},
            {"write_seconds", run.write_seconds}};
}

}  // namespace

ReconstructionRun reconstruct_to_directory(const std::filesystem::path& recording, const rig::Rig& rig,
                                           std::vector<pattern::Sequence> candidates, const ReconstructOptions& options,
                                           const std::filesystem::path& dir, const OutputOptions& output) {
    const auto start = Clock::now();
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw FileError(fmt::format("{}: cannot create the folder: {}", dir.string(), ec.message()));
    auto reader = open_for(recording, rig);
    remove_earlier_outputs(dir, output);
    ReconstructOptions o = options;
    o.keep_tagged = output.events.has_value();
    Reconstructor rec(rig, std::move(candidates), o);
    ReconstructionRun run;
    FolderOutput out(dir, output, run);
    run.setup_seconds = seconds_since(start);
    stream(*reader, rec, out, output, run);
    out.finish();
    run.setup_seconds += rec.tables().build_seconds();
    run.seconds = seconds_since(start);
    run.files.push_back(dir / kSummaryFile);
    write_text_file(run.files.back(), summary_json(recording, run, rec.tables().sequences()).dump(2) + "\n");
    return run;
}

}  // namespace ergbd::reconstruct
