#pragma once
// DAT and CSV keep CD events and trigger edges in two files side by side, AEDAT 4 in two streams of one file. A
// PairedReader reads both and hands out batches in which the triggers fall in the time span of the batch's CD
// events, as a RAW reader's do.

#include <limits>
#include <memory>
#include <type_traits>
#include <vector>

#include "reader_impl.hpp"

namespace ergbd::detail {

/// Where a batch keeps events of each kind.
template <class Event>
using BatchVector = std::conditional_t<std::is_same_v<Event, EventCD>, EventCDBuffer, std::vector<Event>>;

/// One file of records of one kind, read in order.
template <class Event>
class RecordFile {
public:
    virtual ~RecordFile() = default;
    /// Appends up to `max` events to `out` and returns how many; 0 at the end. Throws InputError at a problem,
    /// once the events before it have been returned.
    virtual std::size_t read(BatchVector<Event>& out, std::size_t max) = 0;
    [[nodiscard]] virtual std::uint64_t bytes_consumed() const = 0;
    [[nodiscard]] virtual ReaderStats stats() const = 0;
};

class PairedReader final : public EventReader {
public:
    /// Either file may be missing (a trigger-only recording has no CD file).
    PairedReader(RecordingInfo info, std::unique_ptr<RecordFile<EventCD>> cd,
                 std::unique_ptr<RecordFile<EventExtTrigger>> triggers)
        : cd_(std::move(cd)), triggers_(std::move(triggers)), cd_done_(!cd_) {
        info_ = std::move(info);
    }

    bool read(EventBatch& batch, std::size_t max_cd_events) override {
        batch.clear();
        if (stopped_) return false;
        const std::size_t max = batch_capacity(max_cd_events);
        // Triggers owed to CD events already handed out come first, so that no batch puts a trigger after CD
        // events later than it; then the next CD events and the triggers up to the last of them.
        if (add_triggers_until(batch, handed_out_until_, max)) {
            if (cd_ && !cd_done_) {
                try {
                    if (cd_->read(batch.cd, max) == 0) cd_done_ = true;
                } catch (const InputError& e) {
                    error_.set(e);  // triggers stay limited to the last good CD event
                    cd_done_ = true;
                }
            }
            if (!batch.cd.empty()) {
                handed_out_until_ = batch.cd.back().t;
            } else if (cd_done_ && !error_.pending()) {
                handed_out_until_ = std::numeric_limits<timestamp_us>::max();  // no CD events left: every trigger
            }
            add_triggers_until(batch, handed_out_until_, max);
        }
        if (batch.empty() && error_.pending()) {
            stopped_ = true;
            error_.raise();
        }
        return !batch.empty();
    }

    [[nodiscard]] ReaderStats stats() const override {
        ReaderStats s = cd_ ? cd_->stats() : triggers_->stats();
        if (cd_ && triggers_) {
            const ReaderStats t = triggers_->stats();
            s.records += t.records;
            s.time_wraps += t.time_wraps;
            s.truncated_tail_bytes += t.truncated_tail_bytes;
            s.unknown_words += t.unknown_words;
            s.words_by_type.insert(s.words_by_type.end(), t.words_by_type.begin(), t.words_by_type.end());
        }
        return s;
    }
    [[nodiscard]] std::uint64_t bytes_consumed() const override {
        return cd_ ? cd_->bytes_consumed() : triggers_->bytes_consumed();
    }

private:
    // Adds the triggers up to time `limit` until the batch holds `max` of them; true when none up to `limit` is left.
    bool add_triggers_until(EventBatch& batch, timestamp_us limit, std::size_t max) {
        while (triggers_) {
            if (next_trigger_ == pending_triggers_.size()) {
                pending_triggers_.clear();
                next_trigger_ = 0;
                if (triggers_done_) return true;
                try {
                    if (triggers_->read(pending_triggers_, 4096) == 0) triggers_done_ = true;
                } catch (const InputError& e) {
                    error_.set(e);
                    triggers_done_ = true;
                }
                if (pending_triggers_.empty()) return true;
            }
            if (pending_triggers_[next_trigger_].t > limit) return true;
            if (batch.triggers.size() == max) return false;
            batch.triggers.push_back(pending_triggers_[next_trigger_++]);
        }
        return true;
    }

    std::unique_ptr<RecordFile<EventCD>> cd_;
    std::unique_ptr<RecordFile<EventExtTrigger>> triggers_;
    std::vector<EventExtTrigger> pending_triggers_;
    std::size_t next_trigger_ = 0;
    timestamp_us handed_out_until_ = std::numeric_limits<timestamp_us>::min();
    bool cd_done_ = false;
    bool triggers_done_ = false;
    bool stopped_ = false;
    DeferredError error_;
};

}  // namespace ergbd::detail
