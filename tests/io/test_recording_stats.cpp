// The statistics behind `ergbd info`, on streams whose answers are known by construction.

#include <gtest/gtest.h>

#include "ergbd/io/recording_stats.hpp"

namespace ergbd {
namespace {

EventBatch cd_at(std::initializer_list<timestamp_us> times) {
    EventBatch b;
    for (const timestamp_us t : times) b.cd.emplace_back(std::uint16_t{1}, std::uint16_t{2}, std::int16_t{1}, t);
    return b;
}

TEST(RecordingStats, PeakRateUsesASlidingMillisecond) {
    // Ten events in 900-999 us and ten in 1000-1099 us: aligned 1 ms windows would see 10 at most; 20 fit in one ms.
    EventBatch b;
    for (int i = 0; i < 10; ++i) b.cd.emplace_back(std::uint16_t{0}, std::uint16_t{0}, std::int16_t{1}, 900 + 10 * i);
    for (int i = 0; i < 10; ++i) b.cd.emplace_back(std::uint16_t{0}, std::uint16_t{0}, std::int16_t{0}, 1000 + 10 * i);
    // Then three events after a long gap: the window must have emptied.
    for (int i = 0; i < 3; ++i) b.cd.emplace_back(std::uint16_t{0}, std::uint16_t{0}, std::int16_t{0}, 50'000 + i);
    RecordingStats s;
    s.add(b);
    EXPECT_EQ(s.peak_events_per_ms, 20u);
    EXPECT_EQ(s.cd_on, 10u);
    EXPECT_EQ(s.cd_off, 13u);
    EXPECT_EQ(s.first_t, 900);
    EXPECT_EQ(s.last_t, 50'002);
}

TEST(RecordingStats, WindowDoesNotKeepEventsOlderThanAMillisecond) {
    RecordingStats s;
    s.add(cd_at({0, 1, 2, 3, 4}));     // five in the first bin
    s.add(cd_at({1000, 1001, 1002}));  // 1 ms later: the first five have slid out
    EXPECT_EQ(s.peak_events_per_ms, 5u);
    s.add(cd_at({1050, 1060, 1070}));  // six within 1000-1099
    EXPECT_EQ(s.peak_events_per_ms, 6u);
}

TEST(RecordingStats, TriggerWidthsAndPeriods) {
    EventBatch b;
    const std::pair<int, timestamp_us> edges[] = {{1, 100}, {0, 335}, {1, 1100}, {0, 1335}, {1, 2100}, {0, 2380}};
    for (const auto& [p, t] : edges) b.triggers.push_back({static_cast<std::int16_t>(p), t, 3});
    b.triggers.push_back({0, 2500, 1});  // another channel, a falling edge alone: no width
    RecordingStats s;
    s.add(b);
    ASSERT_EQ(s.triggers.size(), 2u);
    const TriggerChannelStats& c = s.triggers.at(3);
    EXPECT_EQ(c.rising, 3u);
    EXPECT_EQ(c.falling, 3u);
    EXPECT_EQ(c.widths.counts, (std::map<timestamp_us, std::uint64_t>{{235, 2}, {280, 1}}));
    EXPECT_EQ(c.widths.min(), 235);
    EXPECT_EQ(c.widths.median(), 235);
    EXPECT_EQ(c.widths.max(), 280);
    EXPECT_EQ(c.periods.counts, (std::map<timestamp_us, std::uint64_t>{{1000, 2}}));
    EXPECT_TRUE(s.triggers.at(1).widths.empty());
    EXPECT_EQ(s.trigger_events(), 7u);
}

TEST(RecordingStats, TimestampsThatGoBack) {
    RecordingStats s;
    s.add(cd_at({10, 12, 11}));
    s.add(cd_at({13, 9}));  // across batches too
    EXPECT_EQ(s.cd_backsteps, 2u);
    EXPECT_EQ(s.cd_largest_backstep, 4);
    EXPECT_EQ(s.first_t, 9);
    EXPECT_EQ(s.last_t, 13);
}

}  // namespace
}  // namespace ergbd
