// The colour response against its definition (include/ergbd/colour/response.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <span>

#include "ergbd/colour/response.hpp"
#include "ergbd/colour/srgb.hpp"

namespace ergbd::colour {
namespace {

TEST(ColourResponse, FeaturesAreTheDocumentedIndicatorsDelaysAndOffEvents) {
    PixelAnswer a;
    a.add(0, true, 24);  // red: two ON events, the first 24 us after the onset
    a.add(0, true, 420);
    a.add(1, false, 100);                                                                 // green: an OFF event only
    for (int e = 0; e < 5; ++e) a.add(2, true, 1200.0f + 10.0f * static_cast<float>(e));  // blue: five, late
    const Features f = features(a);
    const int combination = 16 * 2 + 4 * 0 + 3;  // blue's five count as "3 or more"
    for (int j = 0; j < kCountCombinations; ++j) EXPECT_EQ(f[static_cast<std::size_t>(j)], j == combination ? 1 : 0);
    ASSERT_EQ(kDelayKnots, 9);  // knots at 4, 8, 16, ... 1024 us
    const double* tail = f.data() + kCountCombinations;
    const auto channel = [&](int c) { return std::span<const double>(tail + (kDelayKnots + 1) * c, kDelayKnots + 1); };
    // Red: 24 us is log2(24 / 4) = 2.585 knots up: between the knots at 16 and 32 us, 0.585 of the way.
    for (int k = 0; k < kDelayKnots; ++k) {
        const double want = k == 2 ? 1 - (std::log2(6.0) - 2) : k == 3 ? std::log2(6.0) - 2 : 0;
        EXPECT_NEAR(channel(0)[static_cast<std::size_t>(k)], want, 1e-12) << "knot " << k;
    }
    EXPECT_EQ(channel(0)[kDelayKnots], 0);  // no OFF
    // Green: no ON event, so no delay; an OFF event.
    for (int k = 0; k < kDelayKnots; ++k) EXPECT_EQ(channel(1)[static_cast<std::size_t>(k)], 0);
    EXPECT_EQ(channel(1)[kDelayKnots], 1);
    // Blue: 1200 us is past the last knot (1024 us), which takes it whole.
    for (int k = 0; k < kDelayKnots; ++k)
        EXPECT_EQ(channel(2)[static_cast<std::size_t>(k)], k == kDelayKnots - 1 ? 1 : 0);
    EXPECT_EQ(tail[3 * (kDelayKnots + 1)], 1);  // the constant
    // The knots share each delay: their weights sum to 1 wherever it falls, and a delay on a knot is that knot's.
    for (const float us : {0.0f, 3.0f, 4.0f, 5.5f, 64.0f, 100.0f, 1023.0f, 5000.0f}) {
        PixelAnswer b;
        b.add(0, true, us);
        const Features g = features(b);
        double sum = 0;
        for (int k = 0; k < kDelayKnots; ++k) sum += g[static_cast<std::size_t>(kCountCombinations + k)];
        EXPECT_NEAR(sum, 1, 1e-12) << us << " us";
    }
    PixelAnswer on_knot;
    on_knot.add(0, true, 64);  // the knot 4 up
    EXPECT_NEAR(features(on_knot)[kCountCombinations + 4], 1, 1e-12);
}

TEST(ColourResponse, AFittedResponseIsItsMatrixTimesTheFeaturesClippedAndLinearised) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> weight(-0.4, 0.8);
    Response response;
    std::array<Features, 3> m{};
    for (auto& row : m) {
        for (double& w : row) w = weight(rng);
    }
    response.matrix = m;
    std::uniform_int_distribution<int> events(0, 6), kind(0, 2);
    std::uniform_real_distribution<float> delay(0, 1500);
    int clipped = 0, inside = 0;
    for (int trial = 0; trial < 2000; ++trial) {
        PixelAnswer a;
        for (int c = 0; c < 3; ++c) {
            for (int e = events(rng); e > 0; --e) a.add(c, kind(rng) > 0, delay(rng));
        }
        const Features f = features(a);
        const auto rgb = response.rgb(a);
        for (std::size_t c = 0; c < 3; ++c) {
            double s = 0;
            for (std::size_t j = 0; j < f.size(); ++j) s += m[c][j] * f[j];
            (s < 0 || s > 1 ? clipped : inside) += 1;
            EXPECT_NEAR(rgb[c], srgb_to_linear(std::clamp(s, 0.0, 1.0)), 1e-6) << "trial " << trial << " channel " << c;
        }
    }
    EXPECT_GT(clipped, 100);  // both sides of the clipping were tried
    EXPECT_GT(inside, 1000);
}

}  // namespace
}  // namespace ergbd::colour

namespace ergbd::colour {
namespace {

TEST(Srgb, EightBitCodesAreTheFormulasRounded) {
    // The table lookup against IEC 61966-2-1's formula, over every region of the curve and the edges.
    for (int i = -100; i <= 120'000; ++i) {
        const float v = static_cast<float>(i) / 100'000.0f;
        const auto want = static_cast<int>(std::lround(255 * linear_to_srgb(static_cast<double>(v))));
        ASSERT_EQ(linear_to_srgb(Eigen::Vector3f(v, v, v))[0], want) << v;
    }
    const cv::Mat3f image(1, 2, cv::Vec3f(0.5f, 0.2f, 0.01f));
    const cv::Vec3b bgr = to_srgb8(image)(0, 1);
    EXPECT_EQ(bgr[2], std::lround(255 * linear_to_srgb(0.5)));
    EXPECT_EQ(bgr[0], std::lround(255 * linear_to_srgb(0.01)));
}

}  // namespace
}  // namespace ergbd::colour
