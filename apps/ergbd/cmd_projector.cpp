// ergbd projector upload: configure and start a sequence on a LightCrafter 4500 over USB.

#include <filesystem>
#include <memory>

#include <fmt/format.h>

#include "commands.hpp"
#include "ergbd/pattern/lightcrafter.hpp"
#include "ergbd/pattern/session.hpp"

namespace ergbd::cli {

void add_projector_command(CLI::App& app) {
    CLI::App* projector = app.add_subcommand("projector", "Drive a TI DLP LightCrafter 4500 over USB");
    projector->require_subcommand(1);
    struct UploadOptions {
        std::string sequence;
        std::string rig;
        std::string session = std::string(pattern::kSessionFile);
        bool dry_run = false;
    };
    auto o = std::make_shared<UploadOptions>();
    CLI::App* upload = projector->add_subcommand("upload", "Configure a sequence on the projector and start it");
    upload->footer(
        "Stops the projector, sets pattern mode from flash, writes the pattern LUT and image LUT of SEQUENCE, "
        "validates and starts it. The flash must already hold the images `ergbd patterns` writes "
        "(lightcrafter/image_NN.bmp, at flash indices 0, 1, ...: load them with TI's LightCrafter 4500 GUI). "
        "Then writes the session file (--session) that 'ergbd reconstruct' finds beside a recording: the sequence, "
        "its ID and code pulses, the rig, the time; record into its folder. --dry-run prints the USB HID reports "
        "instead of sending them, and writes no session.\n\n"
        "Examples:\n  ergbd projector upload M3L23 --dry-run\n  ergbd projector upload M4L23");
    upload->add_option("sequence", o->sequence, "A sequence name or a YAML file")->required();
    upload->add_option("--rig", o->rig, "The rig file to name in the session (its path as given)");
    upload->add_option("--session", o->session, "Where to write the session file")->capture_default_str();
    upload->add_flag("--dry-run", o->dry_run, "Print the reports (64 bytes each, hex) instead of sending them");
    upload->callback([o] {
        const pattern::Sequence seq = pattern::make_sequence(pattern::sequence_spec_from_argument(o->sequence));
        const auto stream = pattern::lcr4500::command_stream(pattern::lcr4500::make_program(seq));
        if (o->dry_run) {
            for (const auto& m : stream) {
                fmt::print("# {}\n", m.what);
                for (const auto& report : m.reports) fmt::print("{:02x}\n", fmt::join(report, " "));
            }
            return;
        }
        pattern::lcr4500::upload(stream);
        fmt::print("{}: {} messages sent; the sequence is running\n", seq.name, stream.size());
        pattern::write_session(o->session,
                               pattern::session_as_named(o->session, {o->sequence}, o->rig, "ergbd projector upload"));
        fmt::print("wrote {}: record into its folder, and 'ergbd reconstruct' finds it\n", o->session);
    });
}

}  // namespace ergbd::cli
