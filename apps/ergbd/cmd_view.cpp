// ergbd view: a finished run's frames in the viewer, with a timeline to step through them (docs/viewer.md).

#include <chrono>
#include <thread>

#include <fmt/format.h>

#include "commands.hpp"
#include "ergbd/io/errors.hpp"
#include "ergbd/view/folder_frames.hpp"
#include "ergbd/view/foxglove_outlet.hpp"
#include "ergbd/view/page.hpp"
#include "stop_signals.hpp"

namespace ergbd::cli {
namespace {

struct ViewCommand {
    std::string dir, rig, bind = "127.0.0.1", page, camera = "ergbd";
    std::uint16_t port = 8765;
    double fps = 10;
};

void view_folder(const ViewCommand& c) {
    const std::filesystem::path rig_path =
        c.rig.empty() ? std::filesystem::path(c.dir) / "rig.yaml" : std::filesystem::path(c.rig);
    if (!std::filesystem::exists(rig_path)) {
        throw FileError(fmt::format("{}: no rig.yaml in the folder: give the run's rig with --rig", c.dir));
    }
    const rig::Rig rig = rig::load_rig(rig_path);
    const view::FolderFrames frames(c.dir, rig);

    ros::TopicsOptions topics;
    topics.names.camera = c.camera;
    topics.frame_rate_hz = 0;  // the player chooses which frame to send
    topics.events = topics.tagged = false;
    topics.follow_clock = false;
    view::ServerOptions server;
    server.bind = c.bind;
    server.port = c.port;
    server.page_dir = c.page.empty() ? view::default_page_dir() : c.page;
    view::FoxgloveOutlet viewer(topics.names, server);
    ros::TopicsSink sink(viewer, rig, topics);

    // The timeline: the frame shown, whether it plays, how fast; set by the page (or Foxglove's Parameters panel).
    std::atomic<std::size_t> index = 0;
    std::atomic<bool> playing = false, changed = true;
    std::atomic<double> fps = c.fps;
    viewer.add_parameter({"frame_count", [&] { return view::ParameterValue(double(frames.size())); }, {}});
    viewer.add_parameter({"frame_index", [&] { return view::ParameterValue(double(index)); },
                          [&](const view::ParameterValue& v) {
                              const double i = std::get<double>(v);
                              if (!(i >= 0 && i < double(frames.size()))) {
                                  return fmt::format("0 to {}", frames.size() - 1);
                              }
                              index = static_cast<std::size_t>(i);
                              changed = true;
                              viewer.parameters_changed({"frame_name"});
                              return std::string();
                          }});
    viewer.add_parameter({"frame_name", [&] { return view::ParameterValue(frames.name(index)); }, {}});
    viewer.add_parameter({"playing", [&] { return view::ParameterValue(bool(playing)); },
                          [&](const view::ParameterValue& v) {
                              playing = std::get<bool>(v);
                              return std::string();
                          }});
    viewer.add_parameter({"frame_rate", [&] { return view::ParameterValue(fps.load()); },
                          [&](const view::ParameterValue& v) {
                              const double hz = std::get<double>(v);
                              if (!(hz > 0 && hz <= 200)) return std::string("more than 0, at most 200 frames/s");
                              fps = hz;
                              return std::string();
                          }});
    const std::string url = fmt::format("{}:{}", c.bind, viewer.port());
    fmt::print(stderr, "ergbd view: {} frames of {} at http://{} (and ws://{} for Foxglove); Ctrl-C stops\n",
               frames.size(), c.dir, url, url);

    const StopSignals signals;
    auto next = std::chrono::steady_clock::now();
    auto resent = next;
    while (!StopSignals::requested()) {
        const auto now = std::chrono::steady_clock::now();
        if (playing && now >= next) {
            index = (index + 1) % frames.size();
            changed = true;
            next = now + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                             std::chrono::duration<double>(1 / fps.load()));
            viewer.parameters_changed({"frame_index", "frame_name"});
        }
        // The frame again every half second, for a client that subscribed since.
        if (changed.exchange(false) || now - resent > std::chrono::milliseconds(500)) {
            live::Output output;
            output.frames.push_back(frames.frame(index));
            sink.take(output);
            resent = now;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
}

}  // namespace

void add_view_command(CLI::App& app) {
    auto c = std::make_shared<ViewCommand>();
    CLI::App* cmd = app.add_subcommand("view", "A finished run's frames in the viewer, with a timeline (a browser)");
    cmd->footer(
        "Serves the viewer's page at http://HOST:PORT and the frames of DIR (what `ergbd reconstruct` or `ergbd run` "
        "wrote: every frame of DIR/frames with --every-frame, else the one at the top) over the Foxglove WebSocket "
        "protocol on the same port; the page's timeline steps through them, plays them, and saves snapshots. "
        "Runs until Ctrl-C.\n\nExample:\n  ergbd reconstruct out/sim/recording.raw --every-frame --out out/rec\n"
        "  ergbd view out/rec --rig out/sim/rig.yaml");
    cmd->add_option("DIR", c->dir, "The run's folder")->required()->check(CLI::ExistingDirectory);
    cmd->add_option("--rig", c->rig, "The rig the run used (for the camera's intrinsics); default DIR/rig.yaml")
        ->check(CLI::ExistingFile);
    cmd->add_option("--port", c->port, "The port (0: any free one)")->capture_default_str();
    cmd->add_option("--bind", c->bind, "The address to listen on (127.0.0.1: this host only)")->capture_default_str();
    cmd->add_option("--fps", c->fps, "Frames a second when playing")
        ->capture_default_str()
        ->check(CLI::Range(0.1, 200.0));
    cmd->add_option("--camera-name", c->camera, "The topics' namespace")->capture_default_str();
    cmd->add_option("--view-page", c->page, "Serve this folder's page instead of the built one")
        ->check(CLI::ExistingDirectory);
    cmd->callback([c] { view_folder(*c); });
}

}  // namespace ergbd::cli
