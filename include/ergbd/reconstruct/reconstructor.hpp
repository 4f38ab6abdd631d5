#pragma once
// The whole E-RGB-D reconstruction as a stream: event batches in, tagged events and frames out.
//
//     ergbd::reconstruct::Reconstructor rec(rig, {sequence});
//     while (reader->read(batch)) {
//         rec.push(batch);
//         for (const auto& frame : rec.take_frames()) { /* frame.depth, frame.colour, frame.points */ }
//     }
//     rec.finish();
//     for (const auto& frame : rec.take_frames()) { /* the last ones */ }
//
// Events wait until the sequencer knows which pattern was on when they were caused, and at the start until the
// latency has been estimated from the first scans: memory is bounded by a few scans' events, whatever the length.

#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "ergbd/depth/lookups.hpp"
#include "ergbd/frames/rate_frames.hpp"
#include "ergbd/frames/scan_accumulator.hpp"
#include "ergbd/io/events.hpp"
#include "ergbd/tag/latency.hpp"
#include "ergbd/tag/tagger.hpp"
#include "ergbd/trigger/sequencer.hpp"

namespace ergbd::reconstruct {

struct ReconstructOptions {
    std::optional<double> latency_us;  ///< use this latency instead of estimating it
    int warmup_scans = 2;              ///< scans the estimate looks at, and
    timestamp_us warmup_us = 10'000;   ///< at least this long (a scan of M1 is under a millisecond)
    depth::DepthRange range;
    frames::FrameOptions frames;
    trigger::SequencerOptions sequencer;
    timestamp_us start_us = std::numeric_limits<timestamp_us>::min();  ///< CD events before are ignored
    timestamp_us end_us = std::numeric_limits<timestamp_us>::max();    ///< and from here on
    bool keep_tagged = false;         ///< the caller keeps the tagged events: each carries its 3D point (X, Y, Z)
    double rate_hz = 0;               ///< frames at this rate instead of one per scan (frames/rate_frames.hpp)
    timestamp_us rate_window_us = 0;  ///< with rate_hz: a pixel's depth counts this long (0: one scan)
};

/// The first half: events held back until the sequencer knows their patterns and the latency is estimated, then
/// tagged. The live runtime runs it on a thread of its own.
class Tagging {
public:
    Tagging(const rig::Rig& rig, std::vector<pattern::Sequence> candidates, const ReconstructOptions& options);

    /// Appends to `out` the events this batch lets it tag (they may be from earlier batches). Returns false when
    /// they were passed on before any scan began (a long stretch without an ID): counted and tagged, for no frame.
    bool push(const EventBatch& batch, std::vector<tag::TaggedEvent>& out);
    /// The rest, at the end of the stream.
    void finish(std::vector<tag::TaggedEvent>& out);

    /// While on, every scan that begins (its ID pattern resolved) is dropped whole: its events are counted
    /// (Outcome::DroppedScan) and make no frame. For a live run falling behind; off by default.
    void drop_new_scans(bool on) { drop_requested_ = on; }
    [[nodiscard]] std::uint64_t scans_dropped() const { return scans_dropped_; }

    [[nodiscard]] const tag::LatencyEstimate& latency() const { return latency_; }
    [[nodiscard]] const trigger::Sequencer& sequencer() const { return sequencer_; }
    [[nodiscard]] const tag::Tagger& tagger() const { return tagger_; }
    [[nodiscard]] const std::shared_ptr<depth::Lookups>& tables() const { return tables_; }
    [[nodiscard]] std::uint64_t events_in() const { return events_in_; }
    [[nodiscard]] std::uint64_t events_tagged() const { return events_out_; }
    /// The most events held back at once (the memory bound in practice).
    [[nodiscard]] std::size_t peak_pending() const { return peak_pending_; }

private:
    void take_slots();
    void process(timestamp_us before, std::vector<tag::TaggedEvent>& out);
    void estimate(timestamp_us before);
    void pass_unclaimed(std::vector<tag::TaggedEvent>& out);  // before any scan: events no pattern to come can claim
    void compact();                                           // drops the events already passed on

    ReconstructOptions options_;
    std::shared_ptr<depth::Lookups> tables_;
    trigger::Sequencer sequencer_;
    tag::Tagger tagger_;
    std::vector<EventCD> pending_;
    std::size_t head_ = 0;  // pending_[head_..] are waiting
    std::vector<trigger::PatternSlot> warmup_slots_;
    bool latency_known_ = false;
    tag::LatencyEstimate latency_;
    std::uint64_t events_in_ = 0, events_out_ = 0;
    std::size_t peak_pending_ = 0;
    bool drop_requested_ = false;
    bool dropping_scan_ = false;  // the scan being resolved is dropped
    std::uint64_t scans_dropped_ = 0;
};

/// The second half: tagged events, in time order, to frames: one per scan (or per N scans), or at a fixed rate.
class Framing {
public:
    Framing(std::shared_ptr<depth::Lookups> tables, const ReconstructOptions& options);

    void add(std::span<const tag::TaggedEvent> events);
    void finish();
    /// The frames completed so far, handed over.
    [[nodiscard]] std::vector<frames::Frame> take_frames();
    /// Each pixel's colour from the last closed scan (linear RGB, negative none): the colour of a tagged event.
    [[nodiscard]] const cv::Mat& last_colour() const { return accumulator_.last_colour(); }
    /// Scans closed, frames made, depth events rejected and depths filtered out.
    [[nodiscard]] frames::FrameStats frame_stats() const;

private:
    frames::ScanAccumulator accumulator_;  // with rate_: each scan's colour only
    std::unique_ptr<frames::RateFrames> rate_;
};

/// Both halves on the caller's thread.
class Reconstructor {
public:
    Reconstructor(const rig::Rig& rig, std::vector<pattern::Sequence> candidates, ReconstructOptions options = {});

    void push(const EventBatch& batch);
    void finish();

    /// The frames completed so far, handed over: one per scan (or per N scans), or at the fixed rate.
    [[nodiscard]] std::vector<frames::Frame> take_frames() { return framing_.take_frames(); }
    /// The events tagged by the last push() or finish() (they may be from earlier batches).
    [[nodiscard]] const std::vector<tag::TaggedEvent>& tagged() const { return tagged_; }
    /// The same, handed over (no copy).
    [[nodiscard]] std::vector<tag::TaggedEvent> take_tagged() { return std::exchange(tagged_, {}); }
    /// Each pixel's colour from the last closed scan (linear RGB, negative none): the colour of a tagged event.
    [[nodiscard]] const cv::Mat& last_colour() const { return framing_.last_colour(); }

    /// See Tagging::drop_new_scans().
    void drop_new_scans(bool on) { tagging_.drop_new_scans(on); }
    [[nodiscard]] std::uint64_t scans_dropped() const { return tagging_.scans_dropped(); }

    [[nodiscard]] const tag::LatencyEstimate& latency() const { return tagging_.latency(); }
    [[nodiscard]] const trigger::Sequencer& sequencer() const { return tagging_.sequencer(); }
    [[nodiscard]] const tag::Tagger& tagger() const { return tagging_.tagger(); }
    [[nodiscard]] const depth::Lookups& tables() const { return *tagging_.tables(); }
    /// Scans closed, frames made, depth events rejected and depths filtered out.
    [[nodiscard]] frames::FrameStats frame_stats() const { return framing_.frame_stats(); }
    [[nodiscard]] std::uint64_t events_in() const { return tagging_.events_in(); }
    [[nodiscard]] std::uint64_t events_tagged() const { return tagging_.events_tagged(); }
    /// The most events held back at once (the memory bound in practice).
    [[nodiscard]] std::size_t peak_pending() const { return tagging_.peak_pending(); }

private:
    Tagging tagging_;
    Framing framing_;
    std::vector<tag::TaggedEvent> tagged_;
};

}  // namespace ergbd::reconstruct
