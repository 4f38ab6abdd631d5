#pragma once
// What the reader fuzz targets check: whatever the bytes, open_reader and read either succeed or throw InputError
// (nothing else), end, and keep every event inside the geometry the reader reports.

#include <cstdint>
#include <cstdlib>
#include <vector>

#include "ergbd/io/errors.hpp"
#include "ergbd/io/reader.hpp"

namespace ergbd::fuzz {

inline void read_checked(const std::uint8_t* data, std::size_t size, const ReaderOptions& options,
                         std::size_t batch_size) {
    try {
        auto reader = open_memory_reader({data, size}, "fuzz", options);
        const Geometry g = reader->info().geometry;
        EventBatch batch;
        std::size_t batches = 0;
        while (reader->read(batch, batch_size)) {
            if (batch.empty() || ++batches > 6 * size + 2) std::abort();  // events in every batch, and an end
            for (const EventCD& e : batch.cd) {
                if (g.known() && !g.contains(e.x, e.y)) std::abort();
            }
        }
    } catch (const InputError&) {
    }
}

}  // namespace ergbd::fuzz
