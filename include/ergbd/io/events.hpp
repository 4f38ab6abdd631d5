#pragma once
// The event types every stage of ergbd passes around. Shaped like OpenEB's EventCD and EventExtTrigger so that
// code written against the Metavision SDK reads the same, and adapters are a field-by-field copy.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace ergbd {

/// Microseconds of the sensor clock. Never floating point, never wall-clock.
using timestamp_us = std::int64_t;

/// A contrast-change event: pixel (x, y), polarity p (1 ON, 0 OFF), time t in microseconds.
struct EventCD {
    std::uint16_t x;
    std::uint16_t y;
    std::int16_t p;
    timestamp_us t;

    friend bool operator==(const EventCD&, const EventCD&) = default;
};
static_assert(sizeof(EventCD) == 16);

/// An edge on an external trigger input: p 1 rising, 0 falling; id is the trigger channel.
struct EventExtTrigger {
    std::int16_t p;
    timestamp_us t;
    std::int16_t id;

    friend bool operator==(const EventExtTrigger&, const EventExtTrigger&) = default;
};

/// Sensor size in pixels. A zero size means "not known".
struct Geometry {
    int width = 0;
    int height = 0;

    [[nodiscard]] bool known() const { return width > 0 && height > 0; }
    [[nodiscard]] bool contains(int x, int y) const { return x >= 0 && y >= 0 && x < width && y < height; }
    [[nodiscard]] std::string str() const;  // "640x480" or "unknown"
    friend bool operator==(const Geometry&, const Geometry&) = default;
};

/// Parses "640x480" (also "640,480"); throws std::invalid_argument naming the text on anything else.
Geometry parse_geometry(const std::string& text);

/// An allocator that default-initialises what a vector grows by (which leaves plain structs unset) instead of
/// zeroing it: a reader sizes a batch buffer before the decoder writes every event it keeps, and zeroing a megabyte
/// per batch cost 15% of EVT 2.0 decoding.
template <class T>
struct DefaultInitAllocator : std::allocator<T> {
    template <class U>
    struct rebind {
        using other = DefaultInitAllocator<U>;
    };
    DefaultInitAllocator() = default;
    template <class U>
    DefaultInitAllocator(const DefaultInitAllocator<U>&) noexcept {}

    template <class U>
    void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
        ::new (static_cast<void*>(p)) U;
    }
    template <class U, class... Args>
    void construct(U* p, Args&&... args) {
        ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }
};

/// CD events as a reader hands them out: a std::vector in all but its allocator.
using EventCDBuffer = std::vector<EventCD, DefaultInitAllocator<EventCD>>;

/// The events decoded from one stretch of a recording. CD events and trigger edges come from the same stretch of
/// the stream, so a batch's triggers fall in the time span of its CD events (and before the next batch's).
struct EventBatch {
    EventCDBuffer cd;
    std::vector<EventExtTrigger> triggers;

    void clear() {
        cd.clear();
        triggers.clear();
    }
    [[nodiscard]] bool empty() const { return cd.empty() && triggers.empty(); }
    [[nodiscard]] std::size_t size() const { return cd.size() + triggers.size(); }
};

}  // namespace ergbd
