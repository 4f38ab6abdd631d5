#pragma once
// The tagger: every CD event gets the pattern that caused it, and from that its depth and 3D point (depth patterns)
// or a colour channel (colour patterns), per event, as the paper's algorithm 1.
//
// Pixels answer ~200 us after the light changes, close to one pattern's 235 us, so the pattern that caused an event
// is the one on at t - latency + exposure / 2: the window of each pattern is centred on where its events arrive.
// estimate_latency() finds that delay from the data.

#include <array>
#include <cstdint>
#include <deque>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "ergbd/decode/sequencer.hpp"
#include "ergbd/depth/lookup.hpp"
#include "ergbd/io/events.hpp"
#include "ergbd/pattern/sequence.hpp"
#include "ergbd/rig/rig.hpp"

namespace ergbd::tag {

/// Why an event has no depth (or no colour).
enum class Reason : std::uint8_t {
    Depth = 0,     ///< tagged with depth
    Colour,        ///< tagged with a colour channel
    NoPattern,     ///< no known pattern at its time (before the first ID, between scans, sync lost)
    Blank,         ///< during the ID pattern (or another blank one)
    Off,           ///< an OFF event of a depth pattern (depth comes from ON events)
    NoProjection,  ///< the line or dot does not reach this pixel's epipolar line
    OutOfRange,    ///< the depth is outside the range (or behind the rig)
    AmbiguousDot,  ///< several dots of the pattern fit within the range
    NearFlash,     ///< in the late half of a depth pattern followed by a colour one, whose early events it would take
    Backlog,       ///< read out in a burst at the bus's limit during a dot pattern: a colour flash's backlog, late
};
inline constexpr int kReasons = 10;
std::string_view reason_name(Reason r);

/// Colour channel of a pattern's LED: 0 red, 1 green, 2 blue; -1 white or off.
int channel_of(pattern::Led led);

struct TaggedEvent {
    timestamp_us t = 0;
    std::uint16_t x = 0, y = 0;
    std::int16_t p = 0;
    std::int16_t pattern = -1;      ///< index into the sequence's patterns, -1 none
    std::int16_t depth_index = -1;  ///< line or dot set, -1 none
    std::int8_t sequence = -1;      ///< index into the candidates
    std::int8_t channel = -1;       ///< 0 red, 1 green, 2 blue (colour patterns, and mode 4's coloured lines)
    Reason reason = Reason::NoPattern;
    std::int32_t scan = -1;
    float since_onset = 0;      ///< us from its pattern's start to the event
    float X = 0, Y = 0, Z = 0;  ///< camera frame, mm (depth events)
};

struct LatencyEstimate {
    double latency_us = 0;     ///< from a pattern's start to where its events arrive on average
    double spread_us = 0;      ///< circular standard deviation
    std::uint64_t events = 0;  ///< ON events of depth patterns it came from
    bool estimated = false;    ///< false: too few events, the prior was kept
};

/// Estimates the latency from ON events of depth patterns: their phase within the pattern period (circular mean),
/// and which whole number of periods to add from where the blank ID pattern is quietest (an ID gets ON events only
/// from its neighbours when the offset is wrong). `slots` must cover `events`.
LatencyEstimate estimate_latency(std::span<const EventCD> events, std::span<const decode::PatternSlot> slots,
                                 const std::vector<pattern::Sequence>& sequences, double prior_us);

struct TaggerOptions {
    depth::DepthRange range;
    double latency_us = 200;
    /// Events of a dot pattern arriving faster than this (over the last 1,000 events) are a colour flash's backlog
    /// draining from a saturated bus (a Gen3 reads 50 a microsecond), not the pattern's light: no depth. A line or
    /// dot pattern gives a tenth of it.
    double backlog_ev_per_us = 40;
};

class Tagger {
public:
    Tagger(const rig::Rig& rig, std::vector<pattern::Sequence> sequences, TaggerOptions options);

    /// Tags `events` (in time order) with the slots given so far; every event's t - offset must lie before the
    /// last slot's end or before Sequencer::resolved_until() (the caller's duty).
    void tag(std::span<const EventCD> events, std::vector<TaggedEvent>& out);
    /// The patterns, as the sequencer resolves them, in time order.
    void add_slot(const decode::PatternSlot& slot) { slots_.push_back(slot); }

    void set_latency(double latency_us);
    [[nodiscard]] double latency_us() const { return options_.latency_us; }
    /// Events shift back by this before their pattern is looked up.
    [[nodiscard]] timestamp_us offset_us() const { return offset_; }
    [[nodiscard]] const std::vector<pattern::Sequence>& sequences() const { return sequences_; }
    /// The sequence's tables, built when first asked for.
    [[nodiscard]] const depth::DepthLookup& lookup(int sequence);
    /// How long building the tables took so far (seconds).
    [[nodiscard]] double table_seconds() const { return table_seconds_; }
    [[nodiscard]] const std::array<std::uint64_t, kReasons>& reasons() const { return reasons_; }
    [[nodiscard]] const rig::Rig& rig() const { return rig_; }

private:
    rig::Rig rig_;
    std::vector<pattern::Sequence> sequences_;
    TaggerOptions options_;
    timestamp_us offset_ = 0;
    std::vector<std::unique_ptr<depth::DepthLookup>> lookups_;
    double table_seconds_ = 0;
    std::vector<std::vector<timestamp_us>> guard_;  // per sequence and pattern: the late part not tagged with depth
    std::deque<decode::PatternSlot> slots_;
    std::array<std::uint64_t, kReasons> reasons_{};
    static constexpr std::size_t kBurst = 1000;
    std::array<timestamp_us, kBurst> recent_{};  // the last kBurst events' times, a ring (kept across calls)
    std::uint64_t seen_ = 0;
};

}  // namespace ergbd::tag
