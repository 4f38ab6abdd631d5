// The tagger on hand-made events and slots: which pattern, which outcome.

#include <cmath>
#include <span>

#include <gtest/gtest.h>

#include "ergbd/sim/simulate.hpp"
#include "ergbd/tag/tagger.hpp"

namespace ergbd::tag {
namespace {

TEST(Tagger, EventsBeforeAnySlotAreUntaggedAndLaterOnesFindTheirPattern) {
    const auto seq = pattern::make_sequence(pattern::parse_sequence_name("M3L23"));
    Tagger tagger(std::make_shared<depth::Lookups>(rig::default_rig(), std::vector{seq}), {.latency_us = 200});
    std::vector<TaggedEvent> out;
    // Nothing known yet: every event, whenever it is, has no pattern.
    const std::vector<EventCD> early{{10, 10, 1, 0}, {20, 20, 1, 500}, {30, 30, 0, 90'000}};
    tagger.tag(early, out);
    ASSERT_EQ(out.size(), 3u);
    for (const auto& e : out) EXPECT_EQ(e.outcome, Outcome::NoPattern);
    EXPECT_EQ(tagger.outcomes()[static_cast<int>(Outcome::NoPattern)], 3u);

    // One scan from t = 100 ms. The offset is 200 - 235 / 2 = 83 us (rounded).
    trigger::Sequencer s({seq});
    for (const auto& e : seq.trigger_edges(100'000, 1)) s.push({static_cast<std::int16_t>(e.rising), e.t, 0});
    s.finish();
    for (const auto& slot : s.slots()) tagger.add_slot(slot);
    ASSERT_EQ(tagger.offset_us(), 83);
    const timestamp_us id = 100'000, d1 = id + seq.patterns[0].period_us, red = id + 24 * 235 + 270 - 235;
    out.clear();
    const std::vector<EventCD> later{
        {320, 240, 1, id + 100},       // during the ID (blank)
        {320, 240, 1, d1 + 83 + 5},    // D1, ON
        {320, 240, 0, d1 + 83 + 10},   // D1, OFF
        {320, 240, 1, d1 + 83 + 230},  // still D1 (its window ends 235 us after it starts)
        {320, 240, 1, red + 83 + 3},   // the red pattern (the 24th after the ID)
    };
    tagger.tag(later, out);
    ASSERT_EQ(out.size(), 5u);
    EXPECT_EQ(out[0].outcome, Outcome::Blank);
    EXPECT_EQ(out[1].pattern, 1);
    EXPECT_TRUE(out[1].outcome == Outcome::Depth || out[1].outcome == Outcome::OutOfRange ||
                out[1].outcome == Outcome::NoProjection);
    EXPECT_EQ(out[2].outcome, Outcome::Off);
    EXPECT_EQ(out[3].pattern, 1);
    EXPECT_EQ(out[4].outcome, Outcome::Colour);
    EXPECT_EQ(out[4].channel, 0);
    EXPECT_EQ(seq.patterns[static_cast<std::size_t>(out[4].pattern)].label, "R");
}

TEST(Tagger, EventsReadOutAtTheBusLimitDuringADotPatternAreABacklogNotDepth) {
    // D1 of M3D45 from t = 100 ms + 270 + 300 us (after the ID and the code), its window shifted by the 83 us offset.
    // 3,000 ON events in it: first at 60 a microsecond (a colour flash's backlog draining at a saturated bus's pace),
    // then 3,000 at 10 a microsecond (what a line's burst gives) on the same pixels.
    const auto seq = pattern::make_sequence(pattern::parse_sequence_name("M3D45"));
    Tagger tagger(std::make_shared<depth::Lookups>(rig::default_rig(), std::vector{seq}), {.latency_us = 200});
    trigger::Sequencer s({seq});
    for (const auto& e : seq.trigger_edges(100'000, 1)) s.push({static_cast<std::int16_t>(e.rising), e.t, 0});
    s.finish();
    for (const auto& slot : s.slots()) tagger.add_slot(slot);
    const timestamp_us d1 = 100'000 + seq.patterns[0].period_us + seq.patterns[1].period_us + tagger.offset_us();
    std::vector<EventCD> events;
    for (int i = 0; i < 3000; ++i) {
        events.push_back({static_cast<std::uint16_t>(i % 640), 200, 1, d1 + i / 60});
    }
    for (int i = 0; i < 1500; ++i) {
        events.push_back({static_cast<std::uint16_t>(i % 640), 201, 1, d1 + 60 + i / 10});
    }
    std::vector<TaggedEvent> out;
    // In two calls, cut in the middle of the burst: the rate is measured across them.
    tagger.tag(std::span(events).first(1500), out);
    tagger.tag(std::span(events).subspan(1500), out);
    ASSERT_EQ(out.size(), events.size());
    int backlog_fast = 0, backlog_slow = 0, backlog_late = 0;
    for (std::size_t i = 0; i < out.size(); ++i) {
        ASSERT_EQ(out[i].pattern, seq.depth_pattern(0)) << i;  // D1 for all: the window is 235 us
        const bool b = out[i].outcome == Outcome::Backlog;
        (i < 3000 ? backlog_fast : backlog_slow) += b;
        backlog_late += b && i >= 3500;
    }
    // The first 1,000 events of the burst cannot be told yet (the rate is over the last 1,000), the rest can; the
    // slow part is told apart once the last 1,000 events are mostly its own (after about 100 of them).
    EXPECT_EQ(backlog_fast, 2000);
    EXPECT_LT(backlog_slow, 150);
    EXPECT_EQ(backlog_late, 0);
    EXPECT_EQ(tagger.outcomes()[static_cast<int>(Outcome::Backlog)],
              static_cast<std::uint64_t>(backlog_fast + backlog_slow));
}

TEST(Tagger, WithoutPointsEveryEventHasTheSameOutcomeAndDepth) {
    // A scan of M3L23 on a plane at 700 mm, tagged twice: with each depth event's point, and with its depth alone.
    const auto seq = pattern::make_sequence(pattern::parse_sequence_name("M3L23"));
    sim::SimulationOptions so;
    so.duration_s = 0.01;
    sim::Simulator sim(sim::builtin_scene("plane", 700), rig::default_rig(), seq, so);
    std::vector<EventCD> cd;
    trigger::Sequencer s({seq});
    EventBatch b;
    while (sim.next(b)) {
        cd.insert(cd.end(), b.cd.begin(), b.cd.end());
        s.push(b.triggers);
    }
    s.finish();
    const auto tables = std::make_shared<depth::Lookups>(rig::default_rig(), std::vector{seq});
    TaggerOptions without;
    without.points = false;
    Tagger with_points(tables), depth_alone(tables, without);
    for (const auto& slot : s.slots()) {
        with_points.add_slot(slot);
        depth_alone.add_slot(slot);
    }
    std::vector<TaggedEvent> a, b2;
    with_points.tag(cd, a);
    depth_alone.tag(cd, b2);
    ASSERT_EQ(a.size(), b2.size());
    std::size_t depths = 0, on_plane = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        ASSERT_EQ(a[i].outcome, b2[i].outcome) << i;
        if (a[i].outcome != Outcome::Depth) continue;
        ++depths;
        on_plane += std::abs(a[i].Z - 700) < 35;  // the rest: late and stray events, each with its own pattern
        EXPECT_EQ(a[i].Z, b2[i].Z) << i;
        EXPECT_EQ(b2[i].X, 0.0f);
    }
    EXPECT_GT(depths, 10000u);
    EXPECT_GT(on_plane, depths * 3 / 4);
    EXPECT_EQ(with_points.outcomes(), depth_alone.outcomes());
}

}  // namespace
}  // namespace ergbd::tag
