#pragma once
// The pixel latency: how long after a pattern's start its events arrive. Pixels answer ~200 us after the light
// changes, close to one pattern's 235 us, so the tagger must know it to the microsecond; it comes from the data
// alone, with no prior.
//
// Two measurements. The phase: where ON events fall within the repeating pattern period (a circular mean over the
// depth patterns, which all arrive in step whichever of them caused an event). The whole number of periods: where
// the sequence's onsets are, found from the rises of the ON-event rate (the flash of light a solid colour pattern
// turns on after a line, the first line after the blank ID). A saturated bus smears what follows an onset, never
// the onset itself. A stimulus that repeats every scan cannot tell a latency from the same plus a scan: the
// estimate is the one below the scan's duration (the same tags; frames a scan apart).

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
    std::uint64_t events = 0;  ///< ON events the phase came from
    bool estimated = false;    ///< false: too few events
};

/// The longest latency the estimate considers (a camera whose pixels answer later than this is far from any
/// event camera's datasheet), unless a scan is shorter.
inline constexpr double kMaxLatencyUs = 1500;

/// What the tagger uses when the data cannot tell (too few events) and the user gave none: a Gen3's typical
/// latency. Reports say so.
inline constexpr double kTypicalLatencyUs = 200;

/// Estimates the latency from the ON events (in time order) during `slots` (the sequencer's, in time order).
LatencyEstimate estimate_latency(std::span<const EventCD> events, std::span<const trigger::PatternSlot> slots,
                                 const std::vector<pattern::Sequence>& sequences);

/// The period of the sequence's depth patterns (exposure and dark gap), which the latency's phase is measured in.
int depth_period_us(const pattern::Sequence& sequence);
/// The shortest of the candidates' depth periods: how early an event may come for its pattern, whichever runs.
int shortest_depth_period_us(const std::vector<pattern::Sequence>& sequences);

/// The share of the DMD a pattern lights that the pattern before it (the last one, for the first) left dark: how
/// much new light its onset brings, from the pattern's description alone.
double newly_lit_share(const pattern::Sequence& sequence, int pattern);

}  // namespace ergbd::tag
