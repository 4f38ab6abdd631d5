#pragma once
// A recording read through once, and what it holds: what `ergbd info` reports and `ergbd.info()` returns in Python.

#include <filesystem>
#include <optional>
#include <string>

#include "ergbd/io/reader.hpp"
#include "ergbd/io/recording_stats.hpp"

namespace ergbd {

struct RecordingReport {
    RecordingInfo info;
    RecordingStats stats;
    ReaderStats reader;
    std::optional<std::string> error;  ///< why decoding stopped early: the rest of the report covers what precedes it
};

/// Reads the whole recording. Throws FileError / InputError if it cannot be opened; a problem later in the file ends
/// the reading and is kept in `error`.
RecordingReport describe_recording(const std::filesystem::path& path, const ReaderOptions& options = {});

/// The report as JSON: file, format, geometry, header, times, counts, trigger channels with their pulse widths and
/// periods, words by type, anomalies.
std::string recording_report_json(const RecordingReport& report);

}  // namespace ergbd
