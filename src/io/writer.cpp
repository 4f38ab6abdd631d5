#include "ergbd/io/writer.hpp"

#include <ctime>
#include <stdexcept>

#include <fmt/format.h>

#include "ergbd/io/reader.hpp"
#include "ergbd/io/text_file.hpp"
#include "writer_impl.hpp"

namespace ergbd {

std::filesystem::path detail::trigger_output_path(const std::filesystem::path& path, const WriterOptions& options) {
    if (options.trigger_path) return *options.trigger_path;
    return partial_path(path) == path ? std::filesystem::path() : trigger_sibling_path(path);
}

namespace detail {

std::string header_date(const std::string& date) {
    if (!date.empty()) return date;
    const std::time_t now = std::time(nullptr);
    std::tm utc{};
    gmtime_r(&now, &utc);
    char now_text[32];
    std::strftime(now_text, sizeof now_text, "%Y-%m-%d %H:%M:%S", &utc);
    return now_text;
}

void check_inside(std::span<const EventCD> cd, Geometry geometry, std::string_view format) {
    if (!geometry.known()) return;
    for (const EventCD& e : cd) {
        if (!geometry.contains(e.x, e.y)) {
            throw std::invalid_argument(
                fmt::format("{}: CD event at x={}, y={} (t={}) is outside the {} sensor the file "
                            "states",
                            format, e.x, e.y, e.t, geometry.str()));
        }
    }
}

}  // namespace detail

std::unique_ptr<EventWriter> open_writer(const std::filesystem::path& path, EventFormat format,
                                         const WriterOptions& options) {
    switch (format) {
        case EventFormat::Evt2:
        case EventFormat::Evt3:
            return detail::make_raw_writer(path, format, options);
        case EventFormat::Dat:
            return detail::make_dat_writer(path, options);
        case EventFormat::Csv:
            return detail::make_csv_writer(path, options);
        case EventFormat::Evt21:
            throw std::invalid_argument("EVT 2.1 is read-only in ergbd: write evt2 or evt3");
        case EventFormat::Aedat4:
            throw std::invalid_argument("AEDAT 4.0 is read-only in ergbd: write evt2, evt3, dat or csv");
    }
    throw std::invalid_argument("unknown event format");
}

}  // namespace ergbd
