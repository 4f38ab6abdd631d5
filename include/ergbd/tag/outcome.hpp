#pragma once
// What became of an event: a depth, a colour channel, or why neither.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace ergbd::tag {

enum class Outcome : std::uint8_t {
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
    DroppedScan,   ///< in a scan the live runtime dropped to keep up (not tagged)
};

/// Each outcome's name for reports, in the enum's order: the number of outcomes is this table's size.
inline constexpr std::array<std::string_view, 11> kOutcomeNames{
    "depth",
    "colour",
    "no pattern known at its time",
    "during a blank (ID) pattern",
    "OFF event of a depth pattern",
    "pattern does not reach the pixel's epipolar line",
    "depth outside the range",
    "several dots fit",
    "late in a depth pattern just before a colour one",
    "a colour flash's backlog, read out during a depth pattern",
    "in a scan dropped to keep up",
};
inline constexpr std::size_t kOutcomes = kOutcomeNames.size();
static_assert(static_cast<std::size_t>(Outcome::DroppedScan) + 1 == kOutcomes,
              "a name for every outcome, the last last");

[[nodiscard]] constexpr std::string_view outcome_name(Outcome o) {
    return kOutcomeNames[static_cast<std::size_t>(o)];
}

/// Events per outcome, indexed by the outcome.
using OutcomeCounts = std::array<std::uint64_t, kOutcomes>;

}  // namespace ergbd::tag
