#include "ergbd/io/formats.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <utility>

namespace ergbd {
namespace {

std::string lower(std::string_view s) {
    std::string out(s);
    std::transform(out.begin(), out.end(), out.begin(), [](unsigned char c) { return std::tolower(c); });
    return out;
}

}  // namespace

std::string_view format_name(EventFormat format) {
    switch (format) {
        case EventFormat::Evt2:
            return "evt2";
        case EventFormat::Evt21:
            return "evt21";
        case EventFormat::Evt3:
            return "evt3";
        case EventFormat::Dat:
            return "dat";
        case EventFormat::Csv:
            return "csv";
        case EventFormat::Aedat4:
            return "aedat4";
    }
    return "?";
}

std::string_view format_description(EventFormat format) {
    switch (format) {
        case EventFormat::Evt2:
            return "Prophesee RAW EVT 2.0";
        case EventFormat::Evt21:
            return "Prophesee RAW EVT 2.1";
        case EventFormat::Evt3:
            return "Prophesee RAW EVT 3.0";
        case EventFormat::Dat:
            return "Prophesee DAT";
        case EventFormat::Csv:
            return "CSV (x,y,p,t)";
        case EventFormat::Aedat4:
            return "AEDAT 4.0";
    }
    return "?";
}

std::optional<EventFormat> parse_format_name(std::string_view name) {
    static const std::array<std::pair<std::string_view, EventFormat>, 10> names{{
        {"evt2", EventFormat::Evt2},
        {"evt2.0", EventFormat::Evt2},
        {"evt21", EventFormat::Evt21},
        {"evt2.1", EventFormat::Evt21},
        {"evt3", EventFormat::Evt3},
        {"evt3.0", EventFormat::Evt3},
        {"dat", EventFormat::Dat},
        {"csv", EventFormat::Csv},
        {"raw", EventFormat::Evt3},
        {"aedat4", EventFormat::Aedat4},
    }};
    const std::string key = lower(name);
    for (const auto& [n, f] : names) {
        if (n == key) return f;
    }
    return std::nullopt;
}

std::optional<EventFormat> format_from_extension(const std::filesystem::path& path) {
    const std::string ext = lower(path.extension().string());
    if (ext == ".raw") return EventFormat::Evt3;
    if (ext == ".dat") return EventFormat::Dat;
    if (ext == ".csv") return EventFormat::Csv;
    if (ext == ".aedat4") return EventFormat::Aedat4;
    return std::nullopt;
}

}  // namespace ergbd
