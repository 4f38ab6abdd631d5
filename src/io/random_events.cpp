#include "ergbd/io/random_events.hpp"

#include <algorithm>
#include <cmath>

namespace ergbd {

RandomEvents::RandomEvents(RandomEventsOptions options)
    : options_(options), rng_(options.seed), t_(options.start_t), next_trigger_(options.start_t) {}

void RandomEvents::next(EventBatch& batch, std::size_t cd_count) {
    batch.clear();
    batch.cd.reserve(cd_count);
    const auto width = static_cast<std::uint64_t>(options_.geometry.width);
    const auto height = static_cast<std::uint64_t>(options_.geometry.height);
    while (batch.cd.size() < cd_count) {
        // Exponential gaps between groups, rounded to whole microseconds (so many groups share a timestamp).
        t_ += static_cast<timestamp_us>(-std::log(1.0 - uniform()) * options_.mean_gap_us);
        if (options_.trigger_period_us > 0) {
            while (next_trigger_ <= t_) {
                batch.triggers.push_back(
                    {static_cast<std::int16_t>(trigger_high_ ? 0 : 1), next_trigger_, options_.trigger_id});
                next_trigger_ +=
                    trigger_high_ ? options_.trigger_period_us - options_.trigger_width_us : options_.trigger_width_us;
                trigger_high_ = !trigger_high_;
            }
        }
        const auto y = static_cast<std::uint16_t>(below(height));
        const auto p = static_cast<std::int16_t>(below(2));
        if (uniform() < options_.run_fraction) {
            // A run along the row: rising x with small gaps, as a moving edge gives.
            std::uint64_t x = below(width);
            const std::uint64_t length = 1 + below(24);
            for (std::uint64_t i = 0; i < length && x < width && batch.cd.size() < cd_count; ++i) {
                batch.cd.push_back({static_cast<std::uint16_t>(x), y, p, t_});
                x += 1 + below(3);
            }
        } else {
            batch.cd.push_back({static_cast<std::uint16_t>(below(width)), y, p, t_});
        }
    }
}

EventBatch random_events(const RandomEventsOptions& options, std::size_t cd_count) {
    RandomEvents generator(options);
    EventBatch batch;
    generator.next(batch, cd_count);
    return batch;
}

}  // namespace ergbd
