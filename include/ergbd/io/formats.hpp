#pragma once
// The event file formats ergbd reads and writes, and how to tell them apart.

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace ergbd {

enum class EventFormat {
    Evt2,    ///< Prophesee RAW, EVT 2.0: 32-bit words, one event each (Gen3 cameras)
    Evt21,   ///< Prophesee RAW, EVT 2.1: 64-bit words, 32-pixel vectors (read only)
    Evt3,    ///< Prophesee RAW, EVT 3.0: 16-bit words, vectorised (IMX636 / Gen4.1)
    Dat,     ///< Prophesee/Chronocam DAT: 8-byte records, CD and trigger records in separate files
    Csv,     ///< text, one CD event per line "x,y,p,t"; triggers in "<stem>_trigger.csv" as "p,id,t"
    Aedat4,  ///< iniVation AEDAT 4.0 (DV): flatbuffer packets, LZ4 or Zstandard compressed (read only)
};

/// "evt2", "evt21", "evt3", "dat", "csv", "aedat4": the names used on the command line.
std::string_view format_name(EventFormat format);
/// "EVT 2.0" and the like, for reports.
std::string_view format_description(EventFormat format);
/// Parses a command-line name (case-insensitive; "evt2.0", "evt3.0", "evt2.1" accepted too).
std::optional<EventFormat> parse_format_name(std::string_view name);
/// The format a path's extension implies: ".raw" is EVT 3.0 (what current cameras write), ".dat", ".csv", ".aedat4".
std::optional<EventFormat> format_from_extension(const std::filesystem::path& path);
[[nodiscard]] inline bool is_raw_format(EventFormat f) {
    return f == EventFormat::Evt2 || f == EventFormat::Evt21 || f == EventFormat::Evt3;
}

}  // namespace ergbd
