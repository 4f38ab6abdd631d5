// ergbd reconstruct: a recording of the rig to depth, colour and point clouds (the E-RGB-D method, per event). The
// live pipeline on a replay at full speed into a folder: `ergbd run --replay FILE --max-speed`.

#include <chrono>
#include <memory>

#include <fmt/format.h>

#include "commands.hpp"
#include "progress.hpp"
#include "reconstruction_cli.hpp"

namespace ergbd::cli {
namespace {

struct ReconstructCommand {
    std::string recording;
    ReconstructionCliOptions reconstruction;
};

void run_reconstruct(const ReconstructCommand& c) {
    const ReconstructionCliOptions& o = c.reconstruction;
    const RigAndSequences setup = rig_and_sequences(o, c.recording);
    auto source = live::replay_source(c.recording, {.speed = 1, .max_speed = true});
    const FileSinks sinks = file_sinks(o, setup.rig, *source);
    live::RunOptions options = o.run_options();
    ProgressLine bar(std::chrono::milliseconds(500));
    options.status_period = std::chrono::milliseconds(200);
    options.on_status = [&bar](const live::Status& s) {
        if (s.progress >= 0 && bar.due()) bar.show(bar.bar("reconstructing", s.progress));
    };
    const live::RunReport run = live::run(*source, setup.rig, setup.candidates, sinks.all(), options);
    bar.finish(bar.bar("reconstructing", 1.0));
    print_report(o, run, sinks, setup);
}

}  // namespace

void add_reconstruct_command(CLI::App& app) {
    auto c = std::make_shared<ReconstructCommand>();
    CLI::App* cmd = app.add_subcommand(
        "reconstruct", "Reconstruct depth, colour and point clouds from a recording (E-RGB-D, per event)");
    cmd->footer(
        "Reads the projector's trigger pulses on channel 0 to know which pattern was on, tags every event with its "
        "depth or colour, and combines each scan into frames. Writes to DIR: " +
        live::folder_files_help() +
        ".\n\n"
        "The same pipeline as `ergbd run --replay FILE --max-speed`, which also replays in real time, follows a "
        "file being written and reads a pipe.\n\n"
        "Examples:\n  ergbd reconstruct out/sim/recording.raw --out out/rec\n"
        "  ergbd reconstruct rec.raw --rig rig.yaml --sequence M3L45 --average 10 --out out/avg\n"
        "  ergbd reconstruct rec.raw --rig rig.yaml --events out/events.csv --end-us 50000 --out out/rec\n"
        "  ergbd reconstruct rec.raw --out out/rec --bag out/rec.bag --bag-skip tagged   (ROS: docs/ros.md)");
    cmd->add_option("recording", c->recording, "RAW, DAT or CSV recording with trigger edges")
        ->required()
        ->check(CLI::ExistingFile);
    c->reconstruction.add_to(*cmd, "the session file's, else rig.yaml beside the recording", true);
    cmd->callback([c] { run_reconstruct(*c); });
}

}  // namespace ergbd::cli
