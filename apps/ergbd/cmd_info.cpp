// ergbd info: what a recording holds, read through once.

#include <memory>
#include <optional>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "ergbd/io/errors.hpp"
#include "ergbd/io/reader.hpp"
#include "ergbd/io/recording_stats.hpp"
#include "input_options.hpp"
#include "report.hpp"

namespace ergbd::cli {
namespace {

struct InfoOptions {
    std::string path;
    bool json = false;
    InputOptions input;
};

struct InfoResult {
    RecordingInfo info;
    RecordingStats stats;
    ReaderStats reader;
    std::optional<std::string> error;  // why decoding stopped early
};

InfoResult gather(const InfoOptions& o) {
    InfoResult r;
    auto reader = open_reader(o.path, o.input.reader_options());
    r.info = reader->info();
    EventBatch batch;
    try {
        while (reader->read(batch)) r.stats.add(batch);
    } catch (const InputError& e) {
        r.error = e.what();
    }
    r.reader = reader->stats();
    return r;
}

nlohmann::json histogram_json(const DurationHistogram& h) {
    nlohmann::json j;
    if (h.empty()) return nullptr;
    j["count"] = h.total();
    j["min_us"] = h.min();
    j["median_us"] = h.median();
    j["max_us"] = h.max();
    nlohmann::json distinct = nlohmann::json::array();
    for (const auto& [value, count] : h.counts) {
        if (distinct.size() == 1000) break;
        distinct.push_back({{"us", value}, {"count", count}});
    }
    j["distinct"] = distinct;
    return j;
}

std::vector<std::string> anomalies(const InfoResult& r) {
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

void print_json(const InfoResult& r) {
    const RecordingStats& s = r.stats;
    nlohmann::json j;
    j["file"] = r.info.path;
    j["format"] = std::string(format_name(r.info.format));
    j["format_source"] = r.info.format_source;
    j["geometry"] = r.info.geometry.known()
                        ? nlohmann::json{{"width", r.info.geometry.width}, {"height", r.info.geometry.height}}
                        : nlohmann::json(nullptr);
    j["geometry_source"] = r.info.geometry_source;
    nlohmann::json header = nlohmann::json::object();
    for (const auto& f : r.info.header) header[f.key] = f.value;
    j["header"] = header;
    j["size_bytes"] = r.info.size_bytes;
    j["data_offset"] = r.info.data_offset;
    if (!r.info.trigger_path.empty()) j["trigger_file"] = r.info.trigger_path;
    j["first_t_us"] = s.any_events() ? nlohmann::json(s.first_t) : nlohmann::json(nullptr);
    j["last_t_us"] = s.any_events() ? nlohmann::json(s.last_t) : nlohmann::json(nullptr);
    j["duration_us"] = s.duration();
    j["cd"] = {{"total", s.cd_events()}, {"on", s.cd_on}, {"off", s.cd_off}};
    j["rate"] = {{"mean_ev_per_s", s.mean_rate()}, {"peak_ev_per_ms", s.peak_events_per_ms}};
    nlohmann::json triggers = nlohmann::json::array();
    for (const auto& [id, c] : s.triggers) {
        triggers.push_back({{"id", id},
                            {"rising", c.rising},
                            {"falling", c.falling},
                            {"pulse_width", histogram_json(c.widths)},
                            {"period", histogram_json(c.periods)}});
    }
    j["triggers"] = triggers;
    nlohmann::json words = nlohmann::json::object();
    for (const auto& [name, count] : r.reader.words_by_type) words[name] = count;
    j["words_by_type"] = words;
    if (r.reader.records > 0) j["records"] = r.reader.records;
    j["anomalies"] = {{"cd_backsteps", s.cd_backsteps},
                      {"cd_largest_backstep_us", s.cd_largest_backstep},
                      {"trigger_backsteps", s.trigger_backsteps},
                      {"unknown_words", r.reader.unknown_words},
                      {"words_before_time_base", r.reader.words_before_time_base},
                      {"time_high_loops", r.reader.time_high_loops},
                      {"truncated_tail_bytes", r.reader.truncated_tail_bytes},
                      {"error", r.error ? nlohmann::json(*r.error) : nlohmann::json(nullptr)}};
    fmt::print("{}\n", j.dump(2));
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

void print_text(const InfoResult& r) {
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
        const InfoResult r = gather(*o);
        if (o->json) {
            print_json(r);
        } else {
            print_text(r);
        }
        if (r.error) throw ExitCode{2};
    });
}

}  // namespace ergbd::cli
