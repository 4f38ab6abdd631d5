#include "ergbd/reconstruct/run.hpp"

#include <chrono>
#include <fstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "common/files.hpp"
#include "ergbd/frames/images.hpp"
#include "ergbd/io/reader.hpp"
#include "ergbd/tag/tagged_events.hpp"

namespace ergbd::reconstruct {

std::vector<pattern::Sequence> default_candidates(const std::filesystem::path& recording, std::string* source) {
    const auto manifest = recording.parent_path() / "manifest.json";
    if (std::filesystem::exists(manifest)) {
        try {
            std::ifstream in(manifest);
            const auto j = nlohmann::json::parse(in);
            const std::string name = j.at("sequence").at("name").get<std::string>();
            auto spec = pattern::parse_sequence_name(name);
            if (j.at("sequence").contains("spread")) {
                const std::string spread = j["sequence"]["spread"].get<std::string>();
                for (const auto s : {pattern::Spread::Wide, pattern::Spread::Normal, pattern::Spread::Dense}) {
                    if (spread == pattern::spread_name(s)) spec.spread = s;
                }
            }
            if (source) *source = fmt::format("{} (from {})", name, manifest.string());
            return {pattern::make_sequence(spec)};
        } catch (const std::exception&) {
            // Not a manifest this version understands: fall back to the paper's sequences.
        }
    }
    std::vector<pattern::Sequence> out;
    for (const char* name :
         {"M1", "M2L1", "M3L23", "M3L45", "M3D45", "M4L23", "M3L23-gap", "M3L45-gap", "M3D45-gap", "M4L23-gap"}) {
        out.push_back(pattern::make_sequence(pattern::parse_sequence_name(name)));
    }
    if (source) *source = "the paper's sequences and their -gap variants, found from the trigger pulses";
    return out;
}

double latency_prior_us(const std::filesystem::path& recording) {
    const auto manifest = recording.parent_path() / "manifest.json";
    try {
        if (std::filesystem::exists(manifest)) {
            std::ifstream in(manifest);
            return nlohmann::json::parse(in).at("sensor").at("latency_us").get<double>();
        }
    } catch (const std::exception&) {
        // Not a manifest this version understands.
    }
    return ReconstructOptions{}.latency_prior_us;
}

ReconstructionRun reconstruct_to_directory(const std::filesystem::path& recording, const rig::Rig& rig,
                                           std::vector<pattern::Sequence> candidates, const ReconstructOptions& options,
                                           const std::filesystem::path& dir, const OutputOptions& output) {
    using Clock = std::chrono::steady_clock;
    const auto start = Clock::now();
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw FileError(fmt::format("{}: cannot create the folder: {}", dir.string(), ec.message()));
    auto reader = open_reader(recording);
    const Geometry g = reader->info().geometry;
    if (g.known() && (g.width != rig.camera.width || g.height != rig.camera.height)) {
        throw InputError(recording.string(), std::nullopt,
                         fmt::format("the sensor is {} but the rig's camera is {}x{}", g.str(), rig.camera.width,
                                     rig.camera.height));
    }
    ReconstructOptions o = options;
    o.keep_tagged = output.events.has_value();
    Reconstructor rec(rig, std::move(candidates), o);
    std::optional<tag::TaggedEventWriter> events;
    if (output.events) events.emplace(*output.events);

    ReconstructionRun run;
    run.setup_seconds = std::chrono::duration<double>(Clock::now() - start).count();
    const auto timed_write = [&](auto&& write) {
        const auto t0 = Clock::now();
        write();
        run.write_seconds += std::chrono::duration<double>(Clock::now() - t0).count();
    };
    std::optional<frames::Frame> last_complete, last_any;
    const auto frames_dir = dir / "frames";
    const auto take_frames = [&](bool at_end) {
        if (events && !rec.tagged().empty()) {
            timed_write([&] { events->write(rec.tagged(), rec.accumulator().last_colour()); });
        }
        for (auto& f : rec.frames()) {
            if (output.every_frame) {
                timed_write([&] {
                    std::filesystem::create_directories(frames_dir);
                    for (auto& p : frames::write_frame(f, frames_dir, fmt::format("scan_{:05d}_", f.last_scan))) {
                        run.files.push_back(p);
                    }
                });
            }
            ++run.frames;
            if (!at_end) last_complete = f;
            last_any = std::move(f);
        }
        rec.frames().clear();
    };
    EventBatch batch;
    bool first = true;
    double decode = 0;
    while (true) {
        const auto t0 = Clock::now();
        const bool more = reader->read(batch);
        decode += std::chrono::duration<double>(Clock::now() - t0).count();
        if (!more) break;
        if (!batch.cd.empty()) {
            if (first) run.first_t = batch.cd.front().t;
            first = false;
            run.last_t = batch.cd.back().t;
        }
        run.triggers += batch.triggers.size();
        rec.push(batch);
        take_frames(false);
        if (output.progress && reader->info().size_bytes > 0) {
            output.progress(static_cast<double>(reader->bytes_consumed()) /
                            static_cast<double>(reader->info().size_bytes));
        }
    }
    rec.finish();
    take_frames(true);
    if (events) timed_write([&] { events->close(); });

    run.events = rec.events_in();
    run.reasons = rec.tagger().reasons();
    run.sequencer = rec.sequencer().counts();
    run.scans_per_sequence = rec.sequencer().scans_per_candidate();
    run.latency = rec.latency();
    run.rejected = rec.accumulator().stats().rejected;
    run.isolated = rec.accumulator().stats().isolated;
    run.scans_closed = rec.accumulator().stats().scans;
    run.peak_pending = rec.peak_pending();
    run.frame = last_complete ? last_complete : last_any;
    if (run.frame) {
        timed_write([&] {
            for (auto& p : frames::write_frame(*run.frame, dir)) run.files.push_back(p);
        });
    }
    if (output.events) run.files.push_back(*output.events);
    run.decode_seconds = decode;
    run.setup_seconds += rec.tagger().table_seconds();
    run.seconds = std::chrono::duration<double>(Clock::now() - start).count();

    nlohmann::json reasons;
    for (int r = 0; r < tag::kReasons; ++r) {
        reasons[std::string(tag::reason_name(static_cast<tag::Reason>(r)))] = run.reasons[static_cast<std::size_t>(r)];
    }
    const auto& s = run.sequencer;
    nlohmann::json scans;
    for (std::size_t c = 0; c < run.scans_per_sequence.size(); ++c) {
        if (run.scans_per_sequence[c] > 0) scans[rec.tagger().sequences()[c].name] = run.scans_per_sequence[c];
    }
    const nlohmann::json summary = {{"recording", recording.string()},
                                    {"events", run.events},
                                    {"triggers", run.triggers},
                                    {"reasons", reasons},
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
                                    {"frames", run.frames},
                                    {"rejected_depth_events", run.rejected},
                                    {"isolated_pixels", run.isolated},
                                    {"frame_written", run.frame ? nlohmann::json{{"first_scan", run.frame->first_scan},
                                                                                 {"last_scan", run.frame->last_scan},
                                                                                 {"start_us", run.frame->start},
                                                                                 {"end_us", run.frame->end}}
                                                                : nlohmann::json()},
                                    {"seconds", run.seconds},
                                    {"setup_seconds", run.setup_seconds},
                                    {"event_seconds", run.event_seconds()},
                                    {"decode_seconds", run.decode_seconds},
                                    {"write_seconds", run.write_seconds}};
    run.files.push_back(dir / "summary.json");
    detail::write_text(run.files.back(), summary.dump(2) + "\n");
    return run;
}

}  // namespace ergbd::reconstruct
