#pragma once
// Prophesee EVT 2.1: 64-bit words. As a little-endian u64: valid mask bits 0-31, y bits 32-42, x base bits 43-53,
// t[5:0] bits 54-59, type bits 60-63; each set bit i of the mask is an event at x base + i. The "legacy" byte
// order (IMX636 and Gen4 cameras, and the default when the header does not say) sends the two 32-bit halves the
// other way round. The time counter works as in EVT 2.0. ergbd reads EVT 2.1 but does not write it.

#include <cstdint>
#include <span>

#include "ergbd/io/raw/decoder.hpp"

namespace ergbd::raw::evt21 {

enum Type : unsigned {
    kEvtNeg = 0x0,      ///< OFF events
    kEvtPos = 0x1,      ///< ON events
    kTimeHigh = 0x8,    ///< t[33:6] in bits 32-59
    kExtTrigger = 0xA,  ///< edge bit 32, channel id bits 40-44, t[5:0] bits 54-59
    kOthers = 0xE,
    kContinued = 0xF,
};
inline constexpr unsigned kTypeShift = 60;
inline constexpr unsigned kYShift = 32;
inline constexpr unsigned kXShift = 43;
inline constexpr std::uint64_t kCoordMask = 0x7FF;
inline constexpr unsigned kTimeLowShift = 54;
inline constexpr std::uint64_t kTimeLowMask = 0x3F;
inline constexpr unsigned kTimeHighShift = 32;
inline constexpr std::uint64_t kTimeHighMask = 0x0FFFFFFF;
inline constexpr unsigned kTriggerEdgeShift = 32;
inline constexpr unsigned kTriggerIdShift = 40;
inline constexpr std::uint64_t kTriggerIdMask = 0x1F;
inline constexpr unsigned kTimeHighBits = 28;  // the time counter, as in EVT 2.0: t = wraps * 2^34 + high << 6 + low
inline constexpr unsigned kTimeLowBits = 6;

extern const WordTypeNames kWordTypeNames;

class Decoder : public DecoderBase {
public:
    static constexpr std::size_t kWordBytes = 8;
    static constexpr std::size_t kMaxEventsPerWord = 32;

    Decoder(Geometry geometry, bool legacy_order) : DecoderBase(geometry), legacy_order_(legacy_order) {}

    /// As evt2::Decoder::decode; stops while the CD buffer still has room for a full 32-event vector.
    std::size_t decode(std::span<const std::uint8_t> bytes, DecodeTarget& out);

private:
    bool legacy_order_;
};

}  // namespace ergbd::raw::evt21
