// Pictures of values: the depth image convention, the display range, the colour map's ends, and errors that name
// the file.

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "ergbd/image/colour_map.hpp"
#include "ergbd/image/depth_image.hpp"
#include "ergbd/image/image_file.hpp"
#include "ergbd/io/errors.hpp"

namespace ergbd::image {
namespace {

TEST(DepthMm16, RoundsToTheMillimetreKeepsZeroForNoneAndClipsToSixteenBits) {
    const cv::Mat1f depth = (cv::Mat1f(1, 6) << 0.0f, -5.0f, 0.4f, 700.49f, 700.5f, 70000.0f);
    const cv::Mat1w out = depth_mm16(depth);
    EXPECT_EQ(out(0, 0), 0);
    EXPECT_EQ(out(0, 1), 0);  // negative: no data
    EXPECT_EQ(out(0, 2), 1);  // a depth, however small, is never written as "none"
    EXPECT_EQ(out(0, 3), 700);
    EXPECT_EQ(out(0, 4), 701);    // halves away from zero
    EXPECT_EQ(out(0, 5), 65535);  // the farthest a 16-bit image holds
}

TEST(DepthDisplayRange, IsThePercentilesOfTheDepthsThereAreAndTwoPercentAroundAFlatScene) {
    cv::Mat1f depth(10, 100, 0.0f);
    for (int x = 0; x < 100; ++x) depth(5, x) = 500.0f + static_cast<float>(x);  // 500 .. 599, the rest none
    const auto [lo, hi] = depth_display_range(depth);
    EXPECT_EQ(lo, 500.0);  // the 1st percentile of 100 values: the first
    EXPECT_EQ(hi, 598.0);  // the 99th: the 99th value
    cv::Mat1f flat(10, 10, 700.0f);
    const auto [flo, fhi] = depth_display_range(flat);
    EXPECT_NEAR(flo, 0.98 * 700, 1e-9);
    EXPECT_NEAR(fhi, 1.02 * 700, 1e-9);
    EXPECT_EQ(depth_display_range(cv::Mat1f(4, 4, 0.0f)), std::make_pair(0.0, 1.0));
}

TEST(ColourMapped, AddsAScaleBarAndPaintsLowBlueHighRedAndInvalidBlack) {
    cv::Mat1f values(20, 64, 0.0f);
    for (int x = 0; x < 64; ++x) values.col(x).setTo(static_cast<float>(x));
    cv::Mat1b valid(values.size(), 255);
    valid(10, 10) = 0;
    const cv::Mat3b out = colour_mapped(values, valid, 0, 63, "values");
    EXPECT_EQ(out.cols, 64);
    EXPECT_EQ(out.rows, 20 + 30);  // the bar below
    EXPECT_EQ(out(10, 10), cv::Vec3b(0, 0, 0));
    const cv::Vec3b low = out(5, 0), high = out(5, 63);  // BGR
    EXPECT_GT(low[0], low[2]);                           // TURBO starts dark blue
    EXPECT_GT(high[2], high[0]);                         // and ends dark red
    // The bar's ramp runs the same way as the image.
    EXPECT_EQ(out(22, 0), out(5, 0));
    EXPECT_EQ(out(22, 63), out(5, 63));
}

TEST(WriteImage, NamesTheFileItCannotWrite) {
    try {
        write_image("/nonexistent-folder/x.png", cv::Mat1b(2, 2, std::uint8_t{0}));
        ADD_FAILURE() << "wrote into a folder that does not exist";
    } catch (const FileError& e) {
        EXPECT_NE(std::string(e.what()).find("/nonexistent-folder/x.png"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace ergbd::image
