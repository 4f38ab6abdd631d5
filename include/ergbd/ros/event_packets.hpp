#pragma once
// The camera's events as event_camera_msgs/EventPacket carries them: EVT 3.0 words, a packet closed after a
// millisecond of events or a megabyte, as metavision_driver publishes. Each packet starts with its time and row, so
// that a subscriber joining late decodes from its first packet on.

#include <cstdint>
#include <functional>
#include <vector>

#include "ergbd/io/events.hpp"
#include "ergbd/io/raw/evt3.hpp"

namespace ergbd::ros {

struct PacketLimits {
    timestamp_us span_us = 1000;               ///< a packet holds events of at most this long
    std::size_t bytes = std::size_t{1} << 20;  ///< or about this many bytes (closed once past it)
};

struct EventPacketBytes {
    std::vector<std::uint8_t> words;  ///< EVT 3.0, little-endian
    timestamp_us first_t = 0, last_t = 0;
    std::uint64_t events = 0;  ///< CD events and trigger edges
};

class EventPacketer {
public:
    explicit EventPacketer(PacketLimits limits = {}) : limits_(limits) {}
    using Emit = std::function<void(EventPacketBytes&&)>;
    /// Adds events in time order (successive batches following in time); calls `emit` for each packet closed.
    void add(const EventBatch& batch, const Emit& emit);
    /// Closes the packet in progress, if any.
    void flush(const Emit& emit);

private:
    void open(timestamp_us t);
    PacketLimits limits_;
    raw::evt3::Encoder encoder_;
    EventPacketBytes packet_;
    bool open_ = false;
};

}  // namespace ergbd::ros
