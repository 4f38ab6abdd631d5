// ESL, the baseline: its time maps, its search against analytic geometry, its total variation.

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "ergbd/esl/esl.hpp"

namespace ergbd {
namespace {

const pattern::Sequence& m3l45() {
    static const pattern::Sequence s = pattern::make_sequence(pattern::parse_sequence_name("M3L45"));
    return s;
}

// Quantile q of the absolute depth errors against a plane at `z`, over pixels with depth.
double error_quantile(const cv::Mat1f& depth, double z, double q) {
    std::vector<double> e;
    for (int y = 0; y < depth.rows; ++y) {
        for (int x = 0; x < depth.cols; ++x) {
            if (depth(y, x) > 0) e.push_back(std::abs(depth(y, x) - z));
        }
    }
    if (e.empty()) return 1e9;
    std::sort(e.begin(), e.end());
    return e[static_cast<std::size_t>(q * static_cast<double>(e.size() - 1))];
}

TEST(EslScanOrder, DepthPatternsInOrderAndModeFourOnlyItsFirstPass) {
    const std::vector<int> order = esl::scan_order(m3l45());
    ASSERT_EQ(order.size(), m3l45().patterns.size());
    EXPECT_EQ(order.front(), -1);  // the ID
    for (int k = 0; k < 45; ++k) EXPECT_EQ(order[static_cast<std::size_t>(k + 1)], k);
    for (std::size_t p = 46; p < order.size(); ++p) EXPECT_EQ(order[p], -1);  // R, G, B

    const auto m4 = pattern::make_sequence(pattern::parse_sequence_name("M4L23"));
    const std::vector<int> o4 = esl::scan_order(m4);
    EXPECT_EQ(std::count_if(o4.begin(), o4.end(), [](int k) { return k >= 0; }), 23);
    EXPECT_EQ(o4[23], 22);  // the red pass: ID then D1R .. D23R
    EXPECT_EQ(o4[24], -1);  // D1G
}

TEST(EslTimeMap, ScalesFromTheFirstPatternsLightToTheLasts) {
    // Pixel k is lit by line k: its first event 80 us after the onset, its last 180 us after; 0 is where line 0's
    // last events arrive, 1 where line 44's do.
    const pattern::Sequence& seq = m3l45();
    std::vector<tag::TaggedEvent> events;
    const auto onset = [&](int k) { return 1000 + 270 + 235 * k; };  // ID 270 us, lines 235 us
    const auto event = [&](int pattern, std::uint16_t x, timestamp_us t) {
        tag::TaggedEvent e;
        e.t = t;
        e.x = x;
        e.y = 3;
        e.p = 1;
        e.pattern = static_cast<std::int16_t>(pattern);
        e.sequence = 0;
        e.scan = 0;
        e.outcome = tag::Outcome::Depth;
        e.since_onset = static_cast<float>(t - onset(pattern - 1));
        return e;
    };
    for (int k = 0; k < 45; ++k) {
        events.push_back(event(k + 1, static_cast<std::uint16_t>(k), onset(k) + 80));
        events.push_back(event(k + 1, static_cast<std::uint16_t>(k), onset(k) + 180));
    }
    std::sort(events.begin(), events.end(), [](const auto& a, const auto& b) { return a.t < b.t; });
    esl::TimeMapBuilder builder(64, 8, {seq});
    builder.set_latency(150);
    builder.add(events);
    builder.finish();
    ASSERT_EQ(builder.maps().size(), 1u);
    const cv::Mat1f& t = builder.maps().front().time;
    for (int k = 0; k < 45; ++k) EXPECT_NEAR(t(3, k), k / 44.0, 1e-4) << k;
    EXPECT_EQ(t(3, 50), -1.0f);
    EXPECT_EQ(t(0, 0), -1.0f);
}

class EslPlane : public ::testing::Test {
protected:
    // The camera time map a plane facing the camera at `z` would give with exact timing: each pixel takes the time
    // of the projector cell its ray meets, by analytic geometry.
    static cv::Mat1f synthetic_time_map(const rig::Rig& rig, const esl::Esl& esl, double z) {
        cv::Mat1f t(rig.camera.height, rig.camera.width, -1.0f);
        for (int y = 0; y < t.rows; ++y) {
            for (int x = 0; x < t.cols; ++x) {
                const Eigen::Vector3d p = rig.R * (rig.camera.ray(x, y) * z) + rig.T;
                const Eigen::Vector2d q = rig.projector.project(p);
                const int qx = static_cast<int>(std::floor(q.x())), qy = static_cast<int>(std::floor(q.y()));
                if (qx < 0 || qy < 0 || qx >= esl.projector_time().cols || qy >= esl.projector_time().rows) continue;
                t(y, x) = esl.projector_time()(qy, qx);
            }
        }
        return t;
    }
};

TEST_F(EslPlane, TheSearchFindsTheAnalyticDisparityOnASyntheticTimeMap) {
    const rig::Rig rig = rig::default_rig();
    const esl::Esl esl(rig, m3l45());
    const double z = 700;
    const cv::Mat1f time = synthetic_time_map(rig, esl, z);
    const cv::Mat1f init = esl.initial(time);
    ASSERT_GT(cv::countNonZero(time >= 0), 40000);
    EXPECT_GE(cv::countNonZero(init > 0), 0.99 * cv::countNonZero(time >= 0));
    // ESL-init takes the first projector position of the line in order of rising disparity: its far edge. A line
    // is 6 DMD units wide, 2.7 units a rectified pixel here: up to 2.3 px of disparity, Z^2 / (f B) mm a pixel.
    const depth::Rectification& rect = esl.lookup().rectification();
    const double mm_per_px = z * z / std::abs(rect.f * rect.baseline);
    EXPECT_LT(error_quantile(init, z, 0.5), 2.3 * mm_per_px);
    EXPECT_LT(error_quantile(init, z, 0.99), 2.6 * mm_per_px);
    // The refinement stays within one disparity step of ESL-init, by its definition.
    const cv::Mat1f refined = esl.refine(time, init);
    for (int y = 0; y < init.rows; ++y) {
        for (int x = 0; x < init.cols; ++x) {
            if (!(init(y, x) > 0) || !(refined(y, x) > 0)) continue;
            ASSERT_LE(std::abs(refined(y, x) - init(y, x)),
                      1.001 * init(y, x) * init(y, x) / std::abs(rect.f * rect.baseline))
                << x << ", " << y;
        }
    }
    EXPECT_LT(error_quantile(refined, z, 0.5), 2.3 * mm_per_px);
}

TEST(EslTotalVariation, SmoothsNoiseAndKeepsAStepAndTheHolesOut) {
    // A step from 600 to 700 mm with 5 mm noise, and a hole in the middle of the near side.
    std::mt19937 rng(3);
    std::normal_distribution<float> noise(0, 5);
    cv::Mat1f truth(60, 80, 600.0f), noisy(60, 80, 0.0f);
    truth(cv::Rect(40, 0, 40, 60)).setTo(700.0f);
    cv::Mat1b mask(60, 80, 255);
    mask(cv::Rect(10, 20, 10, 10)).setTo(0);
    for (int y = 0; y < 60; ++y) {
        for (int x = 0; x < 80; ++x) noisy(y, x) = mask(y, x) ? truth(y, x) + noise(rng) : 0.0f;
    }
    const cv::Mat1f out = esl::tv_denoise(noisy, mask, 8, 200);
    double before = 0, after = 0;
    int n = 0;
    for (int y = 0; y < 60; ++y) {
        for (int x = 0; x < 80; ++x) {
            if (!mask(y, x)) continue;
            before += std::pow(noisy(y, x) - truth(y, x), 2);
            after += std::pow(out(y, x) - truth(y, x), 2);
            ++n;
        }
    }
    EXPECT_LT(std::sqrt(after / n), 0.5 * std::sqrt(before / n));
    // The step stays a step: two pixels either side of it, the depths are within 3 mm of each side's.
    for (int y = 5; y < 55; y += 10) {
        EXPECT_NEAR(out(y, 37), 600, 3) << y;
        EXPECT_NEAR(out(y, 42), 700, 3) << y;
    }
    // Around the hole, the surface is not pulled towards 0.
    EXPECT_NEAR(out(25, 9), 600, 3);
    EXPECT_NEAR(out(25, 20), 600, 3);
}

}  // namespace
}  // namespace ergbd
