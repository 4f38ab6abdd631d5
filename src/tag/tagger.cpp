#include "ergbd/tag/tagger.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace ergbd::tag {

std::string_view reason_name(Reason r) {
    switch (r) {
        case Reason::Depth:
            return "depth";
        case Reason::Colour:
            return "colour";
        case Reason::NoPattern:
            return "no pattern known at its time";
        case Reason::Blank:
            return "during a blank (ID) pattern";
        case Reason::Off:
            return "OFF event of a depth pattern";
        case Reason::NoProjection:
            return "pattern does not reach the pixel's epipolar line";
        case Reason::OutOfRange:
            return "depth outside the range";
        case Reason::AmbiguousDot:
            return "several dots fit";
        case Reason::NearFlash:
            return "late in a depth pattern just before a colour one";
        case Reason::Backlog:
            return "a colour flash's backlog, read out during a depth pattern";
    }
    return "?";
}

int channel_of(pattern::Led led) {
    switch (led) {
        case pattern::Led::Red:
            return 0;
        case pattern::Led::Green:
            return 1;
        case pattern::Led::Blue:
            return 2;
        default:
            return -1;
    }
}

namespace {
int depth_period(const pattern::Sequence& seq) {
    for (const auto& p : seq.patterns) {
        if (p.role == pattern::Role::Depth) return p.period_us;
    }
    return seq.patterns.size() > 1 ? seq.patterns[1].period_us : seq.patterns.front().period_us;
}
}  // namespace

LatencyEstimate estimate_latency(std::span<const EventCD> events, std::span<const decode::PatternSlot> slots,
                                 const std::vector<pattern::Sequence>& sequences, double prior_us) {
    LatencyEstimate est;
    est.latency_us = prior_us;
    if (slots.empty() || sequences.empty()) return est;
    const auto role = [&](const decode::PatternSlot& s) {
        return sequences[static_cast<std::size_t>(s.sequence)].patterns[static_cast<std::size_t>(s.pattern)].role;
    };
    const double period = depth_period(sequences[static_cast<std::size_t>(slots.front().sequence)]);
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

Tagger::Tagger(const rig::Rig& rig, std::vector<pattern::Sequence> sequences, TaggerOptions options)
    : rig_(rig), sequences_(std::move(sequences)), options_(options), lookups_(sequences_.size()) {
    if (sequences_.empty()) throw std::invalid_argument("tagger: no sequence");
    for (const auto& seq : sequences_) {
        std::vector<timestamp_us> guard(seq.patterns.size(), 0);
        for (std::size_t p = 0; p + 1 < seq.patterns.size(); ++p) {
            if (seq.patterns[p].role == pattern::Role::Depth && seq.patterns[p + 1].role == pattern::Role::Colour) {
                guard[p] = seq.patterns[p].period_us / 2;
            }
        }
        guard_.push_back(std::move(guard));
    }
    set_latency(options.latency_us);
}

void Tagger::set_latency(double latency_us) {
    options_.latency_us = latency_us;
    offset_ = static_cast<timestamp_us>(std::lround(latency_us - depth_period(sequences_.front()) / 2.0));
}

const depth::DepthLookup& Tagger::lookup(int sequence) {
    auto& slot = lookups_[static_cast<std::size_t>(sequence)];
    if (!slot) {
        const auto start = std::chrono::steady_clock::now();
        slot =
            std::make_unique<depth::DepthLookup>(rig_, sequences_[static_cast<std::size_t>(sequence)], options_.range);
        table_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
    return *slot;
}

void Tagger::tag(std::span<const EventCD> events, std::vector<TaggedEvent>& out) {
    const std::size_t width = static_cast<std::size_t>(rig_.camera.width);
    const std::size_t first = out.size();
    out.resize(first + events.size());
    TaggedEvent* te = out.data() + first;
    // The slot in force, with what every event in it needs, so that the common case is a compare and a lookup.
    const decode::PatternSlot* slot = nullptr;
    const pattern::Pattern* pat = nullptr;
    const depth::DepthLookup* table = nullptr;
    timestamp_us next_start = std::numeric_limits<timestamp_us>::min(), guard_from = 0;
    std::int8_t channel = -1;
    const auto take_slot = [&] {
        slot = &slots_.front();
        const auto seq = static_cast<std::size_t>(slot->sequence);
        pat = &sequences_[seq].patterns[static_cast<std::size_t>(slot->pattern)];
        channel = static_cast<std::int8_t>(channel_of(pat->led));
        guard_from = slot->end - guard_[seq][static_cast<std::size_t>(slot->pattern)];
        next_start = slots_.size() > 1 ? slots_[1].start : std::numeric_limits<timestamp_us>::max();
        if (pat->role == pattern::Role::Depth) table = &lookup(slot->sequence);
    };
    if (!slots_.empty()) take_slot();
    const double burst_span_us = static_cast<double>(kBurst) / options_.backlog_ev_per_us;
    // The camera table is read in the events' order, which is no order in space: ask for the entry a few events
    // ahead, so that its cache miss overlaps the work on this one.
    constexpr std::size_t kAhead = 16;
    const depth::DepthLookup* any_table = lookups_.front() ? lookups_.front().get() : nullptr;
    for (std::size_t n = 0; n < events.size(); ++n) {
        const EventCD& e = events[n];
        if (any_table != nullptr && n + kAhead < events.size()) {
            const EventCD& a = events[n + kAhead];
            __builtin_prefetch(&any_table->rectified(static_cast<std::uint32_t>(a.y * width + a.x)));
        }
        te->t = e.t;
        te->x = e.x;
        te->y = e.y;
        te->p = e.p;
        // The event kBurst events ago: if it is that recent, the bus is reading at its limit.
        timestamp_us& ring = recent_[seen_ % kBurst];
        const bool backlog = seen_ >= kBurst && static_cast<double>(e.t - ring) < burst_span_us;
        ring = e.t;
        ++seen_;
        const timestamp_us s = e.t - offset_;
        if (s >= next_start) {
            while (slots_.size() > 1 && slots_[1].start <= s) slots_.pop_front();
            if (slots_.empty()) {
                next_start = std::numeric_limits<timestamp_us>::max();  // nothing known yet: every event is untagged
            } else {
                take_slot();
            }
        }
        if (slot == nullptr || s < slot->start || s >= slot->end) {
            te->reason = Reason::NoPattern;
        } else {
            te->pattern = static_cast<std::int16_t>(slot->pattern);
            te->sequence = static_cast<std::int8_t>(slot->sequence);
            te->scan = static_cast<std::int32_t>(slot->scan);
            te->since_onset = static_cast<float>(e.t - slot->start);
            te->channel = channel;
            if (pat->role == pattern::Role::Colour) {
                te->reason = Reason::Colour;
            } else if (pat->role == pattern::Role::Id || pat->depth_index < 0) {
                te->reason = Reason::Blank;
            } else {
                te->depth_index = static_cast<std::int16_t>(pat->depth_index);
                if (e.p != 1) {
                    te->reason = Reason::Off;
                } else if (s >= guard_from) {
                    te->reason = Reason::NearFlash;
                } else if (backlog && !table->lines()) {
                    // Dot patterns only: a dot on every row gives any pixel a depth, so the backlog would light the
                    // flashed area with the first dot pattern's. A line's events in a drain still name their line,
                    // and the wrong lines' depths are out of range or outvoted (taking them away costs fill rate).
                    te->reason = Reason::Backlog;
                } else {
                    const auto index = static_cast<std::uint32_t>(e.y * width + e.x);
                    bool ambiguous = false;
                    const float px = table->lines() ? table->line_x(pat->depth_index, index)
                                                    : table->dot_x(pat->depth_index, index, ambiguous);
                    Eigen::Vector3f point;
                    if (std::isnan(px)) {
                        te->reason = ambiguous ? Reason::AmbiguousDot : Reason::NoProjection;
                    } else if (!table->point(index, px, point)) {
                        te->reason = Reason::OutOfRange;
                    } else {
                        te->reason = Reason::Depth;
                        te->X = point.x();
                        te->Y = point.y();
                        te->Z = point.z();
                    }
                }
            }
        }
        ++reasons_[static_cast<int>(te->reason)];
        ++te;
    }
}

}  // namespace ergbd::tag
