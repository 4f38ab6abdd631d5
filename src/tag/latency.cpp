#include "ergbd/tag/latency.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>

namespace ergbd::tag {

using pattern::PatternKind;

int depth_period_us(const pattern::Sequence& seq) {
    for (const auto& p : seq.patterns) {
        if (p.role == pattern::Role::Depth) return p.period_us;
    }
    for (const auto& p : seq.patterns) {
        if (p.role != pattern::Role::Id) return p.period_us;
    }
    return seq.patterns.front().period_us;
}

int shortest_depth_period_us(const std::vector<pattern::Sequence>& sequences) {
    int shortest = std::numeric_limits<int>::max();
    for (const auto& seq : sequences) shortest = std::min(shortest, depth_period_us(seq));
    return shortest;
}

namespace {

bool is_depth_kind(PatternKind k) {
    return k == PatternKind::Lines || k == PatternKind::Dots || k == PatternKind::RandomDots;
}

// The share of the DMD's mirrors a pattern turns on.
double lit_share(const pattern::Sequence& seq, const pattern::Pattern& p) {
    constexpr double kMirrors = double{pattern::Dmd::kColumns} * pattern::Dmd::kRows;
    const auto depth_share = [&](std::size_t m) {
        if (!seq.lines.empty()) return seq.lines[m].width / double{pattern::Dmd::kColumns};
        double area = 0;  // a dot of side s orthogonal units covers s^2 / 2 mirrors
        for (const pattern::Dot& d : seq.dots[m]) area += d.size * d.size / 2.0;
        return std::min(1.0, area / kMirrors);
    };
    switch (p.kind) {
        case PatternKind::Blank:
            return 0;
        case PatternKind::Solid:
            return 1;
        case PatternKind::DepthUnion: {
            double sum = 0;
            for (int m = 0; m < seq.spec.count; ++m) sum += depth_share(static_cast<std::size_t>(m));
            return std::min(1.0, sum);
        }
        case PatternKind::Mask:
            return 1.0 / seq.spec.masks;
        default:
            return depth_share(static_cast<std::size_t>(p.depth_index));
    }
}

constexpr std::uint64_t kMinEvents = 200;

}  // namespace

double newly_lit_share(const pattern::Sequence& seq, int p) {
    const auto& patterns = seq.patterns;
    const auto n = static_cast<int>(patterns.size());
    const auto& cur = patterns.at(static_cast<std::size_t>(p));
    if (cur.kind == PatternKind::Blank) return 0;
    // The patterns whose light ended less than kRecentLightUs before this one's start: their pixels are still
    // answering (or their events still on a saturated bus), so what they lit brings no clean rise.
    constexpr int kRecentLightUs = 250;
    double recent = 0;
    int since_end = 0;  // from the earlier pattern's end to this one's start
    for (int back = 1; back < n; ++back) {
        const auto& prev = patterns[static_cast<std::size_t>(((p - back) % n + n) % n)];
        since_end += prev.period_us - prev.exposure_us;
        if (since_end >= kRecentLightUs) break;
        const bool same_mirrors =
            prev.kind == cur.kind && prev.depth_index == cur.depth_index && prev.mask_index == cur.mask_index;
        if (same_mirrors || prev.kind == PatternKind::Solid) return 0;
        if (prev.kind == PatternKind::DepthUnion && (is_depth_kind(cur.kind) || cur.kind == PatternKind::DepthUnion)) {
            return 0;  // a part of what was on
        }
        recent += lit_share(seq, prev);
        since_end += prev.exposure_us;
    }
    if (cur.kind == PatternKind::Solid || cur.kind == PatternKind::DepthUnion) {
        return std::max(0.0, lit_share(seq, cur) - recent);  // the earlier patterns' mirrors and more
    }
    return lit_share(seq, cur);  // depth patterns light disjoint mirrors
}

LatencyEstimate estimate_latency(std::span<const EventCD> events, std::span<const trigger::PatternSlot> slots,
                                 const std::vector<pattern::Sequence>& sequences) {
    LatencyEstimate est;
    if (slots.empty() || sequences.empty() || events.empty()) return est;
    const auto sequence_of = [&](const trigger::PatternSlot& s) -> const pattern::Sequence& {
        return sequences[static_cast<std::size_t>(s.sequence)];
    };
    const auto pattern_of = [&](const trigger::PatternSlot& s) -> const pattern::Pattern& {
        return sequence_of(s).patterns[static_cast<std::size_t>(s.pattern)];
    };
    const auto period = static_cast<timestamp_us>(depth_period_us(sequence_of(slots.front())));
    timestamp_us shortest_scan = std::numeric_limits<timestamp_us>::max();
    for (const auto& s : slots) shortest_scan = std::min(shortest_scan, sequence_of(s).duration_us);
    const auto max_latency = std::min(static_cast<timestamp_us>(kMaxLatencyUs), shortest_scan);
    const timestamp_us half = period / 2, lowest = -period / 4;

    // ON events per microsecond, cumulative, from just before the first slot to the last one's events (at most
    // kMaxSpanUs).
    constexpr timestamp_us kMaxSpanUs = 200'000;
    const timestamp_us t0 = slots.front().start - 2 * period;  // no event before the first one: counts of 0
    const timestamp_us t1 = std::min({events.back().t + 1, slots.back().end + max_latency + period, t0 + kMaxSpanUs});
    if (t1 <= t0) return est;
    std::vector<std::uint32_t> cumulative(static_cast<std::size_t>(t1 - t0) + 1, 0);
    for (const EventCD& e : events) {
        if (e.p == 1 && e.t >= t0 && e.t < t1) ++cumulative[static_cast<std::size_t>(e.t - t0) + 1];
    }
    for (std::size_t i = 1; i < cumulative.size(); ++i) cumulative[i] += cumulative[i - 1];
    const auto count = [&](timestamp_us a, timestamp_us b) {  // ON events in [a, b), both within [t0, t1]
        return static_cast<double>(cumulative[static_cast<std::size_t>(b - t0)]) -
               static_cast<double>(cumulative[static_cast<std::size_t>(a - t0)]);
    };

    // The onsets of whole scans whose events lie within [t0, t1) for every latency tried (whole scans, so that
    // a latency a few patterns off meets the same onsets, shifted, and differs only where the sequence does: at
    // the ID and the flashes). Each weighs the new light it brings; a blank pattern's onset weighs against events
    // right after it, which no new light causes.
    struct Onset {
        timestamp_us start;
        double rise, after;
    };
    std::vector<Onset> onsets;
    for (std::size_t a = 0; a < slots.size();) {
        std::size_t b = a;
        while (b < slots.size() && slots[b].scan == slots[a].scan) ++b;
        if (slots[a].pattern == 0 && slots[a].start + lowest - period >= t0 &&
            slots[b - 1].end + max_latency + period <= t1) {
            const pattern::Sequence& seq = sequence_of(slots[a]);
            double lit_sum = 0;
            int lit = 0;
            for (std::size_t p = 0; p < seq.patterns.size(); ++p) {
                const double w = newly_lit_share(seq, static_cast<int>(p));
                lit_sum += w;
                lit += w > 0;
            }
            const double blank_weight = lit > 0 ? lit_sum / lit : 0;
            for (std::size_t k = a; k < b; ++k) {
                const double w = newly_lit_share(seq, slots[k].pattern);
                if (w > 0) {
                    onsets.push_back({slots[k].start, w, 0});
                } else if (pattern_of(slots[k]).kind == PatternKind::Blank) {
                    onsets.push_back({slots[k].start, 0, -blank_weight});
                }
            }
        }
        a = b;
    }
    const auto score = [&](timestamp_us latency) {
        double sum = 0;
        for (const Onset& o : onsets) {
            const timestamp_us at = o.start + latency;
            const double after = count(at, at + half);
            sum += o.rise * (after - count(at - period, at) / 2) + o.after * after;
        }
        return sum;
    };
    double best_score = 0;
    std::optional<timestamp_us> onset;
    for (timestamp_us latency = lowest; latency < max_latency; ++latency) {
        const double s = score(latency);
        if (s > best_score) {
            best_score = s;
            onset = latency;
        }
    }
    if (!onset) return est;

    // Where the events arrive: the circular mean of the ON events' delays after their pattern's onset, over a
    // period's window about the onset (and then about the mean, as the tagger's windows are), for the depth
    // patterns (lit ones if there are too few). The onset found is where the first events come: a flash
    // saturates the bus with its earliest ones, a jitter's width before the mean.
    const auto period_us = static_cast<double>(period);
    const auto phase_in_windows = [&](auto&& accepts, std::size_t run_length, double centre) {
        double c = 0, s = 0;
        LatencyEstimate e;
        for (std::size_t k = run_length - 1; k < slots.size(); ++k) {
            // A slot and those before it in the run accepted and contiguous: the first patterns after a flash
            // would take in its backlog draining from a saturated bus.
            const auto& slot = slots[k];
            bool run = true;
            for (std::size_t j = k + 1 - run_length; j <= k; ++j) {
                run = run && accepts(pattern_of(slots[j])) &&
                      (j == k || std::abs(slots[j + 1].start - slots[j].end) <= 10);
            }
            if (!run) continue;
            const auto from = slot.start + static_cast<timestamp_us>(std::lround(centre)) - half;
            auto it = std::lower_bound(events.begin(), events.end(), from,
                                       [](const EventCD& ev, timestamp_us t) { return ev.t < t; });
            for (; it != events.end() && it->t < from + period; ++it) {
                if (it->p != 1) continue;
                const double a = 2 * std::numbers::pi * static_cast<double>(it->t - slot.start) / period_us;
                c += std::cos(a);
                s += std::sin(a);
                ++e.events;
            }
        }
        if (e.events == 0) return e;
        const double resultant = std::min(1.0, std::hypot(c, s) / static_cast<double>(e.events));
        const double phase = std::atan2(s, c) * period_us / (2 * std::numbers::pi);
        e.latency_us = phase + std::round((centre - phase) / period_us) * period_us;  // within half a period
        e.spread_us =
            resultant > 0 ? period_us / (2 * std::numbers::pi) * std::sqrt(-2 * std::log(resultant)) : period_us;
        return e;
    };
    const auto depth = [](const pattern::Pattern& p) { return p.role == pattern::Role::Depth; };
    const auto lit = [](const pattern::Pattern& p) { return p.kind != PatternKind::Blank; };
    // One pass: windows moved after the mean would take in the flashes' events at the depth part's ends.
    const double centre = static_cast<double>(*onset) + period_us / 4;
    est = phase_in_windows(depth, 3, centre);
    if (est.events < kMinEvents) est = phase_in_windows(lit, 3, centre);
    if (est.events < kMinEvents) est = phase_in_windows(depth, 1, centre);  // M2L1: one lit pattern a scan
    est.estimated = est.events >= kMinEvents;
    return est;
}

}  // namespace ergbd::tag
