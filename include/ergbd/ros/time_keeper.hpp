#pragma once
// The sensor's clock (microseconds since it started) to host time (the ROS header stamps), as metavision_driver's
// time keeper does it: the offset between the two, host minus sensor, smoothed, so that a stamp does not jump with
// the time each batch of events waited on its way. The sensor's own time stays in the messages (the events'
// words, the tagged events' t, the time_reference topic), so nothing is lost in the mapping.

#include <atomic>
#include <cstdint>

#include "ergbd/io/events.hpp"

namespace ergbd::ros {

class TimeKeeper {
public:
    /// `time_constant_s`: how slowly the offset follows what it sees (the sensor clock's drift against the host's is
    /// some parts per million; the arrival's jitter is milliseconds).
    explicit TimeKeeper(double time_constant_s = 10) : time_constant_s_(time_constant_s) {}

    /// Events of sensor time `sensor_us` reached the host at `host_ns` (ns since the epoch). The first sets the
    /// offset; with follow_clock false (a replay at full speed, the twin: their times are not the wall clock's) that
    /// is all. One thread calls this; any thread calls host_ns().
    void observe(timestamp_us sensor_us, std::int64_t host_ns, bool follow_clock = true);

    [[nodiscard]] bool started() const { return started_.load(std::memory_order_acquire); }
    /// The host time of sensor time `sensor_us`, ns since the epoch (the sensor time itself before any observe()).
    [[nodiscard]] std::int64_t host_ns(timestamp_us sensor_us) const {
        return offset_ns_.load(std::memory_order_relaxed) + sensor_us * 1000;
    }

private:
    double time_constant_s_;
    std::atomic<std::int64_t> offset_ns_ = 0;
    std::atomic<bool> started_ = false;
    double offset_ = 0;  // smoothed, ns
    timestamp_us last_us_ = 0;
};

}  // namespace ergbd::ros
