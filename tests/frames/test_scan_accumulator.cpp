// The scan accumulator on hand-made tagged events: when scans close, what a frame holds, colour alone.

#include <gtest/gtest.h>

#include "ergbd/frames/scan_accumulator.hpp"

namespace ergbd::frames {
namespace {

std::shared_ptr<depth::Lookups> m3l45() {
    return std::make_shared<depth::Lookups>(rig::default_rig(),
                                            std::vector{pattern::make_sequence(pattern::parse_sequence_name("M3L45"))});
}

tag::TaggedEvent depth_event(int scan, std::uint16_t x, std::uint16_t y, int line, timestamp_us t) {
    tag::TaggedEvent e;
    e.t = t;
    e.x = x;
    e.y = y;
    e.p = 1;
    e.depth_index = static_cast<std::int16_t>(line);
    e.pattern = static_cast<std::int16_t>(line + 1);
    e.sequence = 0;
    e.scan = scan;
    e.outcome = tag::Outcome::Depth;
    e.since_onset = 100;
    return e;
}

tag::TaggedEvent colour_event(int scan, std::uint16_t x, std::uint16_t y, int channel, bool on, timestamp_us t) {
    tag::TaggedEvent e = depth_event(scan, x, y, -1, t);
    e.depth_index = -1;
    e.p = on ? 1 : 0;
    e.channel = static_cast<std::int8_t>(channel);
    e.outcome = tag::Outcome::Colour;
    return e;
}

TEST(ScanAccumulator, AScanClosesWhenALaterScansEventComesAndItsFrameHasTheWinningLinesDepth) {
    const auto tables = m3l45();
    FrameOptions raw;
    raw.raw = true;  // each pixel its own events' pattern, no filters
    ScanAccumulator acc(tables, raw);
    std::vector<tag::TaggedEvent> events;
    for (int k = 0; k < 3; ++k) events.push_back(depth_event(0, 320, 240, 22, 1000 + k));
    events.push_back(depth_event(0, 320, 240, 30, 1100));  // outvoted, and far: rejected
    acc.add(events);
    EXPECT_TRUE(acc.take_frames().empty());  // scan 0 is still open
    acc.add(std::vector{depth_event(1, 10, 10, 5, 20000)});
    std::vector<Frame> made = acc.take_frames();
    ASSERT_EQ(made.size(), 1u);
    const Frame& f = made.front();
    EXPECT_EQ(f.first_scan, 0);
    EXPECT_EQ(f.rejected, 1u);
    const depth::DepthLookup& lookup = tables->get(0);
    const auto i = static_cast<std::uint32_t>(240 * 640 + 320);
    Eigen::Vector3f p;
    ASSERT_TRUE(lookup.point(i, lookup.line_x(22, i), p));
    EXPECT_EQ(f.depth.at<float>(240, 320), p.z());
    EXPECT_EQ(cv::countNonZero(f.depth), 1);
    EXPECT_FLOAT_EQ(f.temporal.at<float>(240, 320), 22.0f / 44.0f);
    acc.finish();  // scan 1
    made = acc.take_frames();
    ASSERT_EQ(made.size(), 1u);
    EXPECT_EQ(made.front().first_scan, 1);
    EXPECT_EQ(made.front().depth.at<float>(240, 320), 0.0f);  // scan 1 starts afresh
    EXPECT_EQ(acc.stats().scans, 2u);
}

TEST(ScanAccumulator, APixelsCountsStartAfreshInEachScan) {
    // Scan 0 names line 20 at a pixel three times; scan 1 names line 30 there once. Were scan 0's counts left,
    // line 20 would win scan 1 too.
    const auto tables = m3l45();
    FrameOptions raw;
    raw.raw = true;
    ScanAccumulator acc(tables, raw);
    std::vector<tag::TaggedEvent> events;
    for (int k = 0; k < 3; ++k) events.push_back(depth_event(0, 320, 240, 20, 1000 + k));
    events.push_back(depth_event(1, 320, 240, 30, 14000));
    acc.add(events);
    acc.finish();
    const std::vector<Frame> made = acc.take_frames();
    ASSERT_EQ(made.size(), 2u);
    EXPECT_FLOAT_EQ(made[0].temporal.at<float>(240, 320), 20.0f / 44.0f);
    EXPECT_FLOAT_EQ(made[1].temporal.at<float>(240, 320), 30.0f / 44.0f);
    EXPECT_EQ(made[1].rejected, 0u);  // nor does scan 0's line count against scan 1's
}

TEST(ScanAccumulator, FramesAverageTheNumberOfScansAsked) {
    FrameOptions two;
    two.raw = true;
    two.average_scans = 2;
    ScanAccumulator acc(m3l45(), two);
    for (int scan = 0; scan < 5; ++scan) acc.add(std::vector{depth_event(scan, 320, 240, 22, 1000 + 13000 * scan)});
    acc.finish();
    const std::vector<Frame> made = acc.take_frames();
    ASSERT_EQ(made.size(), 3u);  // 0-1, 2-3 and the last alone
    EXPECT_EQ(made[0].first_scan, 0);
    EXPECT_EQ(made[0].last_scan, 1);
    EXPECT_EQ(made[2].first_scan, 4);
    EXPECT_EQ(made[2].last_scan, 4);
}

TEST(ScanAccumulator, AFrameCountsTheEventsOfItsBlankIdPatternsAndTheirTime) {
    FrameOptions two;
    two.raw = true;
    two.average_scans = 2;
    ScanAccumulator acc(m3l45(), two);
    const auto blank = [](int scan, int pattern, timestamp_us t) {
        tag::TaggedEvent e = depth_event(scan, 5, 5, -1, t);
        e.depth_index = -1;
        e.pattern = static_cast<std::int16_t>(pattern);
        e.outcome = tag::Outcome::Blank;
        return e;
    };
    // Scan 0: three in its ID, one in the blank code pattern (not the ID: not counted); scan 1: two in its ID.
    acc.add(std::vector{blank(0, 0, 1000), blank(0, 0, 1001), blank(0, 0, 1002), blank(0, 1, 1300),
                        depth_event(0, 320, 240, 22, 5000), blank(1, 0, 14000), blank(1, 0, 14001)});
    acc.finish();
    const std::vector<Frame> made = acc.take_frames();
    ASSERT_EQ(made.size(), 1u);
    EXPECT_EQ(made[0].blank_events, 5u);
    // M3L45's ID shows 270 us (240 + 10 x the mode), twice.
    EXPECT_DOUBLE_EQ(made[0].blank_us, 2 * 270.0);
    // And the events of its depth patterns (the one depth event; not the blank ones), in its 45 lines' 235 us each.
    EXPECT_EQ(made[0].depth_events, 1u);
    EXPECT_DOUBLE_EQ(made[0].depth_us, 2 * 45 * 235.0);
}

TEST(ScanAccumulator, AFrameCountsTheEventsOfItsDepthPatternsWhateverTheirOutcomeButNotColour) {
    ScanAccumulator acc(m3l45(), FrameOptions{});
    auto off = depth_event(0, 6, 6, 3, 2000);
    off.outcome = tag::Outcome::Off;
    auto far = depth_event(0, 7, 7, 4, 2300);
    far.outcome = tag::Outcome::OutOfRange;
    acc.add(std::vector{depth_event(0, 5, 5, 2, 1500), off, far, colour_event(0, 8, 8, 0, true, 11000),
                        depth_event(1, 5, 5, 2, 13000)});
    acc.finish();
    const std::vector<Frame> made = acc.take_frames();
    ASSERT_GE(made.size(), 1u);
    EXPECT_EQ(made[0].depth_events, 3u);
    EXPECT_DOUBLE_EQ(made[0].depth_us, 45 * 235.0);
}

TEST(ScanAccumulator, ColourAloneGivesTheSameColourAsTheWholeScanAndNoFrames) {
    const auto tables = m3l45();
    FrameOptions colour_only;
    colour_only.depth = false;
    ScanAccumulator whole(tables), alone(tables, colour_only);
    std::vector<tag::TaggedEvent> events;
    for (std::uint16_t x = 100; x < 140; ++x) {
        events.push_back(depth_event(0, x, 200, 20, 1000));
        for (int c = 0; c < 3; ++c) {
            for (int n = 0; n <= (x + c) % 4; ++n)
                events.push_back(colour_event(0, x, 200, c, true, 11000 + 250 * c + n));
        }
        events.push_back(colour_event(0, x, 200, x % 3, false, 12000));
    }
    events.push_back(depth_event(1, 0, 0, 1, 20000));
    for (ScanAccumulator* acc : {&whole, &alone}) acc->add(events);
    ASSERT_EQ(whole.take_frames().size(), 1u);
    EXPECT_TRUE(alone.take_frames().empty());
    const cv::Mat diff = whole.last_colour() != alone.last_colour();
    EXPECT_EQ(cv::countNonZero(diff.reshape(1)), 0);
    // Every pixel that answered has a colour, the rest none.
    const cv::Mat3f colour = alone.last_colour();
    EXPECT_GE(colour(200, 120)[0], 0.0f);
    EXPECT_LT(colour(201, 120)[0], 0.0f);
}

}  // namespace
}  // namespace ergbd::frames
