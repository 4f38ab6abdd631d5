#include "ergbd/io/recording_stats.hpp"

#include <algorithm>

namespace ergbd {

std::uint64_t DurationHistogram::total() const {
    std::uint64_t n = 0;
    for (const auto& [value, count] : counts) n += count;
    return n;
}

timestamp_us DurationHistogram::median() const {
    const std::uint64_t half = (total() + 1) / 2;
    std::uint64_t seen = 0;
    for (const auto& [value, count] : counts) {
        seen += count;
        if (seen >= half) return value;
    }
    return 0;
}

std::uint64_t RecordingStats::trigger_events() const {
    std::uint64_t n = 0;
    for (const auto& [id, c] : triggers) n += c.rising + c.falling;
    return n;
}

double RecordingStats::mean_rate() const {
    const timestamp_us d = duration();
    return d > 0 ? static_cast<double>(cd_events()) * 1e6 / static_cast<double>(d) : 0.0;
}

void RecordingStats::add(const EventBatch& batch) {
    for (const EventCD& e : batch.cd) {
        (e.p != 0 ? cd_on : cd_off) += 1;
        if (last_cd_t_ && e.t < *last_cd_t_) {
            ++cd_backsteps;
            cd_largest_backstep = std::max(cd_largest_backstep, *last_cd_t_ - e.t);
        }
        last_cd_t_ = e.t;
        first_t = std::min(first_t, e.t);
        last_t = std::max(last_t, e.t);
        // An event that steps back into an earlier bin counts in the current one.
        const timestamp_us bin = e.t >= 0 ? e.t / 100 : (e.t - 99) / 100;
        if (bin > bin_) {
            // Empty the bins that slide out of the window (all of them after a gap of 1 ms or more).
            const timestamp_us steps = bin_ == std::numeric_limits<timestamp_us>::min() ? kBins : bin - bin_;
            for (timestamp_us b = 1; b <= std::min<timestamp_us>(steps, kBins); ++b) {
                auto& slot = bins_[static_cast<std::size_t>(((bin_ + b) % kBins + kBins) % kBins)];
                window_count_ -= slot;
                slot = 0;
            }
            bin_ = bin;
        }
        ++bins_[static_cast<std::size_t>((bin_ % kBins + kBins) % kBins)];
        peak_events_per_ms = std::max(peak_events_per_ms, ++window_count_);
    }
    for (const EventExtTrigger& e : batch.triggers) {
        if (last_trigger_t_ && e.t < *last_trigger_t_) ++trigger_backsteps;
        last_trigger_t_ = e.t;
        first_t = std::min(first_t, e.t);
        last_t = std::max(last_t, e.t);
        TriggerChannelStats& c = triggers[e.id];
        if (e.p != 0) {
            ++c.rising;
            if (c.last_rise) c.periods.add(e.t - *c.last_rise);
            c.last_rise = e.t;
            c.high = true;
        } else {
            ++c.falling;
            if (c.high && c.last_rise) c.widths.add(e.t - *c.last_rise);
            c.high = false;
        }
    }
}

}  // namespace ergbd
