// The event pixels and the readout bus, against closed-form values.

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

#include <gtest/gtest.h>

#include "ergbd/sim/sensor.hpp"

namespace ergbd::sim {
namespace {

std::vector<std::uint32_t> all(std::size_t n) {
    std::vector<std::uint32_t> v(n);
    std::iota(v.begin(), v.end(), 0u);
    return v;
}

// Runs a pixel array through a list of (start time, irradiance for every pixel) intervals, until t_end.
std::vector<PendingEvent> run(const SensorModel& model, int pixels,
                              const std::vector<std::pair<double, float>>& steps, double t_end,
                              std::uint64_t seed = 1) {
    PixelArray array(model, pixels, 1, seed);
    std::vector<PendingEvent> events;
    for (std::size_t k = 0; k < steps.size(); ++k) {
        const std::vector<float> irradiance(static_cast<std::size_t>(pixels), steps[k].second);
        array.set_irradiance(steps[k].first, irradiance, all(static_cast<std::size_t>(pixels)));
        array.advance(k + 1 < steps.size() ? steps[k + 1].first : t_end, events);
    }
    return events;
}

TEST(Pixels, EventCountForAStepIsTheLogRatioOverTheThreshold) {
    SensorModel m = SensorModel::preset("ideal");
    for (const auto& [from, to] : std::vector<std::pair<float, float>>{{0.02f, 0.9f}, {0.5f, 0.6f}, {0.9f, 0.03f}}) {
        const auto events = run(m, 1, {{0, from}, {100, to}}, 10'000);
        const double contrast = std::log((to + m.dark_irradiance) / (from + m.dark_irradiance));
        const auto expected = static_cast<std::size_t>(std::floor(std::abs(contrast) / 0.25));
        ASSERT_EQ(events.size(), expected) << from << " -> " << to;
        for (const auto& e : events) EXPECT_EQ(e.p, contrast > 0 ? 1 : 0);
    }
}

TEST(Pixels, CrossingTimesFollowThePhotoreceptorInClosedForm) {
    SensorModel m = SensorModel::preset("ideal");
    m.tau_us = 20;
    const auto events = run(m, 1, {{0, 0.02f}, {1000, 0.5f}}, 5000);
    const double d = m.dark_irradiance;
    const double tau = 20 * (1 + d) / (0.5 + d);
    const double delta = std::log((0.5 + d) / (0.02 + d));
    ASSERT_EQ(events.size(), static_cast<std::size_t>(std::floor(delta / 0.25)));
    for (std::size_t k = 0; k < events.size(); ++k) {
        const double t = 1000 + tau * std::log(delta / (delta - 0.25 * static_cast<double>(k + 1)));
        EXPECT_NEAR(static_cast<double>(events[k].arrival), t, 0.5) << k;
    }
}

TEST(Pixels, LatencyAndJitterMatchTheirParameters) {
    SensorModel m = SensorModel::preset("ideal");
    m.latency_us = 195;
    m.jitter_us = 50;
    // ln(0.04 / 0.025) = 0.47: one crossing per pixel, at the step (no photoreceptor in the ideal preset).
    const auto events = run(m, 20000, {{0, 0.02f}, {1000, 0.035f}}, 3000, 7);
    ASSERT_EQ(events.size(), 20000u);
    double sum = 0;
    double sq = 0;
    for (const auto& e : events) {
        const double l = static_cast<double>(e.arrival) - 1000;
        sum += l;
        sq += l * l;
    }
    const double mean = sum / 20000;
    EXPECT_NEAR(mean, 195, 1.5);
    EXPECT_NEAR(std::sqrt(sq / 20000 - mean * mean), 50, 1.5);
}

TEST(Pixels, TheDefaultLatencyIsAbout200UsAtTheProjectorsLight) {
    // First events of pixels stepping from ambient to a typical projected line (irradiance 0.5): the fixed
    // latency plus the photoreceptor's delay to the first threshold, averaged over jitter and mismatch.
    const SensorModel m = SensorModel::preset("default");
    SensorModel quiet = m;
    quiet.background_rate_hz = 0;
    quiet.hot_pixel_fraction = 0;
    quiet.readout_rate_ev_per_s = std::numeric_limits<double>::infinity();
    const auto events = run(quiet, 5000, {{0, 0.014f}, {1000, 0.5f}}, 1235, 3);
    std::map<std::uint32_t, timestamp_us> first;  // a pixel's events come in firing order: keep its first
    for (const auto& e : events) first.emplace(e.pixel, e.arrival);
    ASSERT_EQ(first.size(), 5000u);
    double sum = 0;
    for (const auto& [pixel, t] : first) sum += static_cast<double>(t - 1000);
    EXPECT_NEAR(sum / static_cast<double>(first.size()), 200, 3);  // 3 us: 4 standard errors of 5000 draws
}

TEST(Pixels, RefractoryPeriodIsRespected) {
    SensorModel m = SensorModel::preset("ideal");
    m.refractory_us = 50;
    m.tau_us = 20;
    const auto events = run(m, 3, {{0, 0.02f}, {100, 0.9f}, {600, 0.02f}, {5000, 0.9f}}, 9000);
    std::map<std::uint32_t, std::vector<timestamp_us>> by_pixel;
    for (const auto& e : events) by_pixel[e.pixel].push_back(e.arrival);
    for (auto& [pixel, times] : by_pixel) {
        std::sort(times.begin(), times.end());
        for (std::size_t i = 1; i < times.size(); ++i) EXPECT_GE(times[i] - times[i - 1], 49) << pixel;  // rounding
        EXPECT_GE(times.size(), 8u);
    }
}

TEST(Pixels, WithoutOffEventsOnlyOnEventsComeAndTheyKeepComing) {
    SensorModel m = SensorModel::preset("ideal");
    m.off_events = false;
    // Start at 0.03, then a square wave between 0.02 and 0.6. Event levels sit on the lattice ln(0.035) + k C.
    // Going down the pixel stops at the largest level <= ln(0.025) + C, going up at the smallest >= ln(0.605) - C.
    std::vector<std::pair<double, float>> square{{0, 0.03f}};
    for (int k = 0; k < 10; ++k) {
        square.emplace_back(1000.0 * k + 100, 0.02f);
        square.emplace_back(1000.0 * k + 600, 0.6f);
    }
    const auto events = run(m, 1, square, 10'100);
    const double c = 0.25;
    const double base = std::log(0.035);
    const double bottom = std::floor((std::log(0.025) + c - base) / c);
    const double top = std::ceil((std::log(0.605) - c - base) / c);
    EXPECT_EQ(events.size(), 10 * static_cast<std::size_t>(top - bottom));  // every rise fires again in full
    for (const auto& e : events) EXPECT_EQ(e.p, 1);
}

TEST(Readout, NeverFasterThanItsRateAndCountsWhatItDrops) {
    SensorModel m = SensorModel::preset("ideal");
    m.readout_rate_ev_per_s = 50e6;  // 20 ns an event
    m.queue_capacity = 1000;
    // 5000 events arriving within one microsecond: the bus needs 100 us for them, and the queue holds 1000.
    std::vector<PendingEvent> burst;
    for (std::uint32_t i = 0; i < 5000; ++i) burst.push_back({1000, i, 1});
    Readout bus(m, 640);
    std::vector<EventCD> out;
    bus.read(burst, out);
    EXPECT_EQ(bus.counts().dropped, 4000u);
    EXPECT_EQ(out.size(), 1000u);
    EXPECT_EQ(bus.counts().read_out + bus.counts().dropped, 5000u);
    // At most 50 events a microsecond leave the bus, and the last ones wait for the first.
    std::map<timestamp_us, int> per_us;
    for (const auto& e : out) ++per_us[e.t];
    for (const auto& [t, n] : per_us) EXPECT_EQ(n, 50) << t;
    EXPECT_EQ(out.back().t, 1000 + 19);  // 1000 events x 20 ns
    EXPECT_GT(bus.counts().delayed, 900u);
}

TEST(Readout, AnIdealBusPassesEverythingOnTime) {
    Readout bus(SensorModel::preset("ideal"), 640);
    std::vector<PendingEvent> burst;
    for (std::uint32_t i = 0; i < 5000; ++i) burst.push_back({1000, i, 1});
    std::vector<EventCD> out;
    bus.read(burst, out);
    EXPECT_EQ(out.size(), 5000u);
    EXPECT_EQ(bus.counts().delayed, 0u);
    EXPECT_EQ(out[4999], (EventCD{4999 % 640, 4999 / 640, 1, 1000}));
}

}  // namespace
}  // namespace ergbd::sim
