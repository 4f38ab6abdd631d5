#pragma once
// Statistics of an event stream, gathered batch by batch: what `ergbd info` reports.

#include <array>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <vector>

#include "ergbd/io/events.hpp"

namespace ergbd {

/// A distribution of durations in microseconds, kept as value -> count (trigger widths take few distinct values).
struct DurationHistogram {
    std::map<timestamp_us, std::uint64_t> counts;

    void add(timestamp_us d) { ++counts[d]; }
    [[nodiscard]] std::uint64_t total() const;
    // min(), max() and median() need at least one value (see empty()).
    [[nodiscard]] timestamp_us min() const { return counts.begin()->first; }
    [[nodiscard]] timestamp_us max() const { return counts.rbegin()->first; }
    /// The lower median.
    [[nodiscard]] timestamp_us median() const;
    [[nodiscard]] bool empty() const { return counts.empty(); }
};

struct TriggerChannelStats {
    std::uint64_t rising = 0;
    std::uint64_t falling = 0;
    DurationHistogram widths;   ///< rising edge to the next falling edge: how long each pulse stays high
    DurationHistogram periods;  ///< rising edge to the next rising edge
    std::optional<timestamp_us> last_rise;
    bool high = false;
};

class RecordingStats {
public:
    void add(const EventBatch& batch);

    std::uint64_t cd_on = 0;
    std::uint64_t cd_off = 0;
    timestamp_us first_t = std::numeric_limits<timestamp_us>::max();  ///< earliest event of any kind
    timestamp_us last_t = std::numeric_limits<timestamp_us>::min();   ///< latest event of any kind
    std::uint64_t cd_backsteps = 0;        ///< CD events earlier than the CD event before them
    timestamp_us cd_largest_backstep = 0;  ///< in microseconds
    std::uint64_t trigger_backsteps = 0;
    std::uint64_t peak_events_per_ms = 0;         ///< most CD events in any 1 ms window (sliding in 100 us steps)
    std::map<int, TriggerChannelStats> triggers;  ///< by channel id

    [[nodiscard]] std::uint64_t cd_events() const { return cd_on + cd_off; }
    [[nodiscard]] std::uint64_t trigger_events() const;
    [[nodiscard]] bool any_events() const { return first_t <= last_t; }
    [[nodiscard]] timestamp_us duration() const { return any_events() ? last_t - first_t : 0; }
    /// CD events per second over the recording's duration.
    [[nodiscard]] double mean_rate() const;

private:
    std::optional<timestamp_us> last_cd_t_;
    std::optional<timestamp_us> last_trigger_t_;
    // CD events per 100 us bin, for the last ten bins: their sum is the count over a sliding 1 ms window.
    static constexpr int kBins = 10;
    std::array<std::uint64_t, kBins> bins_{};
    timestamp_us bin_ = std::numeric_limits<timestamp_us>::min();
    std::uint64_t window_count_ = 0;
};

}  // namespace ergbd
