// The three depth filters on hand-made depth maps: what each keeps and drops follows from its rule.

#include <gtest/gtest.h>

#include "frames/depth_filters.hpp"

namespace ergbd::frames {
namespace {

// A frame of the default camera's size without depth; and the list of every pixel that has one.
Frame empty_frame() {
    Frame f;
    f.depth = cv::Mat(480, 640, CV_32F, cv::Scalar(0));
    f.points = cv::Mat(480, 640, CV_32FC3, cv::Scalar::all(0));
    f.temporal = cv::Mat(480, 640, CV_32F, cv::Scalar(-1));
    return f;
}
void set(Frame& f, int x, int y, float z) {
    f.depth.at<float>(y, x) = z;
    f.points.at<cv::Vec3f>(y, x) = {0, 0, z};
    f.temporal.at<float>(y, x) = 0.5f;
}
PixelList with_depth(const Frame& f) {
    PixelList list;
    list.build(f.depth.rows, [&](int y, auto add) {
        for (int x = 0; x < f.depth.cols; ++x) {
            if (f.depth.at<float>(y, x) > 0) add(static_cast<std::uint32_t>(y * f.depth.cols + x));
        }
    });
    return list;
}
bool kept(const Frame& f, int x, int y) {
    return f.depth.at<float>(y, x) > 0 && f.points.at<cv::Vec3f>(y, x)[2] > 0 && f.temporal.at<float>(y, x) >= 0;
}
bool dropped(const Frame& f, int x, int y) {
    return f.depth.at<float>(y, x) == 0 && f.points.at<cv::Vec3f>(y, x)[2] == 0 && f.temporal.at<float>(y, x) < 0;
}

TEST(DropUnsupported, KeepsASurfaceAndDropsALonePixelAndOneOffItsNeighbours) {
    Frame f = empty_frame();
    for (int y = 100; y < 110; ++y) {
        for (int x = 50; x < 60; ++x) set(f, x, y, (x == 55 && y == 105) ? 740.0f : 700.0f);  // one 6% off
    }
    set(f, 300, 300, 700);  // alone
    FilterScratch scratch;
    EXPECT_EQ(drop_unsupported(f, kLineSupport, with_depth(f), scratch), 2u);
    EXPECT_TRUE(dropped(f, 300, 300));
    EXPECT_TRUE(dropped(f, 55, 105));
    EXPECT_TRUE(kept(f, 50, 100));  // a corner: 8 neighbours in its 5 x 5
    EXPECT_TRUE(kept(f, 54, 105));  // beside the one off: 23 others agree
}

TEST(DropUnsupported, ALinesRunLosesTheTwoPixelsAtEachEndThatHaveFewerThanFourNeighbours) {
    Frame f = empty_frame();
    for (int y = 100; y < 110; ++y) set(f, 50, y, 700);  // a line's run down a column
    FilterScratch scratch;
    EXPECT_EQ(drop_unsupported(f, kLineSupport, with_depth(f), scratch), 4u);
    for (const int y : {100, 101, 108, 109}) EXPECT_TRUE(dropped(f, 50, y)) << y;
    for (int y = 102; y < 108; ++y) EXPECT_TRUE(kept(f, 50, y)) << y;
    // Dots ask for two: even the ends have them.
    Frame g = empty_frame();
    for (int y = 100; y < 110; ++y) set(g, 50, y, 700);
    EXPECT_EQ(drop_unsupported(g, kDotSupport, with_depth(g), scratch), 0u);
}

TEST(DropFlyingPixels, DropsTheFarSideOfASilhouetteWithinThreePixels) {
    Frame f = empty_frame();
    for (int y = 100; y < 140; ++y) {
        for (int x = 100; x < 160; ++x) set(f, x, y, x < 130 ? 700.0f : 1000.0f);  // near left, far right
    }
    FilterScratch scratch;
    const std::uint64_t n = drop_flying_pixels(f, with_depth(f), scratch);
    EXPECT_EQ(n, 3u * 40u);  // columns 130, 131 and 132 of the far side
    for (int y = 100; y < 140; ++y) {
        EXPECT_TRUE(kept(f, 129, y));
        EXPECT_TRUE(dropped(f, 132, y));
        EXPECT_TRUE(kept(f, 133, y));
    }
    // 10% nearer is the rule: a step of 5% leaves both sides.
    Frame g = empty_frame();
    for (int x = 100; x < 160; ++x) set(g, x, 50, x < 130 ? 700.0f : 735.0f);
    EXPECT_EQ(drop_flying_pixels(g, with_depth(g), scratch), 0u);
}

TEST(DropLoneDots, KeepsADotAmongOthersAtItsDepthAndDropsOneAloneAtAnother) {
    // Dots of 2 x 2 pixels every 6 pixels over a surface at 700 mm, and one dot at 900 mm among them.
    Frame f = empty_frame();
    for (int y = 100; y < 160; y += 6) {
        for (int x = 100; x < 160; x += 6) {
            const float z = (x == 130 && y == 130) ? 900.0f : 700.0f;
            for (int d = 0; d < 4; ++d) set(f, x + d % 2, y + d / 2, z);
        }
    }
    FilterScratch scratch;
    const std::uint64_t n = drop_lone_dots(f, kDotSupport, with_depth(f), scratch);
    EXPECT_EQ(n, 4u);
    for (int d = 0; d < 4; ++d) EXPECT_TRUE(dropped(f, 130 + d % 2, 130 + d / 2));
    EXPECT_TRUE(kept(f, 124, 130));
    EXPECT_TRUE(kept(f, 100, 100));  // a corner of the grid still has 12 within 41 x 41
}

TEST(FilterDepth, RunsTheDotFilterForDotsOnly) {
    Frame f = empty_frame();
    for (int d = 0; d < 9; ++d) set(f, 300 + d % 3, 200 + d / 3, 700);  // one 3 x 3 blob alone
    Frame g = f;
    g.depth = f.depth.clone();
    g.points = f.points.clone();
    g.temporal = f.temporal.clone();
    FilterScratch scratch;
    EXPECT_EQ(filter_depth(f, kLineSupport, with_depth(f), scratch), 0u);  // every pixel has 4+ neighbours
    EXPECT_EQ(filter_depth(g, kDotSupport, with_depth(g), scratch), 9u);   // a dot with no others around it
}

}  // namespace
}  // namespace ergbd::frames
