// Colour that persists over scans: each pixel the latest colour a frame gave it, and how old it is.

#include <gtest/gtest.h>

#include "ergbd/frames/persistent_colour.hpp"

namespace ergbd::frames {
namespace {

// A 3 x 2 frame ending at `end` us, with colours at the given pixels only.
Frame frame_at(timestamp_us end, std::initializer_list<std::pair<cv::Point, cv::Vec3f>> coloured) {
    Frame f;
    f.end = end;
    f.colour = cv::Mat(2, 3, CV_32FC3, cv::Scalar::all(-1));
    for (const auto& [at, rgb] : coloured) f.colour.at<cv::Vec3f>(at) = rgb;
    return f;
}

TEST(PersistentColour, EachPixelKeepsTheLatestColourAnyFrameGaveItAndWhen) {
    const cv::Point a(0, 0), b(2, 1), never(1, 0);
    PersistentColour map;
    map.add(frame_at(1000, {{a, {0.2f, 0.3f, 0.4f}}}));
    map.add(frame_at(3000, {{b, {0.5f, 0.0f, 0.1f}}}));                              // a not coloured: kept
    map.add(frame_at(6000, {{a, {0.9f, 0.8f, 0.7f}}, {b, {-1.0f, -1.0f, -1.0f}}}));  // b none: kept
    EXPECT_EQ(map.frames(), 3u);
    EXPECT_EQ(map.colour().at<cv::Vec3f>(a), cv::Vec3f(0.9f, 0.8f, 0.7f));
    EXPECT_EQ(map.colour().at<cv::Vec3f>(b), cv::Vec3f(0.5f, 0.0f, 0.1f));
    EXPECT_LT(map.colour().at<cv::Vec3f>(never)[0], 0);
    const cv::Mat age = map.age_s(7000);
    EXPECT_FLOAT_EQ(age.at<float>(a), 0.001f);
    EXPECT_FLOAT_EQ(age.at<float>(b), 0.004f);
    EXPECT_LT(age.at<float>(never), 0);
    EXPECT_DOUBLE_EQ(map.coverage(), 2.0 / 6.0);
    cv::Mat1b only_a(2, 3, static_cast<unsigned char>(0));
    only_a(a) = 255;
    EXPECT_DOUBLE_EQ(map.coverage(only_a), 1.0);
    EXPECT_DOUBLE_EQ(colour_coverage(frame_at(0, {{b, {0.1f, 0.1f, 0.1f}}}).colour, only_a), 0.0);
}

TEST(PersistentColour, AFrameOfAnotherSizeIsRefused) {
    PersistentColour map;
    map.add(frame_at(1000, {}));
    Frame other;
    other.colour = cv::Mat(4, 4, CV_32FC3, cv::Scalar::all(-1));
    EXPECT_THROW(map.add(other), std::invalid_argument);
    EXPECT_DOUBLE_EQ(PersistentColour().coverage(), 0.0);
}

}  // namespace
}  // namespace ergbd::frames
