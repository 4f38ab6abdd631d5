#include "ergbd/io/read_ahead.hpp"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>

namespace ergbd {
namespace {

class ReadAhead final : public EventReader {
public:
    ReadAhead(std::unique_ptr<EventReader> reader, std::size_t queued, std::size_t max_cd_events)
        : reader_(std::move(reader)), queued_(std::max<std::size_t>(queued, 1)), max_cd_events_(max_cd_events) {
        info_ = reader_->info();
        worker_ = std::jthread([this](std::stop_token stop) { decode(stop); });
    }
    ~ReadAhead() override {
        {
            // Under the lock: the worker tests for the stop under it before it waits, so it cannot miss it.
            const std::lock_guard lock(mutex_);
            worker_.request_stop();
        }
        room_.notify_all();
    }

    bool read(EventBatch& batch, std::size_t /*max_cd_events*/) override {
        std::unique_lock lock(mutex_);
        ready_.wait(lock, [&] { return !full_.empty() || done_; });
        if (full_.empty()) {
            batch.clear();
            if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
            return false;
        }
        // Swapped, not copied: the caller's old batch goes back to be filled again, its memory kept.
        std::swap(batch, full_.front());
        empty_.push_back(std::move(full_.front()));
        full_.pop_front();
        room_.notify_one();
        return true;
    }

    [[nodiscard]] ReaderStats stats() const override {
        const std::lock_guard lock(mutex_);
        return stats_;
    }
    [[nodiscard]] std::uint64_t bytes_consumed() const override { return bytes_.load(std::memory_order_relaxed); }

private:
    void decode(const std::stop_token& stop) {
        EventBatch batch;
        try {
            while (!stop.stop_requested()) {
                const bool more = reader_->read(batch, max_cd_events_);
                bytes_.store(reader_->bytes_consumed(), std::memory_order_relaxed);
                std::unique_lock lock(mutex_);
                stats_ = reader_->stats();
                if (!more) break;
                full_.push_back(std::move(batch));
                ready_.notify_one();
                room_.wait(lock, [&] { return full_.size() < queued_ || stop.stop_requested(); });
                if (empty_.empty()) {
                    batch = EventBatch{};
                } else {
                    batch = std::move(empty_.back());
                    empty_.pop_back();
                }
            }
        } catch (...) {
            const std::lock_guard lock(mutex_);
            error_ = std::current_exception();
        }
        const std::lock_guard lock(mutex_);
        done_ = true;
        ready_.notify_one();
    }

    std::unique_ptr<EventReader> reader_;
    const std::size_t queued_, max_cd_events_;
    mutable std::mutex mutex_;
    std::condition_variable ready_;  // a batch, or the end
    std::condition_variable room_;   // room for one more batch, or stop
    std::deque<EventBatch> full_, empty_;
    ReaderStats stats_;
    std::exception_ptr error_;
    bool done_ = false;
    std::atomic<std::uint64_t> bytes_{0};
    std::jthread worker_;  // last: joined before the members it uses go
};

}  // namespace

std::unique_ptr<EventReader> read_ahead(std::unique_ptr<EventReader> reader, std::size_t queued,
                                        std::size_t max_cd_events) {
    return std::make_unique<ReadAhead>(std::move(reader), queued, max_cd_events);
}

}  // namespace ergbd
