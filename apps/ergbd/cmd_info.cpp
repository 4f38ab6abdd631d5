// ergbd info: what a recording holds, read through once.

#include <memory>
#include <optional>

#include <fmt/format.h>

#include "commands.hpp"
#include "ergbd/io/errors.hpp"
#include "ergbd/io/recording_report.hpp"
#include "input_options.hpp"
#include "report.hpp"

namespace ergbd::cli {
namespace {

struct InfoOptions {
    std::string path;
    bool json = false;
    InputOptions input;
};

std::vector<std::string> anomalies(const RecordingReport& r) {
    std::vector<std::string> a;
    const RecordingStats& s = r.stats;
    if (s.cd_backsteps > 0) {
        a.push_back(fmt::format("CD timestamps go back {} times (by at most {} us)", with_commas(s.cd_backsteps),
                                s.cd_largest_backstep));
    }
    if (s.trigger_backsteps > 0) {
        a.push_back(fmt::format("trigger timestamps go back {} times", with_commas(s.trigger_backsteps)));
    }
    if (r.reader.unknown_words > 0) {
        a.push_back(fmt::format("{} words of unknown type (skipped)", with_commas(r.reader.unknown_words)));
    }
    if (r.reader.words_before_time_base > 0) {
        a.push_back(fmt::format("{} words before the first TIME_HIGH (skipped: no time base)",
                                with_commas(r.reader.words_before_time_base)));
    }
    if (r.reader.truncated_tail_bytes > 0) {
        a.push_back(fmt::format("truncated tail: the file ends with {} byte(s) of an incomplete word",
                                r.reader.truncated_tail_bytes));
    }
    if (r.error) a.push_back(fmt::format("decoding stopped: {}", *r.error));
    return a;
}

std::string histogram_text(const DurationHistogram& h) {
    std::string text = fmt::format("min {} / median {} / max {} us; distinct:", h.min(), h.median(), h.max());
    std::size_t shown = 0;
    for (const auto& [value, count] : h.counts) {
        if (shown++ == 24) {
            text += fmt::format(" ... {} more", h.counts.size() - 24);
            break;
        }
        text += fmt::format(" {} (x{})", value, with_commas(count));
    }
    return text;
}

void print_text(const RecordingReport& r) {
    const RecordingStats& s = r.stats;
    const RecordingInfo& i = r.info;
    auto row = [](std::string_view label, const std::string& value) { fmt::print("  {:<11} {}\n", label, value); };
    fmt::print("{}\n", i.path);
    row("format", fmt::format("{} (from {})", format_description(i.format), i.format_source));
    row("geometry", i.geometry.known() ? fmt::format("{} (from {})", i.geometry.str(), i.geometry_source)
                                       : "unknown (pass --geometry WxH)");
    auto field = [&i](std::string_view key) -> std::string {
        for (const auto& f : i.header) {
            if (f.key == key) return f.value;
        }
        return {};
    };
    if (const std::string camera = field("plugin_name").empty() ? field("source") : field("plugin_name");
        !camera.empty()) {
        const std::string serial = field("serial_number");
        row("camera", serial.empty() ? camera : fmt::format("{} (serial {})", camera, serial));
    }
    if (const std::string date = field("Date").empty() ? field("date") : field("Date"); !date.empty()) {
        row("recorded", date);
    }
    row("size", fmt::format("{} bytes, events from byte {}", with_commas(i.size_bytes), i.data_offset));
    if (!i.trigger_path.empty()) row("triggers in", i.trigger_path);
    if (s.any_events()) {
        row("time", fmt::format("{} .. {} us ({})", s.first_t, s.last_t, human_duration_us(s.duration())));
    } else {
        row("time", "no events");
    }
    row("CD events",
        fmt::format("{} (ON {}, OFF {})", with_commas(s.cd_events()), with_commas(s.cd_on), with_commas(s.cd_off)));
    row("event rate", fmt::format("{} mean, {} peak (most in any 1 ms)", human_rate(s.mean_rate()),
                                  human_rate(static_cast<double>(s.peak_events_per_ms) * 1e3)));
    if (s.triggers.empty()) row("triggers", "none");
    for (const auto& [id, c] : s.triggers) {
        row("triggers",
            fmt::format("channel {}: {} rising, {} falling", id, with_commas(c.rising), with_commas(c.falling)));
        if (!c.widths.empty()) row("  width", histogram_text(c.widths));
        if (!c.periods.empty()) row("  period", histogram_text(c.periods));
    }
    if (!r.reader.words_by_type.empty()) {
        std::string words;
        for (const auto& [name, count] : r.reader.words_by_type) {
            words += fmt::format("{}{} {}", words.empty() ? "" : ", ", name, with_commas(count));
        }
        row(i.format == EventFormat::Aedat4 ? "packets" : "words", words);
        if (r.reader.time_high_loops > 0) row("time loops", with_commas(r.reader.time_high_loops));
    }
    if (r.reader.records > 0) row("records", with_commas(r.reader.records));
    const auto a = anomalies(r);
    if (a.empty()) row("anomalies", "none");
    for (const auto& line : a) row("anomaly", line);
}

}  // namespace

void add_info_command(CLI::App& app) {
    auto o = std::make_shared<InfoOptions>();
    CLI::App* cmd = app.add_subcommand("info", "Describe a recording: format, geometry, counts, triggers, anomalies");
    cmd->footer(
        "Reads the whole file once and reports: format and geometry (and where each came from), duration, CD events "
        "(ON, OFF), trigger edges by channel with pulse widths and periods (min, median, max and every distinct "
        "value), mean and peak event rate, counts of each word type (AEDAT 4: of each stream's packets and each "
        "trigger type), and anomalies (timestamps that go back, unknown words, words before the first time base, a "
        "truncated tail).\n"
        "Exit code 2 if the file has a problem (truncated, events outside the sensor): the report covers what "
        "precedes it.\n\n"
        "Examples:\n  ergbd info recording.raw\n  ergbd info --json recording.raw\n"
        "  ergbd info --input-format evt3 --geometry 1280x720 headerless.bin");
    cmd->add_option("file", o->path, "The recording (.raw, .dat, .csv, .aedat4)")->required()->check(CLI::ExistingFile);
    cmd->add_flag("--json", o->json, "Print the report as JSON");
    o->input.add_to(*cmd);
    cmd->callback([o] {
        const RecordingReport r = describe_recording(o->path, o->input.reader_options());
        if (o->json) {
            fmt::print("{}\n", recording_report_json(r));
        } else {
            print_text(r);
        }
        if (r.error) throw ExitCode{2};
    });
}

}  // namespace ergbd::cli
