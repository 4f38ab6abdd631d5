// ergbd reconstruct: a recording of the rig to depth, colour and point clouds (the E-RGB-D method, per event).

#include <chrono>
#include <memory>

#include <fmt/format.h>

#include "commands.hpp"
#include "ergbd/frames/frame_files.hpp"
#include "ergbd/io/errors.hpp"
#include "ergbd/pattern/sequence.hpp"
#include "ergbd/reconstruct/run.hpp"
#include "ergbd/rig/rig.hpp"
#include "progress.hpp"
#include "report.hpp"

namespace ergbd::cli {
namespace {

struct ReconstructCliOptions {
    std::string recording;
    std::string rig;
    std::string camera_info;
    std::vector<std::string> sequences;
    std::string out;
    std::string events;
    double latency_us = -1;
    double min_depth = 300, max_depth = 5000;
    timestamp_us start_us = std::numeric_limits<timestamp_us>::min();
    timestamp_us end_us = std::numeric_limits<timestamp_us>::max();
    int average = 1;
    double rate_hz = 0;
    int tolerance_us = 5;
    bool no_subpixel = false;
    bool raw = false;
    bool every_frame = false;
};

// What the run found, where its time went, and what it wrote.
void report(const ReconstructCliOptions& o, const reconstruct::ReconstructionRun& run,
            const std::vector<pattern::Sequence>& candidates, const std::string& source, const std::string& rig) {
    auto row = [](std::string_view label, const std::string& value) { fmt::print("  {:<11} {}\n", label, value); };
    fmt::print("reconstructed {} ({} of events)\n", o.recording, human_duration_us(run.last_t - run.first_t));
    row("rig", rig);
    row("sequences", source);
    const auto& s = run.sequencer;
    std::string per;
    for (std::size_t c = 0; c < run.scans_per_sequence.size(); ++c) {
        if (run.scans_per_sequence[c] > 0) {
            per += fmt::format("{}{} {}", per.empty() ? "" : ", ", run.scans_per_sequence[c], candidates[c].name);
        }
    }
    row("scans", fmt::format("{} ({}), {} frames", s.scans, per.empty() ? "none" : per, run.frames.frames));
    row("triggers", fmt::format("{} pulses; {} unknown widths, {} missed, {} extra, {} before sync, {} undecided, {} "
                                "rejected scans, {} sequence changes",
                                with_commas(s.pulses), s.unknown_widths, s.missed, s.extra, s.unsynced, s.undecided,
                                s.rejected, s.changes));
    if (s.pulses > 0 && 10 * (s.missed + s.extra + s.unknown_widths) > s.pulses) {
        // Most likely the recording's sequence is none of the candidates: its patterns would be misnamed.
        row("WARNING",
            fmt::format("{} of the {} trigger pulses do not fit the sequence and {} that it expects are "
                        "missing: name the sequence the projector ran with --sequence (a name or a YAML "
                        "file)",
                        with_commas(s.extra + s.unknown_widths), with_commas(s.pulses), with_commas(s.missed)));
    }
    row("latency",
        run.latency.estimated
            ? fmt::format("{:.1f} us estimated from {} events (spread {:.1f} us)", run.latency.latency_us,
                          with_commas(run.latency.events), run.latency.spread_us)
            : fmt::format("{:.1f} us ({})", run.latency.latency_us,
                          o.latency_us >= 0 ? "--latency-us"
                                            : "too few events to estimate: a Gen3's typical; give --latency-us"));
    const double n = std::max<double>(1.0, static_cast<double>(run.events));
    row("events", fmt::format("{} read", with_commas(run.events)));
    for (std::size_t k = 0; k < tag::kOutcomes; ++k) {
        const auto count = run.outcomes[k];
        if (count == 0) continue;
        row("", fmt::format("{:>12} {:5.1f}%  {}", with_commas(count), 100.0 * static_cast<double>(count) / n,
                            tag::kOutcomeNames[k]));
    }
    const bool per_scan = o.rate_hz <= 0;  // fixed-rate frames have no votes, only the filters
    if (per_scan) {
        row("", fmt::format("{:>12}         depth events rejected by their pixel's others",
                            with_commas(run.frames.rejected)));
    }
    row("", fmt::format("{:>12}         pixel depths a {} dropped by the neighbourhood filter (on average)",
                        with_commas(run.frames.isolated /
                                    std::max<std::uint64_t>(1, per_scan ? run.frames.scans : run.frames.frames)),
                        per_scan ? "scan" : "frame"));
    const double events_s = std::max(1e-9, run.event_seconds());
    row("time", fmt::format("{:.2f} s: {:.2f} s building tables, {:.2f} s the events, {:.2f} s writing files",
                            run.seconds, run.setup_seconds, run.event_seconds(), run.write_seconds));
    row("", fmt::format("the events: {:.0f} ns each ({:.2f} s reading and decoding), {}, {:.2f} s of recording per "
                        "second",
                        1e9 * events_s / n, run.decode_seconds, human_rate(n / events_s),
                        static_cast<double>(run.last_t - run.first_t) / 1e6 / events_s));
    row("memory", fmt::format("at most {} events held back", with_commas(run.peak_pending)));
    if (run.frame) {
        row("wrote", fmt::format("{}/ {}, {}", o.out, frames::frame_file_names(), reconstruct::kSummaryFile));
        row("", fmt::format("(frame of scans {} to {})", run.frame->first_scan, run.frame->last_scan));
    } else {
        row("wrote", fmt::format("{}/{}: no scan was found", o.out, reconstruct::kSummaryFile));
    }
    if (o.every_frame) row("", fmt::format("every frame in {}/{}/", o.out, reconstruct::kEveryFrameFolder));
}

void run_reconstruct(const ReconstructCliOptions& o) {
    const std::filesystem::path recording = o.recording;
    std::string rig_source;
    const std::filesystem::path rig_path =
        o.rig.empty() ? reconstruct::default_rig(recording, &rig_source) : std::filesystem::path(o.rig);
    if (rig_path.empty()) {
        throw InputError(o.recording, std::nullopt,
                         "--rig not given, and neither a session file nor a rig.yaml beside the recording names one");
    }
    rig::Rig rig = rig::load_rig(rig_path);
    if (!o.camera_info.empty()) rig.camera = rig::load_camera_info(o.camera_info);
    std::vector<pattern::Sequence> candidates;
    std::string source;
    for (const auto& s : o.sequences) {
        candidates.push_back(pattern::make_sequence(pattern::sequence_spec_from_argument(s)));
    }
    if (candidates.empty()) {
        candidates = reconstruct::default_candidates(recording, &source);
    } else {
        source = "--sequence";
    }
    reconstruct::ReconstructOptions options;
    if (o.latency_us >= 0) options.latency_us = o.latency_us;
    options.range = {o.min_depth, o.max_depth};
    options.start_us = o.start_us;
    options.end_us = o.end_us;
    options.frames.average_scans = o.average;
    options.rate_hz = o.rate_hz;
    options.frames.subpixel = !o.no_subpixel;
    options.frames.raw = o.raw;
    options.sequencer.tolerance_us = o.tolerance_us;
    reconstruct::OutputOptions output;
    output.every_frame = o.every_frame;
    if (!o.events.empty()) output.events = o.events;
    ProgressLine bar(std::chrono::milliseconds(500));
    output.progress = [&bar](double f) {
        if (bar.due()) bar.show(bar.bar("reconstructing", f));
    };
    const auto run = reconstruct::reconstruct_to_directory(recording, rig, candidates, options, o.out, output);
    bar.finish(bar.bar("reconstructing", 1.0));
    report(o, run, candidates, source,
           o.rig.empty() ? fmt::format("{} (not given: {})", rig_path.string(), rig_source) : rig_path.string());
}

}  // namespace

void add_reconstruct_command(CLI::App& app) {
    auto o = std::make_shared<ReconstructCliOptions>();
    CLI::App* cmd = app.add_subcommand(
        "reconstruct", "Reconstruct depth, colour and point clouds from a recording (E-RGB-D, per event)");
    cmd->footer(
        "Reads the projector's trigger pulses on channel 0 to know which pattern was on, tags every event with its "
        "depth or colour, and combines each scan into frames. Writes to DIR: " +
        reconstruct::output_files_help() +
        ".\n\n"
        "Examples:\n  ergbd reconstruct out/sim/recording.raw --out out/rec\n"
        "  ergbd reconstruct rec.raw --rig rig.yaml --sequence M3L45 --average 10 --out out/avg\n"
        "  ergbd reconstruct rec.raw --rig rig.yaml --events out/events.csv --end-us 50000 --out out/rec");
    cmd->add_option("recording", o->recording, "RAW, DAT or CSV recording with trigger edges")
        ->required()
        ->check(CLI::ExistingFile);
    cmd->add_option("--rig", o->rig,
                    "Rig file: ours, or ESL's calib.yaml (default: the session file's, else rig.yaml beside the "
                    "recording)");
    cmd->add_option("--camera-info", o->camera_info,
                    "The camera's intrinsics from a ROS camera_info YAML instead of the rig file's")
        ->check(CLI::ExistingFile);
    cmd->add_option("--sequence", o->sequences,
                    "Sequence name or YAML file the projector shows; repeat for several (default: those of the "
                    "session.yaml beside the recording, else every sequence the project names, found from the "
                    "trigger pulses)");
    cmd->add_option("--out", o->out, "The folder to write (created if needed)")->required();
    cmd->add_option("--events", o->events, "Also write every tagged event here (.csv: CSV, else binary)");
    cmd->add_option("--average", o->average, "Frames average this many scans (the paper's ground truth: 10)")
        ->capture_default_str()
        ->check(CLI::Range(1, 1000));
    cmd->add_option("--rate", o->rate_hz,
                    "Frames at this rate (Hz) instead of one per scan: each pixel's latest depth event within the "
                    "last scan's time, the colour of the last scan")
        ->check(CLI::Range(0.001, 1e6));
    cmd->add_option("--start-us", o->start_us, "Ignore CD events before this time");
    cmd->add_option("--end-us", o->end_us, "Ignore CD events from this time on");
    cmd->add_option("--latency-us", o->latency_us, "Pixel latency to use instead of estimating it");
    cmd->add_option("--min-depth", o->min_depth, "Nearest depth kept, mm")->capture_default_str();
    cmd->add_option("--max-depth", o->max_depth, "Farthest depth kept, mm")->capture_default_str();
    cmd->add_option("--tolerance-us", o->tolerance_us, "On trigger pulse widths and times")->capture_default_str();
    cmd->add_flag("--no-subpixel", o->no_subpixel, "One depth per line or dot instead of the sub-pixel refinement");
    cmd->add_flag("--raw", o->raw,
                  "The paper's frames: each pixel's depth from its own events alone (no votes of its neighbours, "
                  "sub-pixel refinement or filters); about twice as fast, far noisier");
    cmd->add_flag("--every-frame", o->every_frame, "Write every frame into frames/");
    cmd->callback([o] { run_reconstruct(*o); });
}

}  // namespace ergbd::cli
