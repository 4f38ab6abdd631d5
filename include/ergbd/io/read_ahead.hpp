#pragma once
// Decoding on a thread of its own: the next batches are decoded while the caller works on this one.
//
//     auto reader = ergbd::read_ahead(ergbd::open_reader("recording.raw"));
//     while (reader->read(batch)) { /* as from the reader itself */ }
//
// The batches, their order and the errors are the reader's: an InputError comes out of read() after every batch
// decoded before it. Memory: at most `queued` batches ahead.
#include <cstddef>
#include <memory>

#include "ergbd/io/reader.hpp"

namespace ergbd {

/// Wraps `reader`, which the returned reader owns and reads on its own thread, `max_cd_events` a batch (read()'s
/// own limit is not used), keeping up to `queued` (at least 1) batches decoded ahead. stats() and bytes_consumed()
/// tell what has been decoded, which runs ahead of what read() returned.
std::unique_ptr<EventReader> read_ahead(std::unique_ptr<EventReader> reader, std::size_t queued = 4,
                                        std::size_t max_cd_events = kDefaultBatchEvents);

}  // namespace ergbd
