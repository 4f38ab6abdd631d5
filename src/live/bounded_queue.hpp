#pragma once
// A queue between two threads that holds items of at most `capacity` in weight (an item's weight is given with it;
// one item is let in whatever its weight): push() waits for room, pop() for an item. close() ends it: push() then
// drops the item, pop() returns what is left and then false. Internal.

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <mutex>
#include <utility>

namespace ergbd::live::detail {

template <class T>
class BoundedQueue {
public:
    explicit BoundedQueue(std::size_t capacity) : capacity_(capacity < 1 ? 1 : capacity) {}

    /// False if the queue was closed (the item is dropped).
    bool push(T item, std::size_t weight = 1) {
        std::unique_lock lock(mutex_);
        room_.wait(lock, [&] { return closed_ || items_.empty() || weight_ + weight <= capacity_; });
        if (closed_) return false;
        items_.emplace_back(std::move(item), weight);
        weight_ += weight;
        peak_ = std::max(peak_, weight_);
        ready_.notify_one();
        return true;
    }
    bool pop(T& item) {
        std::unique_lock lock(mutex_);
        ready_.wait(lock, [&] { return closed_ || !items_.empty(); });
        if (items_.empty()) return false;
        item = std::move(items_.front().first);
        weight_ -= items_.front().second;
        items_.pop_front();
        room_.notify_one();
        return true;
    }
    /// No more items: what is queued is still popped. `discard`: drop it too (a consumer that failed).
    void close(bool discard = false) {
        const std::lock_guard lock(mutex_);
        closed_ = true;
        if (discard) {
            items_.clear();
            weight_ = 0;
        }
        room_.notify_all();
        ready_.notify_all();
    }
    /// The weight queued now, and the most it has been.
    [[nodiscard]] std::size_t weight() const {
        const std::lock_guard lock(mutex_);
        return weight_;
    }
    [[nodiscard]] std::size_t peak() const {
        const std::lock_guard lock(mutex_);
        return peak_;
    }

private:
    mutable std::mutex mutex_;
    std::condition_variable room_, ready_;
    std::deque<std::pair<T, std::size_t>> items_;
    std::size_t capacity_;
    std::size_t weight_ = 0;
    std::size_t peak_ = 0;
    bool closed_ = false;
};

}  // namespace ergbd::live::detail
