#pragma once
// Recordings that are still being made: a RAW file a recorder is writing (Prophesee's tools, `ergbd simulate`), or
// RAW bytes on a pipe. The live sources of `ergbd run`.
//
//     ergbd::StreamOptions o;
//     o.idle_s = 2;  // the recorder stopped: the file has not grown for 2 s
//     auto reader = ergbd::open_following_reader("live.raw", o);
//     while (reader->read(batch)) { /* every event, as soon as its word is in the file */ }
//
// Reading waits for the header to be complete, then returns what has been written so far, whole words at a time,
// and waits for more. Memory stays bounded by a chunk (and the first MiB, kept for the header) however long it runs.
// Set ReaderOptions::on_bad_word to go on after a garbled word, as a live sensor should.

#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>

#include "ergbd/io/reader.hpp"

namespace ergbd {

struct StreamOptions {
    /// Following a file: it ends once it has not grown for this long (a pipe ends when its writer closes it).
    double idle_s = 2.0;
    /// How often a file that has not grown is looked at again, and how often a pipe's wait checks `stop`.
    std::chrono::milliseconds poll{2};
    /// Asked while waiting: true ends the stream at once (with the whole words read so far).
    std::function<bool()> stop;
};

/// Follows a RAW or DAT file as it grows (it must exist). Throws FileError if it cannot be read, InputError if its
/// header is not one ergbd reads (CSV is refused: its lines may be cut anywhere).
std::unique_ptr<EventReader> open_following_reader(const std::filesystem::path& path, const StreamOptions& stream = {},
                                                   const ReaderOptions& options = {});

/// Reads RAW or DAT bytes from a file descriptor (a pipe, standard input: 0) until its end. `name` is used in
/// messages ("<stdin>"). The descriptor stays open.
std::unique_ptr<EventReader> open_descriptor_reader(int fd, const std::string& name, const StreamOptions& stream = {},
                                                    const ReaderOptions& options = {});

}  // namespace ergbd
