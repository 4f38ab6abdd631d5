#include "ergbd/tag/tagger.hpp"

#include "ergbd/tag/latency.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace ergbd::tag {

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

Tagger::Tagger(std::shared_ptr<depth::Lookups> tables, TaggerOptions options)
    : tables_(std::move(tables)), options_(options) {
    if (!tables_) throw std::invalid_argument("tagger: no depth tables");
    for (const auto& seq : tables_->sequences()) {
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
    offset_ = static_cast<timestamp_us>(std::lround(latency_us - shortest_depth_period_us(tables_->sequences()) / 2.0));
}

void Tagger::tag(std::span<const EventCD> events, std::vector<TaggedEvent>& out) {
    const std::size_t width = static_cast<std::size_t>(tables_->rig().camera.width);
    const std::vector<pattern::Sequence>& sequences = tables_->sequences();
    const std::size_t first = out.size();
    out.resize(first + events.size());
    TaggedEvent* te = out.data() + first;
    // The slot in force, with what every event in it needs, so that the common case is a compare and a lookup.
    const trigger::PatternSlot* slot = nullptr;
    const pattern::Pattern* pat = nullptr;
    const depth::DepthLookup* table = nullptr;
    timestamp_us next_start = std::numeric_limits<timestamp_us>::min(), guard_from = 0;
    std::int8_t channel = -1;
    const auto take_slot = [&] {
        slot = &slots_.front();
        const auto seq = static_cast<std::size_t>(slot->sequence);
        pat = &sequences[seq].patterns[static_cast<std::size_t>(slot->pattern)];
        channel = static_cast<std::int8_t>(channel_of(pat->led));
        guard_from = slot->end - guard_[seq][static_cast<std::size_t>(slot->pattern)];
        next_start = slots_.size() > 1 ? slots_[1].start : std::numeric_limits<timestamp_us>::max();
        if (pat->role == pattern::Role::Depth) table = &tables_->get(slot->sequence);
    };
    if (!slots_.empty()) take_slot();
    const double burst_span_us = static_cast<double>(kBurst) / options_.backlog_ev_per_us;
    // The camera table is read in the events' order, which is no order in space: ask for the entry a few events
    // ahead, so that its cache miss overlaps the work on this one.
    constexpr std::size_t kAhead = 16;
    const depth::DepthLookup* any_table = tables_->built(0);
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
        // Faster than ten times that, it is no bus reading out (a bus spaces its events) but pixels answering at
        // once: a sensor with no bus limit, as the ideal preset.
        const auto span = static_cast<double>(e.t - ring);
        const bool backlog = seen_ >= kBurst && span < burst_span_us && span >= burst_span_us / 10;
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
            te->outcome = Outcome::NoPattern;
        } else if (slot->dropped) {
            // Counted, and passed on to nobody: a dropped scan costs next to nothing after this.
            ++outcomes_[static_cast<std::size_t>(Outcome::DroppedScan)];
            continue;
        } else {
            te->pattern = static_cast<std::int16_t>(slot->pattern);
            te->sequence = static_cast<std::int8_t>(slot->sequence);
            te->scan = static_cast<std::int32_t>(slot->scan);
            te->since_onset = static_cast<float>(e.t - slot->start);
            te->channel = channel;
            if (pat->role == pattern::Role::Colour) {
                te->outcome = Outcome::Colour;
            } else if (pat->role == pattern::Role::Id || pat->depth_index < 0) {
                te->outcome = Outcome::Blank;
            } else {
                te->depth_index = static_cast<std::int16_t>(pat->depth_index);
                if (e.p != 1) {
                    te->outcome = Outcome::Off;
                } else if (s >= guard_from) {
                    te->outcome = Outcome::NearFlash;
                } else if (backlog && !table->lines()) {
                    // Dot patterns only: a dot on every row gives any pixel a depth, so the backlog would light the
                    // flashed area with the first dot pattern's. A line's events in a drain still name their line,
                    // and the wrong lines' depths are out of range or outvoted (taking them away costs fill rate).
                    te->outcome = Outcome::Backlog;
                } else {
                    const auto index = static_cast<std::uint32_t>(e.y * width + e.x);
                    bool ambiguous = false;
                    const float px = table->lines() ? table->line_x(pat->depth_index, index)
                                                    : table->dot_x(pat->depth_index, index, ambiguous);
                    Eigen::Vector3f point = Eigen::Vector3f::Zero();
                    if (std::isnan(px)) {
                        te->outcome = ambiguous ? Outcome::AmbiguousDot : Outcome::NoProjection;
                    } else if (options_.points ? !table->point(index, px, point)
                                               : !table->depth_z(index, px, point.z())) {
                        te->outcome = Outcome::OutOfRange;
                    } else {
                        te->outcome = Outcome::Depth;
                        te->X = point.x();
                        te->Y = point.y();
                        te->Z = point.z();
                    }
                }
            }
        }
        ++outcomes_[static_cast<std::size_t>(te->outcome)];
        ++te;
    }
    out.resize(static_cast<std::size_t>(te - out.data()));
}

}  // namespace ergbd::tag
