#pragma once
// The event camera's pixels and readout, for the simulator.
//
// Each pixel low-pass filters log irradiance (a first-order photoreceptor whose time constant shrinks as the light
// grows, as in IEBCS) and fires an ON (OFF) event when the filtered value rises (falls) by its threshold past the
// level of its last event; thresholds differ from pixel to pixel (drawn once); after an event a pixel is blind for
// its refractory period; an event reaches the readout after a fixed latency plus Gaussian jitter. Irradiance is
// constant between pattern switches, so each crossing time is solved in closed form, and a pixel is only visited
// when its irradiance changes or while crossings are still due. The readout is a bus of limited rate behind a
// finite queue: events are timestamped when read out (so a busy bus delays them) and dropped when the queue is full.

#include <cstdint>
#include <limits>
#include <random>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "ergbd/io/events.hpp"

namespace ergbd::sim {

/// Every parameter of the pixels and the readout. The defaults are the reference conditions of this project's
/// accuracy figures; docs/simulator.md says where each comes from.
struct SensorModel {
    double threshold_on = 0.25;          ///< log contrast (v2e 0.2, IEBCS 0.3-0.4)
    double threshold_off = 0.25;
    double threshold_sigma = 0.03;       ///< per-pixel mismatch (v2e 0.03)
    double refractory_us = 50;           ///< IEBCS 50-100 us
    double latency_us = 197;             ///< fixed part; with the photoreceptor's ~3 us, 200 us at the projector's light
    double jitter_us = 50;               ///< Gaussian sigma (IEBCS 10-50 us)
    double tau_us = 20;                  ///< photoreceptor time constant at irradiance 1 (projector white at 600 mm)
    double dark_irradiance = 0.005;      ///< added to the irradiance before the log; bounds tau in the dark
    double background_rate_hz = 0.1;     ///< ON noise events per pixel per second (IEBCS 0.1 Hz)
    double hot_pixel_fraction = 1e-4;    ///< pixels that fire noise far more often
    double hot_pixel_rate_hz = 100;
    bool off_events = true;              ///< false: OFF sensitivity at its minimum, as the paper's authors ran
    double readout_rate_ev_per_s = 50e6; ///< what the bus reads out (a Gen3's USB link carries ~50 Mev/s)
    std::size_t queue_capacity = 16384;  ///< events waiting: a full queue delays an event by ~330 us at 50 Mev/s
    double trigger_jitter_us = 0;

    /// "default" (the above), "ideal" (no mismatch, noise, latency, jitter, refractory or bus limit) or "noisy".
    static SensorModel preset(std::string_view name);
};

/// A CD event before the readout: when it reaches the bus.
struct PendingEvent {
    timestamp_us arrival = 0;
    std::uint32_t pixel = 0;  ///< y * width + x
    std::int16_t p = 0;
};

struct SensorCounts {
    std::uint64_t generated = 0;   ///< events the pixels fired (noise included)
    std::uint64_t noise = 0;       ///< of which background and hot-pixel events
    std::uint64_t delayed = 0;     ///< read out later than they arrived
    std::uint64_t dropped = 0;     ///< lost to a full queue
    std::uint64_t read_out = 0;
};

/// The pixels of one sensor. Feed it irradiance intervals in time order.
class PixelArray {
public:
    PixelArray(const SensorModel& model, int width, int height, std::uint64_t seed);

    /// From time t0 on, the irradiance is `irradiance` (row-major, one value per pixel), until the next call.
    /// `changed` lists the pixels whose irradiance differs from the previous call's (all of them on the first).
    void set_irradiance(double t0, std::span<const float> irradiance, std::span<const std::uint32_t> changed);
    /// Fires every event due before t1 and appends them (unsorted) to `out`, with their arrival times.
    void advance(double t1, std::vector<PendingEvent>& out);

    [[nodiscard]] std::uint64_t generated() const { return generated_; }
    [[nodiscard]] std::uint64_t noise() const { return noise_; }

private:
    struct Pixel {
        double t = 0;         // time of the state below
        double filtered = 0;  // low-passed log irradiance at t
        double target = 0;    // log irradiance it relaxes to
        double tau = 0;       // its time constant
        double level = 0;     // log level of the last event
        double last_event = -1e18;
        float on = 0.25f;     // this pixel's thresholds
        float off = 0.25f;
        bool active = false;  // crossings may be due
        bool hot = false;
    };

    void fire(std::uint32_t index, Pixel& px, double t1, std::vector<PendingEvent>& out);
    void add_noise(double t0, double t1, std::vector<PendingEvent>& out);
    [[nodiscard]] double latency();
    [[nodiscard]] bool crossings_due(const Pixel& px) const;

    SensorModel model_;
    std::vector<Pixel> pixels_;
    std::vector<std::uint32_t> active_;
    std::vector<std::uint32_t> hot_;
    std::mt19937_64 rng_;
    std::normal_distribution<double> gauss_{0.0, 1.0};
    double noise_from_ = 0;
    bool started_ = false;
    std::uint64_t generated_ = 0;
    std::uint64_t noise_ = 0;
};

/// The readout bus: takes events in arrival order, returns them with readout timestamps.
class Readout {
public:
    explicit Readout(const SensorModel& model, int width) : model_(model), width_(width) {}
    /// `events` sorted by arrival (then pixel); appends what is read out to `out`.
    void read(std::span<const PendingEvent> events, std::vector<EventCD>& out);
    [[nodiscard]] const SensorCounts& counts() const { return counts_; }

private:
    SensorModel model_;
    int width_;
    std::int64_t free_at_ps_ = std::numeric_limits<std::int64_t>::min();  // when the bus can read the next event
    std::vector<std::int64_t> in_queue_;  // readout times (ps) of the events queued, oldest first
    std::size_t queue_head_ = 0;
    SensorCounts counts_;
};

}  // namespace ergbd::sim
