#pragma once
// Writing event recordings, batch by batch.
//
//     auto writer = ergbd::open_writer("out.raw", ergbd::EventFormat::Evt3, {.geometry = {640, 480}});
//     writer->write(batch);   // as many times as needed, in time order
//     writer->close();        // flushes; throws FileError if the disk refused
//
// Any writer followed by the matching reader gives back the same events, in the same order.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "ergbd/io/events.hpp"
#include "ergbd/io/formats.hpp"

namespace ergbd {

struct WriterOptions {
    Geometry geometry;  ///< written into the header when known
    /// The header's date, "YYYY-MM-DD HH:MM:SS"; empty: now (UTC). A fixed date makes a file reproducible.
    std::string date{};
    /// DAT and CSV: where trigger edges go. Default: NAME_trigger.dat / .csv beside the main file, created when the
    /// first edge comes; none beside a device or a pipe (the edges are counted in triggers_not_written()).
    std::optional<std::filesystem::path> trigger_path{};
};

class EventWriter {
public:
    virtual ~EventWriter() = default;

    /// Appends events. Within a call CD events and triggers are merged by time; successive calls must follow in
    /// time. Throws std::invalid_argument for an event the format cannot carry (the message says which and why).
    virtual void write(std::span<const EventCD> cd, std::span<const EventExtTrigger> triggers) = 0;
    void write(const EventBatch& batch) { write(batch.cd, batch.triggers); }

    /// Flushes and closes the files. Throws FileError if writing failed. The destructor closes too, silently.
    virtual void close() = 0;

    /// The files this writer creates: the main file, then the trigger file for DAT and CSV if it has one.
    [[nodiscard]] virtual std::vector<std::filesystem::path> paths() const = 0;
    /// Trigger edges that had no file to go to (DAT or CSV into a device or a pipe, without trigger_path).
    [[nodiscard]] virtual std::uint64_t triggers_not_written() const { return 0; }
};

/// Creates (or replaces) the file(s) for `format`. EVT 2.1 is read-only: asking for it throws std::invalid_argument.
std::unique_ptr<EventWriter> open_writer(const std::filesystem::path& path, EventFormat format,
                                         const WriterOptions& options = {});

}  // namespace ergbd
