#include "ergbd/tag/latency.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace ergbd::tag {

int depth_period_us(const pattern::Sequence& seq) {
    for (const auto& p : seq.patterns) {
        if (p.role == pattern::Role::Depth) return p.period_us;
    }
    return seq.patterns.size() > 1 ? seq.patterns[1].period_us : seq.patterns.front().period_us;
}

LatencyEstimate estimate_latency(std::span<const EventCD> events, std::span<const trigger::PatternSlot> slots,
                                 const std::vector<pattern::Sequence>& sequences, double prior_us) {
    LatencyEstimate est;
    est.latency_us = prior_us;
    if (slots.empty() || sequences.empty()) return est;
    const auto role = [&](const trigger::PatternSlot& s) {
        return sequences[static_cast<std::size_t>(s.sequence)].patterns[static_cast<std::size_t>(s.pattern)].role;
    };
    const double period = depth_period_us(sequences[static_cast<std::size_t>(slots.front().sequence)]);
    // Phase: ON events inside the depth part (a slot and the two before it are depth patterns of this period), so
    // that whatever pattern caused them, they arrive at the same phase.
    double sum_c = 0, sum_s = 0;
    std::size_t k = 0;
    for (const EventCD& e : events) {
        while (k + 1 < slots.size() && slots[k + 1].start <= e.t) ++k;
        if (e.p != 1 || k < 2 || e.t >= slots[k].end) continue;
        bool inside = true;
        for (std::size_t j = k - 2; j <= k; ++j) {
            inside = inside && role(slots[j]) == pattern::Role::Depth &&
                     slots[j].end - slots[j].start == static_cast<timestamp_us>(period);
        }
        if (!inside) continue;
        const double phase = 2 * std::numbers::pi * static_cast<double>(e.t - slots[k].start) / period;
        sum_c += std::cos(phase);
        sum_s += std::sin(phase);
        ++est.events;
    }
    if (est.events < 200) {
        // Depth patterns apart (M2L1: ID, D1, ID, D1, ...): an event's delay from the last depth onset before it,
        // where that onset is the only candidate (the next one has not come), and their median.
        std::vector<double> delays;
        std::size_t j = 0, last_depth = slots.size();
        for (const EventCD& e : events) {
            while (j < slots.size() && slots[j].start <= e.t) {
                if (role(slots[j]) == pattern::Role::Depth) last_depth = j;
                ++j;
            }
            if (e.p != 1 || last_depth == slots.size()) continue;
            const timestamp_us delay = e.t - slots[last_depth].start;
            std::size_t next = last_depth + 1;
            while (next < slots.size() && role(slots[next]) != pattern::Role::Depth) ++next;
            if (next < slots.size() && e.t < slots[next].start && delay < 4 * static_cast<timestamp_us>(period)) {
                delays.push_back(static_cast<double>(delay));
            }
        }
        if (delays.size() < 200) return est;
        auto mid = delays.begin() + static_cast<long>(delays.size() / 2);
        std::nth_element(delays.begin(), mid, delays.end());
        est.latency_us = *mid;
        est.events = delays.size();
        double sq = 0;
        for (const double d : delays) sq += (d - *mid) * (d - *mid);
        est.spread_us = std::sqrt(sq / static_cast<double>(delays.size()));
        est.estimated = true;
        return est;
    }
    const double n = static_cast<double>(est.events);
    const double resultant = std::hypot(sum_c, sum_s) / n;
    double phi = std::atan2(sum_s, sum_c) * period / (2 * std::numbers::pi);
    if (phi < 0) phi += period;
    est.spread_us = resultant > 0 ? period / (2 * std::numbers::pi) * std::sqrt(-2 * std::log(resultant)) : period;
    // Whole periods: the phase repeats every period, so the prior picks which one (it must be within half a
    // period of the truth; a count of where events fall cannot, once a saturated bus smears the colour bursts).
    est.latency_us = phi + std::round((prior_us - phi) / period) * period;
    if (est.latency_us < 0) est.latency_us += period;
    est.estimated = true;
    return est;
}

}  // namespace ergbd::tag
