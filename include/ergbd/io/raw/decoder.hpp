#pragma once
// What the EVT decoders share: where they write events, what they count, and how they report a problem.
//
// A decoder is a state machine over words. It takes any number of whole words at a time, keeps its state (time
// base, current row, vector base) between calls, and stops early when the caller's CD buffer is full, so that a
// reader's memory is bounded by its batch, not by the file.

#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include "ergbd/io/events.hpp"

namespace ergbd::raw {

/// The caller's output: room for `cd_capacity` CD events at `cd`, and a vector for trigger edges.
struct DecodeTarget {
    EventCD* cd = nullptr;
    std::size_t cd_capacity = 0;
    std::size_t cd_count = 0;
    std::vector<EventExtTrigger>* triggers = nullptr;
};

/// A word the decoder refused, and why. The offset counts bytes from the first byte the decoder was given.
struct DecodeProblem {
    std::uint64_t byte_offset = 0;
    std::string message;
};

/// Words seen, by the 4-bit type every EVT format keeps in its top bits.
struct WordCounts {
    std::array<std::uint64_t, 16> by_type{};
    std::uint64_t before_time_base = 0;  ///< skipped because no TIME_HIGH had set the time base yet
    std::uint64_t time_high_loops = 0;   ///< times the TIME_HIGH counter wrapped around
};

/// The names of a format's word types, indexed by type; nullptr for types the format does not define.
using WordTypeNames = std::array<const char*, 16>;

/// Columns the EVT formats can address (11-bit coordinates), used as the limit when the geometry is unknown.
inline constexpr int kMaxEvtCoordinate = 2048;

/// The limits events are checked against: the sensor geometry, or the format's range if it is unknown.
struct CoordinateLimits {
    unsigned width;
    unsigned height;
    explicit CoordinateLimits(Geometry g)
        : width(g.known() ? static_cast<unsigned>(g.width) : kMaxEvtCoordinate),
          height(g.known() ? static_cast<unsigned>(g.height) : kMaxEvtCoordinate) {}
};

/// Shared by every decoder: where it stands in the stream, its counts, and the problem that stopped it.
class DecoderBase {
public:
    [[nodiscard]] const std::optional<DecodeProblem>& problem() const { return problem_; }
    [[nodiscard]] const WordCounts& counts() const { return counts_; }
    /// Bytes consumed so far: the offset of the next word, from the first byte ever given.
    [[nodiscard]] std::uint64_t bytes_consumed() const { return consumed_; }
    /// Forgets the problem and steps over the word it refused (`word_bytes` long), so that decoding goes on with the
    /// next word, in the state the words before left.
    void skip_refused_word(std::size_t word_bytes) {
        problem_.reset();
        consumed_ += word_bytes;
    }

protected:
    explicit DecoderBase(Geometry geometry) : limits_(geometry), geometry_(geometry) {}
    void fail_outside(std::uint64_t offset, unsigned x, unsigned y);

    /// Skips (and counts) the words before the first TIME_HIGH, which have no time base, as OpenEB does; sets the
    /// time base from that TIME_HIGH. `type_of(word)` is the word's type, `base_of(word)` a TIME_HIGH's time base.
    template <std::size_t kWordBytes, class Load, class TypeOf, class BaseOf>
    const std::uint8_t* skip_to_time_base(const std::uint8_t* p, const std::uint8_t* end, unsigned time_high_type,
                                          Load load, TypeOf type_of, BaseOf base_of) {
        for (; !have_time_base_ && p < end; p += kWordBytes) {
            const auto w = load(p);
            const unsigned type = type_of(w);
            ++counts_.by_type[type];
            if (type == time_high_type) {
                time_base_ = base_of(w);
                have_time_base_ = true;
            } else {
                ++counts_.before_time_base;
            }
        }
        return p;
    }

    /// The time base after a TIME_HIGH word carrying `field` (kHighBits wide, above kLowBits of low time). A fall of
    /// at least the counter's range less 10 steps is the counter wrapping (OpenEB's rule); a smaller fall is time
    /// stepping back, and events keep the earlier time.
    template <unsigned kHighBits, unsigned kLowBits>
    std::int64_t next_time_base(std::int64_t base, std::int64_t field) {
        constexpr std::int64_t kLoop = std::int64_t{1} << (kHighBits + kLowBits);
        constexpr std::int64_t kThreshold = ((std::int64_t{1} << kHighBits) - 1 - 10) << kLowBits;
        std::int64_t next = (base & ~(kLoop - 1)) + (field << kLowBits);
        if (next < base && base - next >= kThreshold) {
            next += kLoop;
            ++counts_.time_high_loops;
        }
        return next;
    }

    CoordinateLimits limits_;
    Geometry geometry_;
    WordCounts counts_;
    std::optional<DecodeProblem> problem_;
    std::uint64_t consumed_ = 0;
    bool have_time_base_ = false;
    std::int64_t time_base_ = 0;  ///< wraps * loop + (time_high << low bits)
};

static_assert(std::endian::native == std::endian::little, "the EVT decoders assume a little-endian host");

/// Loads little-endian words from unaligned bytes (a plain load on x86 and ARM).
template <class T>
inline T load_le(const std::uint8_t* p) {
    T v;
    std::memcpy(&v, p, sizeof v);
    return v;
}

}  // namespace ergbd::raw
