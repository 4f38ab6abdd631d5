// ergbd convert: any supported recording to any supported format, optionally cut to a time range.

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <vector>

#include <unistd.h>

#include <fmt/format.h>

#include "commands.hpp"
#include "ergbd/io/errors.hpp"
#include "ergbd/io/read_ahead.hpp"
#include "ergbd/io/reader.hpp"
#include "ergbd/io/writer.hpp"
#include "input_options.hpp"
#include "progress.hpp"
#include "report.hpp"

namespace ergbd::cli {
namespace {

struct ConvertOptions {
    std::string input;
    std::string output;
    std::string format;
    std::optional<timestamp_us> start_us;
    std::optional<timestamp_us> end_us;
    InputOptions input_options;
};

/// The output format: --format, else the extension; ".raw" keeps the input's EVT version (EVT 3.0 otherwise).
EventFormat output_format(const ConvertOptions& o, EventFormat input_format) {
    if (!o.format.empty()) return *parse_format_name(o.format);
    const auto from_ext = format_from_extension(o.output);
    if (!from_ext) {
        throw std::invalid_argument(fmt::format(
            "cannot tell the output format from '{}': use a .raw, .dat or .csv name, or --format", o.output));
    }
    if (*from_ext == EventFormat::Evt3 && input_format == EventFormat::Evt2) return EventFormat::Evt2;
    return *from_ext;
}

/// Refuses an output that would replace a file the conversion reads (the input, or the trigger file beside it).
void check_not_overwriting(const RecordingInfo& input, const std::filesystem::path& output, EventFormat format) {
    std::vector<std::filesystem::path> reads{input.path};
    if (!input.trigger_path.empty()) reads.emplace_back(input.trigger_path);
    std::vector<std::filesystem::path> writes{output};
    if (format == EventFormat::Dat || format == EventFormat::Csv) writes.push_back(trigger_sibling_path(output));
    for (const auto& w : writes) {
        for (const auto& r : reads) {
            std::error_code ec;
            if (std::filesystem::exists(w, ec) && std::filesystem::equivalent(w, r, ec)) {
                throw std::invalid_argument(
                    fmt::format("writing {} would replace {}, which this conversion reads: choose another output name",
                                w.string(), r.string()));
            }
        }
    }
}

void run_convert(const ConvertOptions& o) {
    // Decoding on one core, converting and writing on the other.
    auto reader = read_ahead(open_reader(o.input, o.input_options.reader_options()));
    const RecordingInfo& info = reader->info();
    const EventFormat format = output_format(o, info.format);
    check_not_overwriting(info, o.output, format);
    auto writer = open_writer(o.output, format, {.geometry = info.geometry});

    const timestamp_us start = o.start_us.value_or(std::numeric_limits<timestamp_us>::min());
    const timestamp_us end = o.end_us.value_or(std::numeric_limits<timestamp_us>::max());
    const bool cut = o.start_us || o.end_us;
    std::uint64_t cd_written = 0;
    std::uint64_t triggers_written = 0;
    ProgressLine progress;
    EventBatch batch;
    EventBatch kept;
    std::optional<InputError> problem;
    try {
        while (reader->read(batch)) {
            const EventBatch* out = &batch;
            if (cut) {
                kept.clear();
                timestamp_us earliest = std::numeric_limits<timestamp_us>::max();
                for (const EventCD& e : batch.cd) {
                    earliest = std::min(earliest, e.t);
                    if (e.t >= start && e.t < end) kept.cd.push_back(e);
                }
                for (const EventExtTrigger& e : batch.triggers) {
                    earliest = std::min(earliest, e.t);
                    if (e.t >= start && e.t < end) kept.triggers.push_back(e);
                }
                out = &kept;
                if (earliest >= end) break;  // the rest of the recording is later still
            }
            writer->write(*out);
            cd_written += out->cd.size();
            triggers_written += out->triggers.size();
            if (progress.due()) {
                const double pct = info.size_bytes > 0 ? 100.0 * static_cast<double>(reader->bytes_consumed()) /
                                                             static_cast<double>(info.size_bytes)
                                                       : 0.0;
                progress.show(fmt::format("converting: {:5.1f}%  {} events  {:.1f} s", pct,
                                          with_commas(cd_written + triggers_written), progress.seconds()));
            }
        }
    } catch (const InputError& e) {
        problem = e;
    }
    writer->close();
    progress.finish();

    std::string files;
    for (const auto& p : writer->paths()) files += fmt::format("{}{}", files.empty() ? "" : " and ", p.string());
    const std::uint64_t dropped = writer->triggers_not_written();
    fmt::print("wrote {} CD events and {} trigger edges as {} to {} ({:.2f} s)\n", with_commas(cd_written),
               with_commas(triggers_written - dropped), format_description(format), files, progress.seconds());
    if (dropped > 0) {
        fmt::print(
            "  {} trigger edges not written: {} is no file to put a trigger file beside (RAW carries them in "
            "one file)\n",
            with_commas(dropped), o.output);
    }
    if (problem) {
        fmt::print(stderr, "ergbd: error: {}\nergbd: kept the {} events decoded before byte {}\n", problem->what(),
                   with_commas(cd_written + triggers_written), problem->byte_offset().value_or(0));
        throw ExitCode{2};
    }
}

}  // namespace

void add_convert_command(CLI::App& app) {
    auto o = std::make_shared<ConvertOptions>();
    CLI::App* cmd =
        app.add_subcommand("convert",
                           "Convert a recording between RAW (EVT 2.0, 3.0), DAT and CSV (and from AEDAT 4), "
                           "or cut it in time");
    cmd->footer(
        "The output format comes from OUT's extension (.raw keeps the input's EVT version, else EVT 3.0; .dat; "
        ".csv) unless --format says. DAT and CSV outputs put trigger edges in a second file beside OUT "
        "(NAME_trigger.dat, NAME_trigger.csv), and reading NAME.dat or NAME.csv picks that file up again. AEDAT 4 "
        "is read, not written; its times are DV's Unix microseconds, which RAW and DAT cannot carry: convert it to "
        "CSV.\n"
        "If the input has a problem, the events before it are written, the message says where it stopped, and the "
        "exit code is 2.\n\n"
        "Examples:\n  ergbd convert gen3.raw gen3.csv\n  ergbd convert in.raw out.raw --format evt3\n"
        "  ergbd convert in.raw first_second.dat --start-us 0 --end-us 1000000");
    cmd->add_option("input", o->input, "The recording to read (.raw, .dat, .csv, .aedat4)")
        ->required()
        ->check(CLI::ExistingFile);
    cmd->add_option("output", o->output, "The file to write (replaced if it exists)")->required();
    cmd->add_option("--format", o->format, "Output format: evt2, evt3, dat or csv")
        ->check(CLI::IsMember({"evt2", "evt3", "dat", "csv"}, CLI::ignore_case));
    cmd->add_option("--start-us", o->start_us, "Keep events at or after this time (us, sensor clock)");
    cmd->add_option("--end-us", o->end_us, "Keep events before this time (us, sensor clock)");
    o->input_options.add_to(*cmd);
    cmd->callback([o] { run_convert(*o); });
}

}  // namespace ergbd::cli
