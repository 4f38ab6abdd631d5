// ergbd patterns: a sequence's images, previews, contact sheet, LightCrafter export and timing, in a folder.

#include <memory>

#include <fmt/format.h>

#include "commands.hpp"
#include "ergbd/pattern/export.hpp"
#include "report.hpp"

namespace ergbd::cli {
namespace {

struct PatternsOptions {
    std::string sequence;
    std::string out;
};

void print_summary(const pattern::Sequence& seq, const pattern::lcr4500::Program& program,
                   const pattern::ExportedFiles& files) {
    auto row = [](std::string_view label, const std::string& value) { fmt::print("  {:<14} {}\n", label, value); };
    fmt::print("{}\n", seq.name);
    row("mode", fmt::format("{} ({})", seq.spec.mode,
                            seq.spec.mode == 1   ? "colour only"
                            : seq.spec.mode == 2 ? "depth only"
                            : seq.spec.mode == 3 ? "depth then colour"
                                                 : "depth and colour"));
    row("patterns", fmt::format("{} (ID {} us, {}then {} us each)", seq.patterns.size(), seq.id_exposure_us(),
                                seq.code_exposure_us() > 0 ? fmt::format("code {} us, ", seq.code_exposure_us()) : "",
                                seq.spec.exposure_us));
    row("scan",
        fmt::format("{:.3f} ms, {:.1f} scans/s", static_cast<double>(seq.duration_us) / 1000.0, seq.scan_rate_hz()));
    if (!seq.lines.empty()) {
        row("lines",
            fmt::format(
                "{} of {} columns, gap {} columns", seq.lines.size(), seq.lines.front().width,
                seq.lines.size() > 1 ? seq.lines[1].first_column - seq.lines[0].first_column - seq.lines[0].width : 0));
        row("columns",
            fmt::format("{} to {} of 0-{}", seq.lines.front().first_column,
                        seq.lines.back().first_column + seq.lines.back().width - 1, pattern::Dmd::kColumns - 1));
    }
    if (!seq.dots.empty()) {
        row("dots", fmt::format("{} patterns of {} dots ({} units)", seq.dots.size(), seq.dots.front().size(),
                                seq.spec.dot_size));
    }
    if (seq.spec.mode >= 2) row("coverage", fmt::format("{:.1f}% (CP)", seq.coverage_percentage));
    row("lightcrafter", fmt::format("{} mode, {} LUT entries, {} flash images",
                                    program.variable_exposure ? "variable-exposure" : "standard", program.lut.size(),
                                    program.images.size()));
    row("wrote", files.contact_sheet.string());
    row("", fmt::format("{} native and {} preview PNGs, {}", files.native.size(), files.previews.size(),
                        files.sequence_json.string()));
    row("", fmt::format("{} BMPs, {}, {}", files.flash_images.size(), files.lut_json.string(),
                        files.commands_txt.string()));
}

}  // namespace

void add_patterns_command(CLI::App& app) {
    auto o = std::make_shared<PatternsOptions>();
    CLI::App* cmd =
        app.add_subcommand("patterns", "Write a sequence's patterns, contact sheet and LightCrafter export");
    cmd->footer(
        "SEQUENCE is a name (M1, M2L1, M3L23, M3L45, M3D45, M4L23, ... with -wide, -normal or -dense, and -gap for "
        "a dark gap after each pattern) or a YAML "
        "file (docs/sequences.md). Writes to DIR: native/ (912x1140 DMD images), preview/ (orthogonal 1824x1140), "
        "contact_sheet.png, sequence.json (patterns, columns or dots, coverage, timing, trigger edges), and "
        "lightcrafter/ (24-bit BMPs with the patterns as bit planes, lut.json, the USB command stream).\n\n"
        "Examples:\n  ergbd patterns M3L45 --out out/M3L45\n  ergbd patterns my_sequence.yaml --out out/mine");
    cmd->add_option("sequence", o->sequence, "A sequence name or a YAML file")->required();
    cmd->add_option("--out", o->out, "The folder to write (created if needed)")->required();
    cmd->callback([o] {
        const pattern::Sequence seq = pattern::make_sequence(pattern::sequence_spec_from_argument(o->sequence));
        const pattern::lcr4500::Program program = pattern::lcr4500::make_program(seq);
        print_summary(seq, program, pattern::export_sequence(seq, program, o->out));
    });
}

}  // namespace ergbd::cli
