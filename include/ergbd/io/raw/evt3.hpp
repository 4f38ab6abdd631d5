#pragma once
// Prophesee EVT 3.0: 16-bit little-endian words, the type in bits 15-12. The decoder keeps a state (time, row,
// polarity, vector base) that words update; an event is emitted by EVT_ADDR_X, or one per set bit of VECT_12 and
// VECT_8 from the vector base, which then advances by 12 or 8. The time counter has 24 bits and wraps every
// 2^24 us (16.8 s).

#include <array>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "ergbd/io/raw/decoder.hpp"
#include "ergbd/io/raw/detail/time_high_counter.hpp"

namespace ergbd::raw::evt3 {

enum Type : unsigned {
    kAddrY = 0x0,        ///< y bits 0-10 (bit 11: master/slave camera); CD events follow
    kEmAddrY = 0x1,      ///< as kAddrY, but exposure-measurement events follow (not decoded)
    kAddrX = 0x2,        ///< x bits 0-10, polarity bit 11: one event at (x, current y)
    kVectBaseX = 0x3,    ///< x bits 0-10, polarity bit 11: the base for the vectors that follow
    kVect12 = 0x4,       ///< valid bits 0-11: events at base + i; then base += 12
    kVect8 = 0x5,        ///< valid bits 0-7: events at base + i; then base += 8
    kTimeLow = 0x6,      ///< t[11:0]
    kContinued4 = 0x7,   ///< 4 bits of data for the previous word
    kTimeHigh = 0x8,     ///< t[23:12]; resets t[11:0] to zero
    kExtTrigger = 0xA,   ///< edge bit 0 (1 rising), channel id bits 8-11
    kImu = 0xD,          ///< not decoded
    kOthers = 0xE,       ///< 12-bit subtype, followed by CONTINUED words: skipped
    kContinued12 = 0xF,  ///< 12 bits of data for the previous word
};
inline constexpr unsigned kTypeShift = 12;
inline constexpr std::uint16_t kCoordMask = 0x7FF;
inline constexpr unsigned kPolarityShift = 11;
inline constexpr std::uint16_t kTimeMask = 0xFFF;
inline constexpr unsigned kTimeLowBits = 12;
inline constexpr unsigned kTimeHighBits = 12;
inline constexpr unsigned kTriggerIdShift = 8;
inline constexpr std::uint16_t kTriggerIdMask = 0xF;
inline constexpr std::int64_t kTimeLoop = std::int64_t{1} << 24;  // 16,777,216 us

extern const WordTypeNames kWordTypeNames;

class Decoder : public DecoderBase {
public:
    static constexpr std::size_t kWordBytes = 2;
    static constexpr std::size_t kMaxEventsPerWord = 12;

    explicit Decoder(Geometry geometry);

    /// As evt2::Decoder::decode; stops while the CD buffer still has room for a full 12-event vector.
    std::size_t decode(std::span<const std::uint8_t> bytes, DecodeTarget& out);

private:
    struct State {
        std::int64_t base = 0;  // wraps * 2^24 + (time_high << 12)
        std::int64_t time = 0;  // base + time_low
        std::uint32_t y = 0;
        std::uint32_t x_base = 0;
        std::uint32_t polarity = 0;
    };
    // The row after EM_ADDR_Y: beyond any sensor, so that blocks with EM rows take the checked pass, which skips
    // their events.
    static constexpr std::uint32_t kEmRow = 0xFFFF;

    // Decodes [p, block_end), whose first byte is at `block_offset` in the stream. Returns where it stopped, and
    // false if a row or column beyond the sensor went by (the unchecked pass does not say whether an event was
    // emitted there). With kChecked, it stops at the first word that emits an event outside the sensor and sets
    // problem(). The output has room for 12 events per word.
    template <bool kChecked>
    std::pair<const std::uint8_t*, bool> decode_block(const std::uint8_t* p, const std::uint8_t* block_end,
                                                      std::uint64_t block_offset, State& state, EventCD*& cd,
                                                      std::vector<EventExtTrigger>& triggers);
    void flush_common_counts(std::uint64_t lanes);

    // What a common word (EVT_ADDR_Y, EVT_ADDR_X, VECT_BASE_X, EVT_TIME_LOW) does to the state, as masks.
    struct CommonWord {
        std::uint32_t row = 0;                  // all ones: the payload is the new row
        std::uint32_t base = 0;                 // all ones: the payload and bit 11 are the new vector base and polarity
        std::uint32_t emit_bytes = 0;           // sizeof(EventCD): one event at (payload, row)
        std::uint32_t last_valid = 0x7FFFFFFF;  // a payload above it is beyond the sensor
        std::int64_t time_low = 0;              // all ones: the low 12 bits are the new time low
        std::uint64_t count_lane = 0;           // the word's lane in the packed counts
    };

    State state_;
    std::array<CommonWord, 16> common_{};  // by word type; the limits are this decoder's geometry
};

/// Encodes events into EVT 3.0 words, continuing from one call to the next. Consecutive CD events of the same
/// microsecond, row and polarity with rising x go into VECT_12 / VECT_8 words where that takes fewer words than one
/// EVT_ADDR_X each. Throws std::invalid_argument for an event the format cannot carry (coordinates beyond 11 bits,
/// polarity not 0/1, negative time, a trigger id above 15, time running back across a counter wrap, or a gap of more
/// than 65536 wraps, about 13 days).
class Encoder {
public:
    /// Appends the words for `cd` and `triggers`, merged in time order, to `out`.
    void encode(std::span<const EventCD> cd, std::span<const EventExtTrigger> triggers, std::vector<std::uint8_t>& out);
    /// The next words start again with the time (a TIME_HIGH, even an unchanged one) and the row, so that they
    /// decode alone: a decoder that joins the stream there (a packet of it) only lacks the wraps of the time.
    void restart() {
        restart_ = true;
        y_ = -1;
    }

private:
    void set_time(std::int64_t t, std::vector<std::uint8_t>& out);
    // Encodes cd[first, last): one microsecond, one row, one polarity, x strictly rising.
    void encode_run(const EventCD* first, const EventCD* last, std::vector<std::uint8_t>& out);

    TimeHighCounter<kTimeHighBits, kTimeLowBits, 1 << 16> counter_;
    std::int64_t time_ = -1;  // the decoder's current time after the words written so far
    int y_ = -1;              // the row the decoder is on; -1 before the first EVT_ADDR_Y
    bool restart_ = false;
};

}  // namespace ergbd::raw::evt3
