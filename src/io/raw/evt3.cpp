#include "ergbd/io/raw/evt3.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <stdexcept>

#include <fmt/format.h>

#include "encoding.hpp"

namespace ergbd::raw::evt3 {
namespace {

// The vector base saturates here, beyond any sensor (events from it fail the geometry check) but low enough that
// base + 11 still fits an EventCD's 16-bit x: a flood of vector words cannot wrap it around to a valid column.
constexpr unsigned kVectorBaseCeiling = 1u << 12;
// The word types decoded on the branch-free path. What each does to the state is a row of masks in a table (see
// Decoder::CommonWord); their counts, and whether a coordinate beyond the sensor went by, are lanes of one
// register: kept in memory indexed by type they would chain each word to the last through a store.
constexpr std::uint32_t kCommonTypes = (1u << kAddrY) | (1u << kAddrX) | (1u << kVectBaseX) | (1u << kTimeLow);
constexpr unsigned kLaneBits = 12;  // lane 0: suspect words; lanes 1-4: EVT_ADDR_Y, EVT_ADDR_X, VECT_BASE_X, TIME_LOW
constexpr std::uint64_t kLaneMask = (std::uint64_t{1} << kLaneBits) - 1;
constexpr std::size_t kMaxBlockWords = kLaneMask;  // so that no lane overflows within a block
constexpr std::uint64_t lane(unsigned i) {
    return std::uint64_t{1} << (i * kLaneBits);
}
static_assert(5 * kLaneBits <= 64, "five lanes must fit one register");

// Writes the events of a vector word: slot i is `first` moved i columns right, kept if bit i of `valid` is set.
template <unsigned kSlots>
inline EventCD* emit_vector(EventCD* cd, EventCD first, std::uint32_t valid) {
    for (unsigned i = 0; i < kSlots; ++i) {
        *cd = first;
        cd->x = static_cast<std::uint16_t>(first.x + i);
        cd += (valid >> i) & 1u;
    }
    return cd;
}

inline std::uint16_t word(unsigned type, unsigned payload) {
    return static_cast<std::uint16_t>((type << kTypeShift) | payload);
}

}  // namespace

const WordTypeNames kWordTypeNames{
    "EVT_ADDR_Y",    "EM_ADDR_Y", "EVT_ADDR_X",  "VECT_BASE_X", "VECT_12", "VECT_8", "EVT_TIME_LOW", "CONTINUED_4",
    "EVT_TIME_HIGH", nullptr,     "EXT_TRIGGER", nullptr,       nullptr,   "IMU",    "OTHERS",       "CONTINUED_12"};

Decoder::Decoder(Geometry geometry) : DecoderBase(geometry) {
    common_[kAddrY] = {.row = ~0u, .last_valid = limits_.height - 1, .count_lane = lane(1)};
    common_[kAddrX] = {.emit_bytes = sizeof(EventCD), .last_valid = limits_.width - 1, .count_lane = lane(2)};
    common_[kVectBaseX] = {.base = ~0u, .count_lane = lane(3)};
    common_[kTimeLow] = {.time_low = ~std::int64_t{0}, .count_lane = lane(4)};
}

std::size_t Decoder::decode(std::span<const std::uint8_t> bytes, DecodeTarget& out) {
    if (problem_) return 0;
    const std::uint8_t* const begin = bytes.data();
    const std::uint8_t* const end = begin + bytes.size() / kWordBytes * kWordBytes;
    const std::uint8_t* p = begin;
    if (!have_time_base_) {
        p = skip_to_time_base<kWordBytes>(
            p, end, kTimeHigh, load_le<std::uint16_t>, [](std::uint16_t w) { return unsigned{w} >> kTypeShift; },
            [](std::uint16_t w) { return std::int64_t{w & kTimeMask} << kTimeLowBits; });
        state_.base = state_.time = time_base_;
    }

    EventCD* cd = out.cd + out.cd_count;
    EventCD* const cd_end = out.cd + out.cd_capacity;
    State s = state_;
    while (p < end) {
        // A block of words that cannot overflow the CD buffer (a word emits at most 12 events) nor the packed word
        // counts, so that the loop over its words checks neither.
        const auto words =
            std::min<std::size_t>({static_cast<std::size_t>(end - p) / kWordBytes,
                                   static_cast<std::size_t>(cd_end - cd) / kMaxEventsPerWord, kMaxBlockWords});
        if (words == 0) break;
        const std::uint8_t* const block_end = p + words * kWordBytes;
        // Decode with a cheap conservative test: a row or column word beyond the sensor raises a flag (and so
        // does starting on such a row). Only then is the block decoded again from where it started, checking every
        // event, to stop at the exact word with every event before it kept.
        if (s.y < limits_.height) {
            const State before = s;
            EventCD* const block_cd = cd;
            const std::size_t block_triggers = out.triggers->size();
            const WordCounts block_counts = counts_;
            if (decode_block<false>(p, block_end, 0, s, cd, *out.triggers).second) [[likely]] {
                p = block_end;
                continue;
            }
            s = before;
            cd = block_cd;
            out.triggers->resize(block_triggers);
            counts_ = block_counts;
        }
        p = decode_block<true>(p, block_end, consumed_ + static_cast<std::uint64_t>(p - begin), s, cd, *out.triggers)
                .first;
        if (problem_) break;
    }
    state_ = s;
    out.cd_count = static_cast<std::size_t>(cd - out.cd);
    const auto used = static_cast<std::size_t>(p - begin);
    consumed_ += used;
    return used;
}

template <bool kChecked>
std::pair<const std::uint8_t*, bool> Decoder::decode_block(const std::uint8_t* p, const std::uint8_t* const block_end,
                                                           std::uint64_t block_offset, State& state, EventCD*& cd_out,
                                                           std::vector<EventExtTrigger>& triggers) {
    const std::uint8_t* const block_begin = p;
    EventCD* cd = cd_out;
    std::int64_t base = state.base;
    std::int64_t time = state.time;
    std::uint32_t y = state.y;
    std::uint32_t x_base = state.x_base;
    std::uint32_t polarity = state.polarity;
    std::uint64_t lanes = 0;  // counts of the common word types, and of suspect words (see kLaneBits)
    auto& by_type = counts_.by_type;
    for (; p < block_end; p += kWordBytes) {
        const std::uint32_t w = load_le<std::uint16_t>(p);
        const std::uint32_t type = w >> kTypeShift;
        if ((kCommonTypes >> type) & 1u) {
            // EVT_ADDR_Y, EVT_ADDR_X, VECT_BASE_X and EVT_TIME_LOW are nine words in ten of real data. They update
            // the state through the masks of their table entry, without a branch on the type: a switch mispredicts
            // on most words, and that was a third of the decoding time.
            const CommonWord& op = common_[type];
            const std::uint32_t payload = w & kCoordMask;
            const std::uint32_t bit11 = (w >> kPolarityShift) & 1u;
            std::uint32_t emit_bytes = op.emit_bytes;
            if constexpr (kChecked) {
                if (y == kEmRow) emit_bytes = 0;
                if (emit_bytes != 0 && (payload >= limits_.width || y >= limits_.height)) {
                    fail_outside(block_offset + static_cast<std::uint64_t>(p - block_begin), payload, y);
                    break;
                }
            } else {
                lanes += (op.last_valid - payload) >> 31;  // 1 if the payload is beyond the sensor (it wraps)
            }
            // Written always (there is room), kept only for an event.
            *cd = EventCD{static_cast<std::uint16_t>(payload), static_cast<std::uint16_t>(y),
                          static_cast<std::int16_t>(bit11), time};
            cd = reinterpret_cast<EventCD*>(reinterpret_cast<char*>(cd) + emit_bytes);
            y = (y & ~op.row) | (payload & op.row);
            x_base = (x_base & ~op.base) | (payload & op.base);
            polarity = (polarity & ~op.base) | (bit11 & op.base);
            time = (time & ~op.time_low) | ((base + (w & kTimeMask)) & op.time_low);
            lanes += op.count_lane;
            continue;
        }
        if constexpr (kChecked) {
            const std::uint32_t valid = w & (type == kVect12 ? 0xFFFu : type == kVect8 ? 0xFFu : 0u);
            if (valid != 0 && y != kEmRow) {
                const std::uint32_t x_last = x_base + 31u - static_cast<std::uint32_t>(std::countl_zero(valid));
                if (x_last >= limits_.width || y >= limits_.height) {
                    fail_outside(block_offset + static_cast<std::uint64_t>(p - block_begin), x_last, y);
                    break;
                }
            }
        }
        ++by_type[type];
        switch (type) {
            case kEmAddrY:
                // Exposure-measurement events follow, which are not decoded. Rare: left to the checked pass, which
                // knows the sentinel row.
                y = kEmRow;
                if constexpr (!kChecked) lanes += 1;
                break;
            case kVect12:
            case kVect8: {
                // Each vector word stands on its own: no fixed VECT_12, VECT_12, VECT_8 grouping is assumed.
                const bool twelve = type == kVect12;
                const std::uint32_t valid = w & (twelve ? 0xFFFu : 0xFFu);
                if (valid != 0 && (!kChecked || y != kEmRow)) {
                    if constexpr (!kChecked) {
                        const std::uint32_t x_last = x_base + 31u - static_cast<std::uint32_t>(std::countl_zero(valid));
                        lanes += std::uint64_t{x_last >= limits_.width};
                    }
                    // Every slot written, one kept per valid bit: no branch on the bits.
                    const EventCD slot{static_cast<std::uint16_t>(x_base), static_cast<std::uint16_t>(y),
                                       static_cast<std::int16_t>(polarity), time};
                    if (twelve) {
                        cd = emit_vector<12>(cd, slot, valid);
                    } else {
                        cd = emit_vector<8>(cd, slot, valid);
                    }
                }
                x_base = std::min(x_base + (twelve ? 12u : 8u), kVectorBaseCeiling);
                break;
            }
            case kTimeHigh:
                base = next_time_base<kTimeHighBits, kTimeLowBits>(base, std::int64_t{w & kTimeMask});
                time = base;
                break;
            case kExtTrigger:
                triggers.push_back(EventExtTrigger{static_cast<std::int16_t>(w & 1), time,
                                                   static_cast<std::int16_t>((w >> kTriggerIdShift) & kTriggerIdMask)});
                break;
            default:  // CONTINUED, OTHERS, IMU and unknown types (such as 0x9999 padding)
                break;
        }
    }
    flush_common_counts(lanes);
    state = State{base, time, y, x_base, polarity};
    cd_out = cd;
    return {p, (lanes & kLaneMask) == 0};
}

void Decoder::flush_common_counts(std::uint64_t lanes) {
    counts_.by_type[kAddrY] += (lanes >> kLaneBits) & kLaneMask;
    counts_.by_type[kAddrX] += (lanes >> (2 * kLaneBits)) & kLaneMask;
    counts_.by_type[kVectBaseX] += (lanes >> (3 * kLaneBits)) & kLaneMask;
    counts_.by_type[kTimeLow] += (lanes >> (4 * kLaneBits)) & kLaneMask;
}

void Encoder::set_time(std::int64_t t, std::vector<std::uint8_t>& out) {
    bool new_high = counter_.advance(
        t, "EVT3", [&out](std::int64_t field) { append_word(out, word(kTimeHigh, static_cast<unsigned>(field))); });
    if (restart_ && !new_high) {
        append_word(out, word(kTimeHigh, static_cast<unsigned>((t >> kTimeLowBits) & kTimeMask)));
        new_high = true;
    }
    restart_ = false;
    if (new_high) time_ = t >> kTimeLowBits << kTimeLowBits;  // a TIME_HIGH resets the low bits to zero
    if (time_ != t) {
        append_word(out, word(kTimeLow, static_cast<unsigned>(t & kTimeMask)));
        time_ = t;
    }
}

void Encoder::encode_run(const EventCD* first, const EventCD* last, std::vector<std::uint8_t>& out) {
    const EventCD* e = first;
    while (e < last) {
        const unsigned x0 = e->x;
        const auto p = static_cast<unsigned>(e->p);
        const EventCD* window_end = e;
        while (window_end < last && window_end->x < x0 + 12) ++window_end;
        if (window_end - e <= 2) {  // a vector costs a VECT_BASE_X and a VECT word: no gain for one or two events
            append_word(out, word(kAddrX, (p << kPolarityShift) | x0));
            ++e;
            continue;
        }
        append_word(out, word(kVectBaseX, (p << kPolarityShift) | x0));
        unsigned base = x0;
        while (e < last && e->x < base + 12) {
            unsigned valid = 0;
            for (; e < last && e->x < base + 12; ++e) valid |= 1u << (e->x - base);
            if (valid < 0x100) {  // nothing in the last 4 columns: the shorter vector keeps the next window wider
                append_word(out, word(kVect8, valid));
                base += 8;
            } else {
                append_word(out, word(kVect12, valid));
                base += 12;
            }
        }
    }
}

void Encoder::encode(std::span<const EventCD> cd, std::span<const EventExtTrigger> triggers,
                     std::vector<std::uint8_t>& out) {
    // Room for the worst case, growing geometrically: a caller that appends in many small calls (a packet's pieces)
    // must not reallocate on each.
    const std::size_t needed = out.size() + (cd.size() + triggers.size()) * 3 + 64;
    if (needed > out.capacity()) out.reserve(std::max(needed, 2 * out.capacity()));
    merge_by_time(
        cd, triggers,
        [&](const EventExtTrigger& e) {
            check_evt_trigger(e, kTriggerIdMask, "EVT3");
            set_time(e.t, out);
            append_word(
                out, word(kExtTrigger, (static_cast<unsigned>(e.id) << kTriggerIdShift) | static_cast<unsigned>(e.p)));
        },
        [&](std::size_t i) {
            // A run: same microsecond, row and polarity, x strictly rising. Triggers of this microsecond went first.
            const EventCD& head = cd[i];
            check_evt_cd(head, "EVT3");
            std::size_t k = i + 1;
            while (k < cd.size() && cd[k].t == head.t && cd[k].y == head.y && cd[k].p == head.p &&
                   cd[k].x > cd[k - 1].x) {
                check_evt_cd(cd[k], "EVT3");
                ++k;
            }
            set_time(head.t, out);
            if (y_ != head.y) {
                append_word(out, word(kAddrY, head.y));
                y_ = head.y;
            }
            encode_run(cd.data() + i, cd.data() + k, out);
            return k;
        });
}

}  // namespace ergbd::raw::evt3
