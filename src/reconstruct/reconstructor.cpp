#include "ergbd/reconstruct/reconstructor.hpp"

#include <algorithm>
#include <limits>
#include <span>

namespace ergbd::reconstruct {

namespace {
// Held back events beyond this: estimate the latency with what there is rather than hold more. Before any scan has
// begun (a recording without triggers, a long stretch before the projector starts, a first scan not yet told from
// the others), events beyond the second bound that no pattern to come can claim are passed on untagged.
constexpr std::size_t kMaxWarmupEvents = std::size_t{1} << 24;
constexpr std::size_t kMaxUnsyncedEvents = std::size_t{1} << 20;

tag::TaggerOptions tagger_options(const ReconstructOptions& o) {
    tag::TaggerOptions t;
    t.latency_us = o.latency_us.value_or(tag::kTypicalLatencyUs);
    t.points = o.keep_tagged || o.rate_hz > 0;  // the scans' frames triangulate each pixel themselves
    return t;
}

frames::FrameOptions scan_options(const ReconstructOptions& o) {
    frames::FrameOptions frames = o.frames;
    if (o.rate_hz > 0) frames.depth = false;  // the fixed-rate frames take only the scans' colour
    return frames;
}
}  // namespace

Tagging::Tagging(const rig::Rig& rig, std::vector<pattern::Sequence> candidates, const ReconstructOptions& options)
    : options_(options),
      tables_(std::make_shared<depth::Lookups>(rig, candidates, options.range)),
      sequencer_(std::move(candidates), options.sequencer),
      tagger_(tables_, tagger_options(options)) {
    if (options_.latency_us) {
        latency_known_ = true;
        latency_.latency_us = *options_.latency_us;
    }
}

void Tagging::take_slots() {
    for (auto& slot : sequencer_.slots()) {
        if (slot.pattern == 0) {  // a scan begins: dropped whole or not at all
            dropping_scan_ = drop_requested_;
            scans_dropped_ += dropping_scan_ ? 1 : 0;
        }
        slot.dropped = dropping_scan_;
        tagger_.add_slot(slot);
        if (!latency_known_) warmup_slots_.push_back(slot);
    }
    sequencer_.slots().clear();
}

void Tagging::estimate(timestamp_us before) {
    // From the events before `before` only, whatever else is held: the same recording cut into other batches gives
    // the same estimate.
    const auto first = pending_.begin() + static_cast<long>(head_);
    const auto last =
        std::lower_bound(first, pending_.end(), before, [](const EventCD& e, timestamp_us t) { return e.t < t; });
    const std::span<const EventCD> events(pending_.data() + head_, static_cast<std::size_t>(last - first));
    latency_ = tag::estimate_latency(events, warmup_slots_, tables_->sequences());
    if (!latency_.estimated) latency_.latency_us = tag::kTypicalLatencyUs;
    tagger_.set_latency(latency_.latency_us);
    latency_known_ = true;
    warmup_slots_.clear();
    warmup_slots_.shrink_to_fit();
}

void Tagging::pass_unclaimed(std::vector<tag::TaggedEvent>& out) {
    // Patterns still to come start at resolved_until() or later, and no latency makes an event earlier than a
    // pattern's start less half a period its event: those are tagged now (with no slot: no pattern known).
    const timestamp_us before =
        sequencer_.resolved_until() - tag::shortest_depth_period_us(tables_->sequences()) / 2 - 1;
    std::size_t end = head_;
    while (end < pending_.size() && pending_[end].t < before) ++end;
    tagger_.tag(std::span<const EventCD>(pending_.data() + head_, end - head_), out);
    events_out_ += end - head_;
    head_ = end;
    compact();
}

void Tagging::compact() {
    if (head_ > pending_.size() / 2) {
        pending_.erase(pending_.begin(), pending_.begin() + static_cast<long>(head_));
        head_ = 0;
    }
}

void Tagging::process(timestamp_us before, std::vector<tag::TaggedEvent>& out) {
    const timestamp_us offset = tagger_.offset_us();
    std::size_t end = head_;
    while (end < pending_.size() && pending_[end].t - offset < before) ++end;
    tagger_.tag(std::span<const EventCD>(pending_.data() + head_, end - head_), out);
    events_out_ += end - head_;
    head_ = end;
    compact();
}

bool Tagging::push(const EventBatch& batch, std::vector<tag::TaggedEvent>& out) {
    sequencer_.push(batch.triggers);
    for (const EventCD& e : batch.cd) {
        if (e.t >= options_.start_us && e.t < options_.end_us) pending_.push_back(e);
    }
    events_in_ += batch.cd.size();
    if (!batch.cd.empty()) sequencer_.advance(batch.cd.back().t);
    take_slots();
    peak_pending_ = std::max(peak_pending_, pending_.size() - head_);
    if (!latency_known_) {
        // Enough once a slot of the scan after the warm-up scans has come: the estimate looks at what precedes it.
        const auto after = std::find_if(warmup_slots_.begin(), warmup_slots_.end(), [&](const auto& slot) {
            return slot.scan - warmup_slots_.front().scan >= options_.warmup_scans &&
                   slot.start - warmup_slots_.front().start >= options_.warmup_us;
        });
        if (after != warmup_slots_.end()) {
            const timestamp_us cut = after->start;
            warmup_slots_.erase(after, warmup_slots_.end());
            estimate(cut);
        } else if (!warmup_slots_.empty() && pending_.size() - head_ >= kMaxWarmupEvents) {
            estimate(std::numeric_limits<timestamp_us>::max());
        } else {
            if (warmup_slots_.empty() && pending_.size() - head_ >= kMaxUnsyncedEvents) {
                pass_unclaimed(out);
                return false;
            }
            return true;
        }
    }
    process(sequencer_.resolved_until(), out);
    return true;
}

void Tagging::finish(std::vector<tag::TaggedEvent>& out) {
    sequencer_.finish();
    take_slots();
    if (!latency_known_) estimate(std::numeric_limits<timestamp_us>::max());
    process(std::numeric_limits<timestamp_us>::max(), out);
}

Framing::Framing(std::shared_ptr<depth::Lookups> tables, const ReconstructOptions& options)
    : accumulator_(tables, scan_options(options)) {
    if (options.rate_hz > 0) {
        const rig::Rig& rig = tables->rig();
        rate_ = std::make_unique<frames::RateFrames>(rig.camera.width, rig.camera.height, tables->sequences(),
                                                     options.rate_hz, options.rate_window_us);
    }
}

void Framing::add(std::span<const tag::TaggedEvent> events) {
    accumulator_.add(events);
    if (rate_) rate_->add(events, accumulator_.last_colour());
}

void Framing::finish() {
    accumulator_.finish();
    if (rate_) rate_->finish(accumulator_.last_colour());
}

std::vector<frames::Frame> Framing::take_frames() {
    return rate_ ? rate_->take_frames() : accumulator_.take_frames();
}

frames::FrameStats Framing::frame_stats() const {
    if (!rate_) return accumulator_.stats();
    frames::FrameStats stats = rate_->stats();
    stats.scans = accumulator_.stats().scans;
    return stats;
}

Reconstructor::Reconstructor(const rig::Rig& rig, std::vector<pattern::Sequence> candidates, ReconstructOptions options)
    : tagging_(rig, std::move(candidates), options), framing_(tagging_.tables(), options) {}

void Reconstructor::push(const EventBatch& batch) {
    tagged_.clear();
    if (tagging_.push(batch, tagged_)) framing_.add(tagged_);
}

void Reconstructor::finish() {
    tagged_.clear();
    tagging_.finish(tagged_);
    framing_.add(tagged_);
    framing_.finish();
}

}  // namespace ergbd::reconstruct
