#pragma once
// What every RAW decoder fuzz target checks: whatever the bytes, the decoder ends, never writes past its buffer,
// never emits an event outside the geometry, and consumes no more than it was given.

#include <cstdint>
#include <cstdlib>
#include <span>
#include <stdexcept>
#include <vector>

#include "ergbd/io/events.hpp"
#include "ergbd/io/raw/decoder.hpp"

namespace ergbd::fuzz {

inline constexpr Geometry kGeometry{640, 480};

[[noreturn]] inline void fail() {
    std::abort();
}

/// Decodes `bytes` in chunks of `chunk` bytes into batches of `batch` events, checking the invariants.
template <class Decoder>
std::vector<EventCD> decode_checked(Decoder& decoder, std::span<const std::uint8_t> bytes, std::size_t chunk,
                                    std::size_t batch, std::vector<EventExtTrigger>& triggers) {
    std::vector<EventCD> all;
    std::vector<EventCD> buffer(batch + Decoder::kMaxEventsPerWord);
    while (!bytes.empty() && !decoder.problem()) {
        std::span<const std::uint8_t> piece = bytes.first(std::min(bytes.size(), chunk));
        if (piece.size() < Decoder::kWordBytes) break;
        raw::DecodeTarget target{buffer.data(), buffer.size(), 0, &triggers};
        const std::size_t used = decoder.decode(piece, target);
        if (used > piece.size() || used % Decoder::kWordBytes != 0 || target.cd_count > buffer.size()) fail();
        for (std::size_t i = 0; i < target.cd_count; ++i) {
            if (!kGeometry.contains(buffer[i].x, buffer[i].y) || (buffer[i].p != 0 && buffer[i].p != 1)) fail();
        }
        all.insert(all.end(), buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(target.cd_count));
        if (used == 0 && !decoder.problem() && target.cd_count == 0) fail();  // no progress: would hang a reader
        bytes = bytes.subspan(used);
    }
    return all;
}

/// Decodes the input (its first byte picks chunk and batch sizes), then checks that what decoded encodes back to
/// the same events, unless the encoder refuses them (time running back across a wrap).
template <class Decoder, class Encoder>
void decode_and_round_trip(const std::uint8_t* data, std::size_t size) {
    if (size < 1) return;
    const std::size_t chunk = Decoder::kWordBytes * (1 + data[0] % 64);
    std::vector<EventExtTrigger> triggers;
    Decoder decoder(kGeometry);
    const auto cd = decode_checked(decoder, std::span(data + 1, size - 1), chunk, 1 + data[0] % 29, triggers);
    if (decoder.problem()) return;
    std::vector<std::uint8_t> bytes;
    try {
        Encoder().encode(cd, triggers, bytes);
    } catch (const std::invalid_argument&) {
        return;
    }
    std::vector<EventExtTrigger> triggers_back;
    Decoder again(kGeometry);
    const auto back = decode_checked(again, bytes, bytes.size() + Decoder::kWordBytes, cd.size() + 1, triggers_back);
    if (back != cd || triggers_back != triggers) fail();
}

}  // namespace ergbd::fuzz
