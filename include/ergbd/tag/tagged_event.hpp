#pragma once
// An event with what the tagger found it to be: its pattern, and from it a depth and a 3D point or a colour channel.

#include <cstdint>

#include "ergbd/io/events.hpp"
#include "ergbd/tag/outcome.hpp"

namespace ergbd::tag {

struct TaggedEvent {
    timestamp_us t = 0;
    std::uint16_t x = 0, y = 0;
    std::int16_t p = 0;
    std::int16_t pattern = -1;      ///< index into the sequence's patterns, -1 none
    std::int16_t depth_index = -1;  ///< line or dot set, -1 none
    std::int8_t sequence = -1;      ///< index into the candidates
    std::int8_t channel = -1;       ///< 0 red, 1 green, 2 blue (colour patterns, and mode 4's coloured lines)
    Outcome outcome = Outcome::NoPattern;
    std::int32_t scan = -1;
    float since_onset = 0;      ///< us from its pattern's start to the event
    float X = 0, Y = 0, Z = 0;  ///< camera frame, mm (depth events; X and Y 0 unless the tagger makes points)
};

}  // namespace ergbd::tag
