#include "ergbd/io/recording_report.hpp"

#include <nlohmann/json.hpp>

namespace ergbd {
namespace {

nlohmann::json histogram_json(const DurationHistogram& h) {
    if (h.empty()) return nullptr;
    nlohmann::json j;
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

}  // namespace

RecordingReport describe_recording(const std::filesystem::path& path, const ReaderOptions& options) {
    RecordingReport r;
    auto reader = open_reader(path, options);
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

std::string recording_report_json(const RecordingReport& r) {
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
    return j.dump(2);
}

}  // namespace ergbd
