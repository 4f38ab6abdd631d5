#include "ergbd/ros/time_keeper.hpp"

#include <cmath>

namespace ergbd::ros {

void TimeKeeper::observe(timestamp_us sensor_us, std::int64_t host_ns, bool follow_clock) {
    const double offset = static_cast<double>(host_ns - sensor_us * 1000);
    if (!started_.load(std::memory_order_relaxed)) {
        offset_ = offset;
    } else if (follow_clock && sensor_us > last_us_) {
        // An exponential moving average over sensor time: a batch's weight grows with the time it covers, so the
        // batch size does not matter.
        const double dt_s = 1e-6 * static_cast<double>(sensor_us - last_us_);
        const double alpha = 1 - std::exp(-dt_s / time_constant_s_);
        offset_ += alpha * (offset - offset_);
    }
    last_us_ = std::max(last_us_, sensor_us);
    offset_ns_.store(std::llround(offset_), std::memory_order_relaxed);
    started_.store(true, std::memory_order_release);
}

}  // namespace ergbd::ros
