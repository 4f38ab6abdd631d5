// ergbd projector: configure and start a sequence on a LightCrafter 4500 over USB, and read its state.

#include <algorithm>
#include <filesystem>
#include <memory>

#include <fmt/format.h>

#include "commands.hpp"
#include "ergbd/pattern/lightcrafter.hpp"
#include "ergbd/pattern/session.hpp"

namespace ergbd::cli {
namespace {

void print_reports(const std::vector<pattern::lcr4500::HidMessage>& stream) {
    for (const auto& m : stream) {
        fmt::print("# {}\n", m.what);
        for (const auto& report : m.reports) fmt::print("{:02x}\n", fmt::join(report, " "));
    }
}

std::array<int, 3> parse_led_current(const std::string& text) {
    std::array<int, 3> c{};
    char extra = 0;
    if (std::sscanf(text.c_str(), "%d,%d,%d%c", &c[0], &c[1], &c[2], &extra) != 3 ||
        std::any_of(c.begin(), c.end(), [](int v) { return v < 0 || v > 255; })) {
        throw std::invalid_argument(
            fmt::format("--led-current {}: expected R,G,B, each 0 to 255 as TI's GUI shows them (power-up: {})", text,
                        fmt::join(pattern::kDefaultLedCurrent, ",")));
    }
    return c;
}

}  // namespace

void add_projector_command(CLI::App& app) {
    CLI::App* projector = app.add_subcommand("projector", "Drive a TI DLP LightCrafter 4500 over USB");
    projector->require_subcommand(1);
    struct UploadOptions {
        std::string sequence;
        std::string rig;
        std::string session = std::string(pattern::kSessionFile);
        std::string led_current;
        std::vector<std::string> set;
        bool dry_run = false;
    };
    auto o = std::make_shared<UploadOptions>();
    CLI::App* upload = projector->add_subcommand("upload", "Configure a sequence on the projector and start it");
    upload->footer(
        "Stops the projector and reads back that it stopped (sending the stop again if not), sets pattern mode from "
        "flash and reads it back, writes the pattern LUT and image LUT of SEQUENCE and the LED currents if given, "
        "validates (polling for up to 7 s, as TI's GUI does: errors refuse, warnings are printed) and starts it. The "
        "flash must already hold the images `ergbd patterns` writes (lightcrafter/image_NN.bmp, at flash indices 0, "
        "1, ...: load them with TI's LightCrafter 4500 GUI). Then writes the session file (--session) that 'ergbd "
        "reconstruct' finds beside a recording: the sequence, its ID and code pulses, the rig, the time; record into "
        "its folder. --dry-run prints the USB HID reports instead of sending them, and writes no session.\n\n"
        "Examples:\n  ergbd projector upload M3L23 --dry-run\n  ergbd projector upload M4L23 --led-current 60,80,75");
    upload->add_option("sequence", o->sequence, "A sequence name or a YAML file")->required();
    upload->add_option("--rig", o->rig, "The rig file to name in the session (its path as given)");
    upload->add_option("--session", o->session, "Where to write the session file")->capture_default_str();
    upload->add_option("--led-current", o->led_current,
                       "LED currents R,G,B, 0-255 as TI's GUI shows them (power-up 104,135,130); overrides the "
                       "sequence file's led_current");
    upload->add_option("--set", o->set,
                       "The sequences the flash holds, as 'ergbd patterns A B C' packed them (SEQUENCE among them): "
                       "its LUTs then point into that shared flash");
    upload->add_flag("--dry-run", o->dry_run, "Print the reports (64 bytes each, hex) instead of sending them");
    upload->callback([o] {
        const pattern::Sequence seq = pattern::make_sequence(pattern::sequence_spec_from_argument(o->sequence));
        pattern::lcr4500::Program program = pattern::lcr4500::make_program(seq);
        if (!o->set.empty()) {
            const auto in_set = std::find(o->set.begin(), o->set.end(), o->sequence);
            if (in_set == o->set.end()) {
                throw std::invalid_argument(
                    fmt::format("--set {}: {} is not among them", fmt::join(o->set, " "), o->sequence));
            }
            std::vector<pattern::Sequence> sequences;
            for (const auto& s : o->set) {
                sequences.push_back(pattern::make_sequence(pattern::sequence_spec_from_argument(s)));
            }
            program =
                pattern::lcr4500::make_flash_set(sequences).programs[static_cast<std::size_t>(in_set - o->set.begin())];
        }
        if (!o->led_current.empty()) program.led_current = parse_led_current(o->led_current);
        const auto stream = pattern::lcr4500::command_stream(program);
        if (o->dry_run) {
            print_reports(stream);
            return;
        }
        const auto link = pattern::lcr4500::open_usb_link();
        const auto report = pattern::lcr4500::upload(*link, stream);
        fmt::print("{}: {} messages sent ({} stop{}, {} validation read{}); the sequence is running\n", seq.name,
                   stream.size(), report.stop_sends, report.stop_sends == 1 ? "" : "s", report.validation_reads,
                   report.validation_reads == 1 ? "" : "s");
        for (const auto& w : report.warnings) fmt::print("  the LightCrafter's validation: {}\n", w);
        pattern::write_session(o->session,
                               pattern::session_as_named(o->session, {o->sequence}, o->rig, "ergbd projector upload"));
        fmt::print("wrote {}: record into its folder, and 'ergbd reconstruct' finds it\n", o->session);
    });

    auto dry_status = std::make_shared<bool>(false);
    CLI::App* status = projector->add_subcommand("status", "Read the projector's firmware, flash, state and LEDs");
    status->footer(
        "Reads the versions (application, API, software and sequence configuration), the firmware tag, the images "
        "in flash, the display mode and sequence state, the validation, hardware and main status bytes (their set "
        "bits named) and the LED currents. --dry-run prints the reads it would send.");
    status->add_flag("--dry-run", *dry_status, "Print the reports it would send instead");
    status->callback([dry_status] {
        if (*dry_status) {
            print_reports(pattern::lcr4500::status_queries());
            return;
        }
        const auto link = pattern::lcr4500::open_usb_link();
        for (const auto& [name, value] : pattern::lcr4500::describe(pattern::lcr4500::read_status(*link))) {
            fmt::print("  {:<11} {}\n", name, value);
        }
    });
}

}  // namespace ergbd::cli
