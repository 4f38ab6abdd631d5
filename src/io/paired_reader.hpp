#pragma once
// DAT and CSV keep CD events and trigger edges in two files side by side. A PairedReader reads both and hands out
// batches in which the triggers fall in the time span of the batch's CD events, as a RAW reader's do.

#include <limits>
#include <memory>
#include <vector>

#include "reader_impl.hpp"

namespace ergbd::detail {

/// One file of records of one kind, read in order.
template <class Event>
class RecordFile {
public:
    virtual ~RecordFile() = default;
    /// Appends up to `max` events to `out` and returns how many; 0 at the end. Throws InputError at a problem,
    /// once the events before it have been returned.
    virtual std::size_t read(std::vector<Event>& out, std::size_t max) = 0;
    [[nodiscard]] virtual std::uint64_t bytes_consumed() const = 0;
    [[nodiscard]] virtual ReaderStats stats() const = 0;
};

class PairedReader final : public EventReader {
public:
    /// Either file may be missing (a trigger-only recording has no CD file).
    PairedReader(RecordingInfo info, std::unique_ptr<RecordFile<EventCD>> cd,
                 std::unique_ptr<RecordFile<EventExtTrigger>> triggers)
        : cd_(std::move(cd)), triggers_(std::move(triggers)) {
        info_ = std::move(info);
    }

    bool read(EventBatch& batch, std::size_t max_cd_events) override {
        batch.clear();
        const std::size_t max = std::max<std::size_t>(max_cd_events, 1);
        if (cd_ && !cd_done_) {
            try {
                if (cd_->read(batch.cd, max) == 0) cd_done_ = true;
            } catch (const InputError& e) {
                error_.set(e);
                cd_done_ = true;
            }
        }
        // Triggers up to the batch's last CD event; all that are left once the CD file is done.
        const bool cd_over = !cd_ || cd_done_;
        const timestamp_us limit = cd_over ? std::numeric_limits<timestamp_us>::max() : batch.cd.back().t;
        while (triggers_ && batch.triggers.size() < (cd_ ? std::numeric_limits<std::size_t>::max() : max)) {
            if (next_trigger_ == pending_triggers_.size()) {
                pending_triggers_.clear();
                next_trigger_ = 0;
                if (triggers_done_) break;
                try {
                    if (triggers_->read(pending_triggers_, 4096) == 0) triggers_done_ = true;
                } catch (const InputError& e) {
                    error_.set(e);
                    triggers_done_ = true;
                }
                if (pending_triggers_.empty()) break;
            }
            if (pending_triggers_[next_trigger_].t > limit) break;
            batch.triggers.push_back(pending_triggers_[next_trigger_++]);
        }
        if (batch.empty() && error_.pending()) error_.raise();
        return !batch.empty();
    }

    [[nodiscard]] ReaderStats stats() const override {
        ReaderStats s = cd_ ? cd_->stats() : triggers_->stats();
        if (cd_ && triggers_) {
            const ReaderStats t = triggers_->stats();
            s.records += t.records;
            s.time_wraps += t.time_wraps;
            s.truncated_tail_bytes += t.truncated_tail_bytes;
        }
        return s;
    }
    [[nodiscard]] std::uint64_t bytes_consumed() const override {
        return cd_ ? cd_->bytes_consumed() : triggers_->bytes_consumed();
    }

private:
    std::unique_ptr<RecordFile<EventCD>> cd_;
    std::unique_ptr<RecordFile<EventExtTrigger>> triggers_;
    std::vector<EventExtTrigger> pending_triggers_;
    std::size_t next_trigger_ = 0;
    bool cd_done_ = false;
    bool triggers_done_ = false;
    DeferredError error_;
};

}  // namespace ergbd::detail
