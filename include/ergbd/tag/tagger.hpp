#pragma once
// The tagger: every CD event gets the pattern that caused it, and from that its depth and 3D point (depth patterns)
// or a colour channel (colour patterns), per event, as the paper's algorithm 1.
//
// The pattern that caused an event is the one on at t - latency + exposure / 2: the window of each pattern is
// centred on where its events arrive (tag/latency.hpp).

#include <array>
#include <cstdint>
#include <deque>
#include <memory>
#include <span>
#include <vector>

#include "ergbd/depth/lookups.hpp"
#include "ergbd/io/events.hpp"
#include "ergbd/pattern/sequence.hpp"
#include "ergbd/tag/outcome.hpp"
#include "ergbd/tag/tagged_event.hpp"
#include "ergbd/trigger/sequencer.hpp"

namespace ergbd::tag {

/// Colour channel of a pattern's LED: 0 red, 1 green, 2 blue; -1 white or off.
int channel_of(pattern::Led led);

struct TaggerOptions {
    double latency_us = 200;
    /// Events of a dot pattern arriving faster than this (over the last 1,000 events) are a colour flash's backlog
    /// draining from a saturated bus (a Gen3 reads 50 a microsecond), not the pattern's light: no depth. A line or
    /// dot pattern gives a tenth of it. Ten times faster is no bus reading out but pixels answering at once (a
    /// sensor with no bus limit).
    double backlog_ev_per_us = 40;
    /// Each depth event's 3D point (X, Y, Z). False: its depth Z alone (what its outcome needs: the range), X and Y
    /// 0, for a reader that makes frames only (the frames triangulate each pixel's refined x themselves).
    bool points = true;
};

class Tagger {
public:
    /// `tables`: the sequences the sequencer resolves slots of (PatternSlot::sequence indexes them), with their
    /// depth tables, shared with whoever else reads them.
    Tagger(std::shared_ptr<depth::Lookups> tables, TaggerOptions options = {});

    /// Tags `events` (in time order) with the slots given so far, appending one record to `out` per event except
    /// those of a dropped slot (PatternSlot::dropped: counted only); every event's t - offset must lie before the
    /// last slot's end or before Sequencer::resolved_until() (the caller's duty).
    void tag(std::span<const EventCD> events, std::vector<TaggedEvent>& out);
    /// The patterns, as the sequencer resolves them, in time order.
    void add_slot(const trigger::PatternSlot& slot) { slots_.push_back(slot); }

    void set_latency(double latency_us);
    [[nodiscard]] double latency_us() const { return options_.latency_us; }
    /// Events shift back by this before their pattern is looked up.
    [[nodiscard]] timestamp_us offset_us() const { return offset_; }
    [[nodiscard]] const OutcomeCounts& outcomes() const { return outcomes_; }

private:
    std::shared_ptr<depth::Lookups> tables_;
    TaggerOptions options_;
    timestamp_us offset_ = 0;
    std::vector<std::vector<timestamp_us>> guard_;  // per sequence and pattern: the late part not tagged with depth
    std::deque<trigger::PatternSlot> slots_;
    OutcomeCounts outcomes_{};
    static constexpr std::size_t kBurst = 1000;
    std::array<timestamp_us, kBurst> recent_{};  // the last kBurst events' times, a ring (kept across calls)
    std::uint64_t seen_ = 0;
};

}  // namespace ergbd::tag
