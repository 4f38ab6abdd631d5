#pragma once
// Reading event recordings as a stream of batches.
//
//     auto reader = ergbd::open_reader("recording.raw");
//     ergbd::EventBatch batch;
//     while (reader->read(batch)) { /* batch.cd, batch.triggers, in time order */ }
//
// Memory is bounded by the batch and one chunk of the file, whatever the file's size. A problem in the file
// (truncation, an event outside the sensor, a malformed record) is thrown as an InputError naming the file and the
// byte offset; every event decoded before the problem has been returned by earlier calls.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "ergbd/io/errors.hpp"
#include "ergbd/io/events.hpp"
#include "ergbd/io/formats.hpp"

namespace ergbd {

inline constexpr std::size_t kDefaultBatchEvents = std::size_t{1} << 16;
/// The most CD events a batch holds, whatever is asked (16 M events, 256 MiB).
inline constexpr std::size_t kMaxBatchEvents = std::size_t{1} << 24;

struct ReaderOptions {
    std::optional<EventFormat> format;  ///< read as this format instead of detecting it (e.g. headerless EVT data)
    std::optional<Geometry> geometry;   ///< use this geometry instead of the one the file states or implies
    /// The live path (RAW): a word the decoder refuses is handed here and stepped over, and reading goes on with
    /// the words after it (ReaderStats::skipped_words counts them). Unset: the refused word ends the reading with an
    /// InputError, as a file converted offline should.
    std::function<void(const InputError&)> on_bad_word;
};

/// One "% key value" line of a RAW or DAT file's text header.
struct HeaderField {
    std::string key;
    std::string value;
};

/// What a recording says about itself, before any event is decoded.
struct RecordingInfo {
    std::string path;
    EventFormat format = EventFormat::Evt3;
    Geometry geometry;                ///< unknown if neither the file nor the options tell
    std::string geometry_source;      ///< which header line, camera or option gave the geometry
    std::string format_source;        ///< which header line gave the format
    std::vector<HeaderField> header;  ///< the text header's fields, in file order
    std::uint64_t data_offset = 0;    ///< first byte after the header
    std::uint64_t size_bytes = 0;     ///< size of the main file
    std::string trigger_path;         ///< DAT and CSV: the trigger file read beside the CD file, if any
};

/// What the decoder saw, for `ergbd info`.
struct ReaderStats {
    std::vector<std::pair<std::string, std::uint64_t>> words_by_type;  ///< RAW: per word type seen, in type order
    std::uint64_t unknown_words = 0;           ///< RAW: words of a type the format does not define (skipped)
    std::uint64_t words_before_time_base = 0;  ///< RAW: skipped before the first TIME_HIGH
    std::uint64_t time_high_loops = 0;         ///< RAW: wraps of the time counter
    std::uint64_t time_wraps = 0;              ///< DAT: wraps of the 32-bit timestamp
    std::uint64_t records = 0;                 ///< DAT: records; CSV: event lines
    std::uint64_t truncated_tail_bytes = 0;    ///< bytes of an incomplete word or record at the end
    std::uint64_t skipped_words = 0;           ///< RAW with ReaderOptions::on_bad_word: words refused and skipped
};

class EventReader {
public:
    virtual ~EventReader() = default;

    [[nodiscard]] const RecordingInfo& info() const { return info_; }

    /// Clears `batch` and fills it with the next CD events, at most `max_cd_events` (but always room for one
    /// word's events: 12 in EVT 3.0, 32 in EVT 2.1), and with the trigger edges up to the last of them (at most
    /// `max_cd_events` of those too; the rest follow first in the next batch). Returns false, with an empty batch,
    /// at the end.
    virtual bool read(EventBatch& batch, std::size_t max_cd_events = kDefaultBatchEvents) = 0;

    [[nodiscard]] virtual ReaderStats stats() const = 0;
    /// Progress: bytes of the main file consumed so far, out of info().size_bytes.
    [[nodiscard]] virtual std::uint64_t bytes_consumed() const = 0;

protected:
    RecordingInfo info_;
};

/// Opens a recording. The format comes from the content (RAW and DAT headers, CSV lines), the extension
/// breaking ties, unless `options.format` says. Throws FileError if the file cannot be read, InputError if it is
/// not a recording ergbd can read.
std::unique_ptr<EventReader> open_reader(const std::filesystem::path& path, const ReaderOptions& options = {});

/// Reads a recording already in memory (a file loaded, bytes received) as open_reader() reads a file, `name` in
/// its messages. No copy: the bytes must outlive the reader. Trigger files beside a DAT or CSV file are not read.
std::unique_ptr<EventReader> open_memory_reader(std::span<const std::uint8_t> bytes,
                                                const std::string& name = "<memory>",
                                                const ReaderOptions& options = {});
/// The same, the reader sharing the bytes' ownership.
std::unique_ptr<EventReader> open_memory_reader(std::shared_ptr<const std::vector<std::uint8_t>> bytes,
                                                const std::string& name = "<memory>",
                                                const ReaderOptions& options = {});

/// A whole recording in memory: for small files and tests. Prefer the streaming reader for anything large.
struct Recording {
    RecordingInfo info;
    std::vector<EventCD> cd;
    std::vector<EventExtTrigger> triggers;
};
Recording read_all(const std::filesystem::path& path, const ReaderOptions& options = {});
Recording read_all(EventReader& reader);

/// The trigger file that goes with a DAT or CSV file: "rec_cd.dat" and "rec.dat" go with "rec_trigger.dat".
std::filesystem::path trigger_sibling_path(const std::filesystem::path& path);

}  // namespace ergbd
