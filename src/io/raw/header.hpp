#pragma once
// The text header of a Prophesee RAW file: which EVT format follows, and the sensor's geometry.
//
// Current files say "% format EVT3;height=720;width=1280" and "% geometry 1280x720"; older ones only "% evt 3.0".
// Real Gen3 and Gen4.1 recordings carry neither a format nor a geometry line, so the geometry comes from the camera
// named by "% plugin_name" or "% system_ID".

#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "../percent_header.hpp"
#include "ergbd/io/events.hpp"
#include "ergbd/io/formats.hpp"

namespace ergbd::raw {

struct RawHeader {
    PercentHeader text;
    std::optional<EventFormat> format;  ///< Evt2, Evt21 or Evt3, if the header tells
    std::string format_source;          ///< which line said so
    Geometry geometry;                  ///< unknown if the header does not tell
    std::string geometry_source;
    bool evt21_legacy_order = true;  ///< EVT 2.1 "endianness=legacy" (the default) swaps the 32-bit halves
};

/// Parses the header at the start of `bytes` (the whole header, or all of a shorter file). `name` is for messages.
/// Throws InputError if there is no header, or if its lines contradict each other.
RawHeader parse_raw_header(std::span<const std::uint8_t> bytes, const std::string& name);

/// The sensor geometry of a known camera, from its HAL plugin name or system ID.
std::optional<Geometry> camera_geometry(std::string_view plugin_name, std::optional<int> system_id);

/// A header that OpenEB's tools accept: date, the legacy "% evt" key, "% format" with the geometry, "% geometry",
/// then "% end".
std::string make_raw_header(EventFormat format, Geometry geometry, const std::string& date = {});

}  // namespace ergbd::raw
