#pragma once
// The writers behind open_writer(). Internal to the library.

#include <filesystem>
#include <memory>

#include "ergbd/io/writer.hpp"

namespace ergbd::detail {

inline constexpr std::size_t kFlushBytes = std::size_t{1} << 20;

std::unique_ptr<EventWriter> make_raw_writer(const std::filesystem::path& path, EventFormat format,
                                             const WriterOptions& options);
std::unique_ptr<EventWriter> make_dat_writer(const std::filesystem::path& path, const WriterOptions& options);
std::unique_ptr<EventWriter> make_csv_writer(const std::filesystem::path& path, const WriterOptions& options);

/// "YYYY-MM-DD HH:MM:SS", UTC, for file headers.
std::string header_date_now();

}  // namespace ergbd::detail
