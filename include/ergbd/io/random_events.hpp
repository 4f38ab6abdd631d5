#pragma once
// A seeded generator of plausible event streams, for round-trip tests, fuzz seeds and decoding benchmarks. The same
// seed gives the same events on every machine.

#include <cstdint>
#include <random>

#include "ergbd/io/events.hpp"

namespace ergbd {

struct RandomEventsOptions {
    Geometry geometry{640, 480};
    std::uint64_t seed = 1;
    timestamp_us start_t = 0;
    /// Mean time between groups of events, in microseconds (a group shares one timestamp).
    double mean_gap_us = 0.5;
    /// Share of groups that are runs along a row (what EVT3 vectorises), the rest single events.
    double run_fraction = 0.3;
    /// Trigger pulses: period and width in microseconds; no triggers if the period is 0.
    timestamp_us trigger_period_us = 0;
    timestamp_us trigger_width_us = 235;
    std::int16_t trigger_id = 0;
};

class RandomEvents {
public:
    explicit RandomEvents(RandomEventsOptions options);

    /// Clears `batch` and fills it with `cd_count` CD events (time non-decreasing) and the trigger edges that fall
    /// in their span.
    void next(EventBatch& batch, std::size_t cd_count);

private:
    std::uint64_t below(std::uint64_t n) { return rng_() % n; }
    double uniform() { return static_cast<double>(rng_() >> 11) * 0x1.0p-53; }

    RandomEventsOptions options_;
    std::mt19937_64 rng_;
    timestamp_us t_;
    timestamp_us next_trigger_;
    bool trigger_high_ = false;
};

/// A whole generated recording in memory.
EventBatch random_events(const RandomEventsOptions& options, std::size_t cd_count);

}  // namespace ergbd
