#include "ergbd/sim/sensor.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

namespace ergbd::sim {

SensorModel SensorModel::preset(std::string_view name) {
    SensorModel m;
    if (name == "default") return m;
    if (name == "ideal") {
        m.threshold_sigma = 0;
        m.refractory_us = 0;
        m.latency_us = 0;
        m.jitter_us = 0;
        m.tau_us = 0;
        m.background_rate_hz = 0;
        m.hot_pixel_fraction = 0;
        m.readout_rate_ev_per_s = std::numeric_limits<double>::infinity();
        m.queue_capacity = std::numeric_limits<std::size_t>::max();
        return m;
    }
    if (name == "noisy") {
        m.threshold_sigma = 0.05;  // v2e's noisy preset
        m.jitter_us = 100;
        m.tau_us = 60;
        m.background_rate_hz = 5;
        m.hot_pixel_fraction = 1e-3;
        return m;
    }
    throw std::invalid_argument(fmt::format("sensor preset '{}': expected default, ideal or noisy", name));
}

PixelArray::PixelArray(const SensorModel& model, int width, int height, std::uint64_t seed)
    : model_(model), rng_(seed) {
    pixels_.resize(static_cast<std::size_t>(width) * static_cast<std::size_t>(height));
    std::normal_distribution<double> mismatch(0.0, 1.0);
    for (Pixel& px : pixels_) {
        px.on = static_cast<float>(std::max(0.02, model.threshold_on + model.threshold_sigma * mismatch(rng_)));
        px.off = static_cast<float>(std::max(0.02, model.threshold_off + model.threshold_sigma * mismatch(rng_)));
    }
    const auto hot = static_cast<std::size_t>(std::lround(model.hot_pixel_fraction * static_cast<double>(pixels_.size())));
    std::uniform_int_distribution<std::size_t> pick(0, pixels_.size() - 1);
    for (std::size_t k = 0; k < hot; ++k) {
        const std::size_t i = pick(rng_);
        if (!pixels_[i].hot) {
            pixels_[i].hot = true;
            hot_.push_back(static_cast<std::uint32_t>(i));
        }
    }
}

double PixelArray::latency() {
    if (model_.jitter_us <= 0) return model_.latency_us;
    return std::max(0.0, model_.latency_us + model_.jitter_us * gauss_(rng_));
}

bool PixelArray::crossings_due(const Pixel& px) const {
    return px.target > px.level + px.on || px.target < px.level - px.off;
}

void PixelArray::set_irradiance(double t0, std::span<const float> irradiance, std::span<const std::uint32_t> changed) {
    const double dark = model_.dark_irradiance;
    auto tau_of = [&](double i) { return model_.tau_us * (1.0 + dark) / (i + dark); };
    if (!started_) {
        // Start at rest under the first irradiance: no events from switching the simulation on.
        for (std::size_t i = 0; i < pixels_.size(); ++i) {
            Pixel& px = pixels_[i];
            px.t = t0;
            px.target = px.filtered = px.level = std::log(irradiance[i] + dark);
            px.tau = tau_of(irradiance[i]);
        }
        started_ = true;
        noise_from_ = t0;
        return;
    }
    for (const std::uint32_t i : changed) {
        Pixel& px = pixels_[i];
        if (px.tau > 0 && t0 > px.t) px.filtered = px.target + (px.filtered - px.target) * std::exp(-(t0 - px.t) / px.tau);
        if (px.tau <= 0) px.filtered = px.target;
        px.t = std::max(px.t, t0);
        px.target = std::log(irradiance[i] + dark);
        px.tau = tau_of(irradiance[i]);
        if (!px.active && crossings_due(px)) {
            px.active = true;
            active_.push_back(i);
        }
    }
}

void PixelArray::fire(std::uint32_t index, Pixel& px, double t1, std::vector<PendingEvent>& out) {
    while (true) {
        const bool up = px.target > px.level + px.on;
        if (!up && !(px.target < px.level - px.off)) break;
        const double crossing_level = up ? px.level + px.on : px.level - px.off;
        // When the filtered log irradiance reaches the crossing level on its way to the target (now, if it has
        // already passed it while the pixel was blind).
        double t_cross = px.t;
        if (px.tau > 0 && (up ? px.filtered < crossing_level : px.filtered > crossing_level)) {
            t_cross = px.t + px.tau * std::log((px.filtered - px.target) / (crossing_level - px.target));
        }
        const double t_fire = std::max(t_cross, px.last_event + model_.refractory_us);
        if (t_fire >= t1) break;
        if (px.tau > 0) {
            px.filtered = px.target + (px.filtered - px.target) * std::exp(-(t_fire - px.t) / px.tau);
        } else {
            px.filtered = px.target;
        }
        px.t = t_fire;
        px.level = crossing_level;
        px.last_event = t_fire;
        // Without OFF events the pixel still follows the light down (as a high OFF threshold whose events are
        // discarded would); only ON events are sent.
        if (up || model_.off_events) {
            out.push_back({static_cast<timestamp_us>(std::llround(t_fire + latency())), index,
                           static_cast<std::int16_t>(up ? 1 : 0)});
            ++generated_;
        }
    }
}

void PixelArray::add_noise(double t0, double t1, std::vector<PendingEvent>& out) {
    const double dt_s = (t1 - t0) * 1e-6;
    if (dt_s <= 0) return;
    std::uniform_real_distribution<double> when(t0, t1);
    auto emit = [&](std::uint32_t pixel, std::int16_t p) {
        out.push_back({static_cast<timestamp_us>(std::llround(when(rng_) + latency())), pixel, p});
        ++generated_;
        ++noise_;
    };
    if (model_.background_rate_hz > 0) {
        std::uniform_int_distribution<std::uint32_t> pick(0, static_cast<std::uint32_t>(pixels_.size() - 1));
        std::poisson_distribution<long> on(model_.background_rate_hz * dt_s * static_cast<double>(pixels_.size()));
        for (long k = on(rng_); k > 0; --k) emit(pick(rng_), 1);
        if (model_.off_events) {  // IEBCS: background OFF events a tenth as often as ON
            std::poisson_distribution<long> off(0.1 * model_.background_rate_hz * dt_s * static_cast<double>(pixels_.size()));
            for (long k = off(rng_); k > 0; --k) emit(pick(rng_), 0);
        }
    }
    if (!hot_.empty() && model_.hot_pixel_rate_hz > 0) {
        std::poisson_distribution<long> hot(model_.hot_pixel_rate_hz * dt_s);
        for (const std::uint32_t i : hot_) {
            for (long k = hot(rng_); k > 0; --k) emit(i, 1);
        }
    }
}

void PixelArray::advance(double t1, std::vector<PendingEvent>& out) {
    add_noise(noise_from_, t1, out);
    noise_from_ = t1;
    std::size_t kept = 0;
    for (const std::uint32_t i : active_) {
        Pixel& px = pixels_[i];
        fire(i, px, t1, out);
        px.active = crossings_due(px);
        if (px.active) active_[kept++] = i;
    }
    active_.resize(kept);
}

void Readout::read(std::span<const PendingEvent> events, std::vector<EventCD>& out) {
    // Bus time in picoseconds, in integers: 50 Mev/s is exactly 20 000 ps an event, and no rounding drift lets
    // an extra event into a microsecond.
    const std::int64_t service_ps = std::isfinite(model_.readout_rate_ev_per_s)
                                        ? std::llround(1e12 / model_.readout_rate_ev_per_s)
                                        : 0;
    for (const PendingEvent& e : events) {
        const std::int64_t arrival_ps = e.arrival * 1'000'000;
        // Events read out by the time this one arrives have left the queue.
        while (queue_head_ < in_queue_.size() && in_queue_[queue_head_] <= arrival_ps) ++queue_head_;
        if (queue_head_ > 4096 && queue_head_ * 2 > in_queue_.size()) {
            in_queue_.erase(in_queue_.begin(), in_queue_.begin() + static_cast<std::ptrdiff_t>(queue_head_));
            queue_head_ = 0;
        }
        if (in_queue_.size() - queue_head_ >= model_.queue_capacity) {
            ++counts_.dropped;
            continue;
        }
        const std::int64_t read_ps = std::max(arrival_ps, free_at_ps_);
        free_at_ps_ = read_ps + service_ps;
        in_queue_.push_back(free_at_ps_);
        const timestamp_us t = read_ps / 1'000'000;
        if (t > e.arrival) ++counts_.delayed;
        ++counts_.read_out;
        out.push_back({static_cast<std::uint16_t>(e.pixel % static_cast<std::uint32_t>(width_)),
                       static_cast<std::uint16_t>(e.pixel / static_cast<std::uint32_t>(width_)), e.p, t});
    }
}

}  // namespace ergbd::sim
