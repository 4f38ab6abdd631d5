// What the adaptive controller is told of each scan, from its frames: motion and fill against frames whose depths
// are known.

#include <gtest/gtest.h>

#include "ergbd/adapt/scan_meter.hpp"
#include "ergbd/live/adaptive_sink.hpp"

namespace ergbd::adapt {
namespace {

// A 40 x 30 frame with depth `mm` in columns [x0, x1).
frames::Frame plane(std::int64_t scan, float mm, int x0 = 0, int x1 = 40) {
    frames::Frame f;
    f.first_scan = f.last_scan = scan;
    f.depth = cv::Mat(30, 40, CV_32F, cv::Scalar(0));
    f.depth.colRange(x0, x1).setTo(mm);
    return f;
}

TEST(ScanMeter, MotionIsTheMedianDepthChangeAndFillIsOfWhatRecentFramesSaw) {
    ScanMeter meter(3);
    const ScanStats first = meter.measure(plane(0, 600));
    EXPECT_EQ(first.motion_mm, 0);
    EXPECT_DOUBLE_EQ(first.fill, 1.0);
    // Nearer by 30 mm, over the left half only: the motion over the pixels both frames have, the fill of the half.
    const ScanStats second = meter.measure(plane(1, 570, 0, 20));
    EXPECT_EQ(second.scan, 1);
    EXPECT_DOUBLE_EQ(second.motion_mm, 30);
    EXPECT_DOUBLE_EQ(second.fill, 0.5);
    meter.measure(plane(2, 570, 0, 20));
    meter.measure(plane(3, 570, 0, 20));
    EXPECT_DOUBLE_EQ(meter.measure(plane(4, 570, 0, 20)).fill, 1.0);  // the whole frame has left the window of 3
    EXPECT_THROW(ScanMeter(0), std::invalid_argument);
}

TEST(ScanMeter, AmbientIsTheBlankPatternsEventsPerPixelPerSecond) {
    ScanMeter meter;
    frames::Frame f = plane(0, 600);
    EXPECT_EQ(meter.measure(f).ambient, 0);  // nothing known of the ID: no ambient measured
    f.blank_events = 1200;                   // 40 x 30 pixels, one each in 270 us
    f.blank_us = 270;
    EXPECT_NEAR(meter.measure(f).ambient, 1e6 / 270.0, 1e-6);
}

TEST(ScanMeter, BusLoadIsTheDepthPatternsEventsAgainstTheReadout) {
    ScanMeter meter(10, 50e6);
    frames::Frame f = plane(0, 600);
    EXPECT_EQ(meter.measure(f).bus_load, 0);  // nothing known of the depth patterns: none measured
    f.depth_events = 264'375;                 // 25 Mev/s over M3L45's 45 lines of 235 us
    f.depth_us = 45 * 235;
    EXPECT_NEAR(meter.measure(f).bus_load, 0.5, 1e-12);
    EXPECT_THROW(ScanMeter(10, 0), std::invalid_argument);
}

TEST(AdaptiveSink, AdvisesTheFasterScanWhileTheSceneMovesAndBackWhenItStops) {
    std::vector<Decision> switches;
    live::AdaptiveSink sink(default_policy(), 1.0, true, 50e6, [&](const Decision& d) { switches.push_back(d); });
    EXPECT_EQ(sink.latest(), "");
    live::Output out;
    float mm = 600;
    for (int k = 0; k < 30; ++k) {
        if (k >= 10 && k < 20) mm -= 40;  // 40 mm a scan for ten scans
        out.frames = {plane(k, mm)};
        sink.take(out);
    }
    ASSERT_EQ(switches.size(), 2u);
    EXPECT_EQ(switches[0].text(), "scan 10: M3L45-gap -> M3L23: fast motion: motion_mm 40 > 20");
    EXPECT_EQ(switches[1].scan, 20);
    EXPECT_EQ(switches[1].to, "M3L45-gap");
    EXPECT_EQ(sink.decided(), 30u);
    EXPECT_EQ(sink.switches(), 2u);
    // The latest switch, for the status line and the diagnostics a viewer shows.
    EXPECT_EQ(sink.latest(), switches[1].text());
    live::Status status;
    status.adaptive = sink.latest();
    EXPECT_NE(live::status_line(status).find("| scan 20: M3L23 -> M3L45-gap"), std::string::npos)
        << live::status_line(status);
}

}  // namespace
}  // namespace ergbd::adapt
