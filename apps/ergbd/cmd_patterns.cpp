// ergbd patterns: a sequence's images, previews, contact sheet, LightCrafter export and timing, in a folder.

#include <algorithm>
#include <filesystem>
#include <memory>

#include <fmt/format.h>

#include "commands.hpp"
#include "ergbd/pattern/export.hpp"
#include "report.hpp"

namespace ergbd::cli {
namespace {

struct PatternsOptions {
    std::vector<std::string> sequences;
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
    std::vector<int> images = program.image_lut;
    std::sort(images.begin(), images.end());
    images.erase(std::unique(images.begin(), images.end()), images.end());
    row("lightcrafter",
        fmt::format("{} mode, {} LUT entries, {} flash images{}",
                    program.variable_exposure ? "variable-exposure" : "standard", program.lut.size(), images.size(),
                    program.images.empty() ? fmt::format(" ({} of the set)", fmt::join(images, ", ")) : ""));
    row("wrote", files.contact_sheet.string());
    row("", fmt::format("{} native and {} preview PNGs, {}", files.native.size(), files.previews.size(),
                        files.sequence_json.string()));
    if (!files.flash_images.empty()) {
        row("", fmt::format("{} BMPs, {}, {}", files.flash_images.size(), files.lut_json.string(),
                            files.commands_txt.string()));
    } else {
        row("", fmt::format("{}, {}", files.lut_json.string(), files.commands_txt.string()));
    }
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
        "lightcrafter/ (24-bit BMPs with the patterns as bit planes, lut.json, the USB command stream).\n"
        "Several sequences make a set for one flash (the adaptive patterns' choice): every distinct plane stored once "
        "in DIR/flash/image_NN.bmp, each sequence within the two images the DLPC350 preloads, and each sequence's "
        "files in DIR/NAME/ with its LUTs into the shared flash. 'projector upload NAME --set ...' starts one of "
        "them.\n\n"
        "Examples:\n  ergbd patterns M3L45 --out out/M3L45\n  ergbd patterns my_sequence.yaml --out out/mine\n"
        "  ergbd patterns M3L45 M3L45-gap M4L23 --out out/set");
    cmd->add_option("sequence", o->sequences, "Sequence names or YAML files (several: one flash for all)")->required();
    cmd->add_option("--out", o->out, "The folder to write (created if needed)")->required();
    cmd->callback([o] {
        std::vector<pattern::Sequence> sequences;
        for (const auto& s : o->sequences) {
            sequences.push_back(pattern::make_sequence(pattern::sequence_spec_from_argument(s)));
        }
        if (sequences.size() == 1) {
            const pattern::lcr4500::Program program = pattern::lcr4500::make_program(sequences[0]);
            print_summary(sequences[0], program, pattern::export_sequence(sequences[0], program, o->out));
            return;
        }
        const pattern::lcr4500::FlashSet set = pattern::lcr4500::make_flash_set(sequences);
        const std::filesystem::path out(o->out);
        std::size_t alone = 0;
        for (std::size_t i = 0; i < sequences.size(); ++i) {
            print_summary(sequences[i], set.programs[i],
                          pattern::export_sequence(sequences[i], set.programs[i], out / sequences[i].name));
            alone += static_cast<std::size_t>(sequences[i].image_count());
        }
        const auto images = pattern::write_flash_images(set.images, out / "flash");
        fmt::print("flash: {} images for the {} sequences ({} each alone), {}/flash/image_00.bmp ...\n", images.size(),
                   sequences.size(), alone, o->out);
    });
}

}  // namespace ergbd::cli
