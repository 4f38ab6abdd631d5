#pragma once
// The writers behind open_writer(). Internal to the library.

#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "ergbd/io/writer.hpp"

namespace ergbd::detail {

std::unique_ptr<EventWriter> make_raw_writer(const std::filesystem::path& path, EventFormat format,
                                             const WriterOptions& options);
std::unique_ptr<EventWriter> make_dat_writer(const std::filesystem::path& path, const WriterOptions& options);
std::unique_ptr<EventWriter> make_csv_writer(const std::filesystem::path& path, const WriterOptions& options);
/// Where a DAT or CSV writer puts trigger edges (WriterOptions::trigger_path); empty: nowhere.
std::filesystem::path trigger_output_path(const std::filesystem::path& path, const WriterOptions& options);

/// "YYYY-MM-DD HH:MM:SS", UTC, for file headers.
/// `date`, or the time now (UTC) if it is empty, as the headers write it.
std::string header_date(const std::string& date);

/// Throws std::invalid_argument naming the first event outside `geometry` (when it is known): the writer's own
/// reader would refuse the file.
void check_inside(std::span<const EventCD> cd, Geometry geometry, std::string_view format);

}  // namespace ergbd::detail
