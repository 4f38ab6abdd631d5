#pragma once
// What the EVT 2.0 and 3.0 encoders share besides TimeHighCounter: appending words, merging CD events and trigger
// edges by time, and refusing events the format cannot carry. Internal to the library.

#include <cstdint>
#include <cstring>
#include <span>
#include <stdexcept>
#include <string_view>
#include <vector>

#include <fmt/format.h>

#include "ergbd/io/events.hpp"
#include "ergbd/io/raw/detail/time_high_counter.hpp"

namespace ergbd::raw {

template <class Word>
inline void append_word(std::vector<std::uint8_t>& out, Word w) {
    const std::size_t n = out.size();
    out.resize(n + sizeof w);
    std::memcpy(out.data() + n, &w, sizeof w);
}

/// Walks CD events and trigger edges in time order (a trigger before CD events of its microsecond): on_trigger(e)
/// for each trigger, on_cd(i) for CD event i, which returns the index of the next CD event it has not consumed.
template <class OnTrigger, class OnCd>
void merge_by_time(std::span<const EventCD> cd, std::span<const EventExtTrigger> triggers, OnTrigger on_trigger,
                   OnCd on_cd) {
    std::size_t i = 0;
    std::size_t j = 0;
    while (i < cd.size() || j < triggers.size()) {
        if (j < triggers.size() && (i == cd.size() || triggers[j].t <= cd[i].t)) {
            on_trigger(triggers[j++]);
        } else {
            i = on_cd(i);
        }
    }
}

/// Refuses a CD event that an EVT format cannot carry: 11-bit coordinates, polarity 0 or 1, time >= 0.
inline void check_evt_cd(const EventCD& e, std::string_view format) {
    if (e.t < 0 || (e.p != 0 && e.p != 1) || e.x > 2047 || e.y > 2047) {
        throw std::invalid_argument(fmt::format(
            "{} cannot carry CD event (x={}, y={}, p={}, t={}): expected x and y below 2048, p 0 or 1, t >= 0", format,
            e.x, e.y, e.p, e.t));
    }
}

/// Refuses a trigger edge that an EVT format cannot carry: polarity 0 or 1, channel up to max_id, time >= 0.
inline void check_evt_trigger(const EventExtTrigger& e, int max_id, std::string_view format) {
    if (e.t < 0 || (e.p != 0 && e.p != 1) || e.id < 0 || e.id > max_id) {
        throw std::invalid_argument(
            fmt::format("{} cannot carry trigger (p={}, id={}, t={}): expected p 0 or 1, id 0-{}, t >= 0", format, e.p,
                        e.id, e.t, max_id));
    }
}

}  // namespace ergbd::raw
