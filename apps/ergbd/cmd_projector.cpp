// ergbd projector upload: configure and start a sequence on a LightCrafter 4500 over USB.

#include <memory>

#include <fmt/format.h>

#include "commands.hpp"
#include "ergbd/pattern/lightcrafter.hpp"

namespace ergbd::cli {

void add_projector_command(CLI::App& app) {
    CLI::App* projector = app.add_subcommand("projector", "Drive a TI DLP LightCrafter 4500 over USB");
    projector->require_subcommand(1);
    struct UploadOptions {
        std::string sequence;
        bool dry_run = false;
    };
    auto o = std::make_shared<UploadOptions>();
    CLI::App* upload = projector->add_subcommand("upload", "Configure a sequence on the projector and start it");
    upload->footer(
        "Stops the projector, sets pattern mode from flash, writes the pattern LUT and image LUT of SEQUENCE, "
        "validates and starts it. The flash must already hold the images `ergbd patterns` writes "
        "(lightcrafter/image_NN.bmp, at flash indices 0, 1, ...: load them with TI's LightCrafter 4500 GUI). "
        "--dry-run prints the USB HID reports instead of sending them.\n\n"
        "Examples:\n  ergbd projector upload M3L23 --dry-run\n  ergbd projector upload M4L23");
    upload->add_option("sequence", o->sequence, "A sequence name or a YAML file")->required();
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
    });
}

}  // namespace ergbd::cli
