#pragma once
// Prophesee EVT 2.0: 32-bit little-endian words, the type in bits 31-28. One CD event per word; the timestamp's
// low 6 bits ride on every event, the high 28 bits on TIME_HIGH words, and the counter wraps every 2^34 us.

#include <cstdint>
#include <span>
#include <vector>

#include "ergbd/io/raw/decoder.hpp"
#include "ergbd/io/raw/detail/time_high_counter.hpp"

namespace ergbd::raw::evt2 {

// Word layout.
enum Type : unsigned {
    kCdOff = 0x0,       ///< y bits 0-10, x bits 11-21, t[5:0] bits 22-27
    kCdOn = 0x1,        ///< same
    kTimeHigh = 0x8,    ///< t[33:6] in bits 0-27
    kExtTrigger = 0xA,  ///< edge bit 0 (1 rising), channel id bits 8-12, t[5:0] bits 22-27
    kOthers = 0xE,      ///< vendor extensions: skipped
    kContinued = 0xF,   ///< data for the previous word: skipped
};
inline constexpr unsigned kTypeShift = 28;
inline constexpr unsigned kXShift = 11;
inline constexpr std::uint32_t kCoordMask = 0x7FF;
inline constexpr unsigned kTimeLowShift = 22;
inline constexpr std::uint32_t kTimeLowMask = 0x3F;
inline constexpr std::uint32_t kTimeHighMask = 0x0FFFFFFF;
inline constexpr unsigned kTriggerIdShift = 8;
inline constexpr std::uint32_t kTriggerIdMask = 0x1F;
inline constexpr unsigned kTimeHighBits = 28;
inline constexpr unsigned kTimeLowBits = 6;
inline constexpr std::int64_t kTimeLoop = std::int64_t{1} << (kTimeHighBits + kTimeLowBits);  // 2^34 us

extern const WordTypeNames kWordTypeNames;

class Decoder : public DecoderBase {
public:
    static constexpr std::size_t kWordBytes = 4;
    static constexpr std::size_t kMaxEventsPerWord = 1;

    explicit Decoder(Geometry geometry) : DecoderBase(geometry) {}

    /// Decodes the whole words at the start of `bytes` into `out` until they run out, the CD buffer is full, or a
    /// word is refused (see problem()). Returns the number of bytes consumed.
    std::size_t decode(std::span<const std::uint8_t> bytes, DecodeTarget& out);
};

/// Encodes events into EVT 2.0 words, continuing from one call to the next. Throws std::invalid_argument for an
/// event the format cannot carry (coordinates beyond 11 bits, polarity not 0/1, negative time, a trigger id above
/// 31, time running back across a counter wrap, or a gap of more than 1024 wraps).
class Encoder {
public:
    /// Appends the words for `cd` and `triggers`, merged in time order (a trigger goes before CD events of the same
    /// microsecond), to `out`.
    void encode(std::span<const EventCD> cd, std::span<const EventExtTrigger> triggers, std::vector<std::uint8_t>& out);

private:
    TimeHighCounter<kTimeHighBits, kTimeLowBits, 1024> counter_;
};

}  // namespace ergbd::raw::evt2
