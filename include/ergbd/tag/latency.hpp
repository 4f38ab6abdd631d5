#pragma once
// The pixel latency: how long after a pattern's start its events arrive. Pixels answer ~200 us after the light
// changes, close to one pattern's 235 us, so the tagger must know it to the microsecond; it comes from the data.

#include <cstdint>
#include <span>
#include <vector>

#include "ergbd/io/events.hpp"
#include "ergbd/pattern/sequence.hpp"
#include "ergbd/trigger/sequencer.hpp"

namespace ergbd::tag {

struct LatencyEstimate {
    double latency_us = 0;     ///< from a pattern's start to where its events arrive on average
    double spread_us = 0;      ///< circular standard deviation
    std::uint64_t events = 0;  ///< ON events of depth patterns it came from
    bool estimated = false;    ///< false: too few events, the prior was kept
};

/// Estimates the latency from ON events of depth patterns: their phase within the pattern period (circular mean),
/// and which whole number of periods to add from the prior (it must be within half a period of the truth).
/// `slots` must cover `events`.
LatencyEstimate estimate_latency(std::span<const EventCD> events, std::span<const trigger::PatternSlot> slots,
                                 const std::vector<pattern::Sequence>& sequences, double prior_us);

/// The period of the sequence's depth patterns (exposure and dark gap), which the latency's phase is measured in.
int depth_period_us(const pattern::Sequence& sequence);

}  // namespace ergbd::tag
