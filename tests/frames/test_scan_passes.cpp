// A scan's passes one at a time, on hand-made pixel states over the default rig's tables: what each decides is
// checked against what its rule says, worked out by hand.

#include <cmath>
#include <map>
#include <tuple>

#include <gtest/gtest.h>

#include "ergbd/depth/lookup.hpp"
#include "frames/scan_passes.hpp"

namespace ergbd::frames {
namespace {

const depth::DepthLookup& tables(const std::string& sequence) {
    static std::map<std::string, depth::DepthLookup> built;
    auto it = built.find(sequence);
    if (it == built.end()) {
        it = built
                 .emplace(sequence, depth::DepthLookup(rig::default_rig(),
                                                       pattern::make_sequence(pattern::parse_sequence_name(sequence))))
                 .first;
    }
    return it->second;
}

// A scan's working state for the default camera (640 x 480), every pixel untouched.
struct Scan {
    static constexpr int kWidth = 640, kHeight = 480, kWords = 10;
    std::vector<PixelScan> pixels = std::vector<PixelScan>(kWidth * kHeight);
    std::vector<std::uint64_t> bits = std::vector<std::uint64_t>(kWords * kHeight);
    PixelList touched;
    ScanVotes votes{std::vector<std::int16_t>(kWidth * kHeight, -1), std::vector<float>(kWidth* kHeight),
                    std::vector<float>(kWidth* kHeight)};

    static std::uint32_t at(int x, int y) { return static_cast<std::uint32_t>(y * kWidth + x); }
    void touch(int x, int y) { bits[static_cast<std::size_t>(y * kWords + x / 64)] |= std::uint64_t{1} << (x % 64); }
    // `count` ON events of depth pattern k at (x, y).
    void events(int x, int y, int k, int count) {
        PixelScan& px = pixels[at(x, y)];
        std::size_t slot = 0;
        while (px.k[slot] >= 0 && px.k[slot] != k) ++slot;
        px.k[slot] = static_cast<std::int16_t>(k);
        px.count[slot] = static_cast<std::uint16_t>(px.count[slot] + count);
        touch(x, y);
    }
    std::uint64_t vote_all(const depth::DepthLookup& lookup) {
        collect_touched(bits, kWords, kWidth, kHeight, touched);
        return vote(pixels, touched, 0, kHeight, lookup, votes);
    }
    std::vector<Revote> revote_all(const depth::DepthLookup& lookup) {
        std::vector<Revote> changes;
        revote(pixels, touched, 0, kHeight, lookup, votes, changes);
        return changes;
    }
};

TEST(CollectTouched, ListsTheSetBitsInRasterOrderRowByRowAndClearsThem) {
    Scan s;
    for (const auto& [x, y] : {std::pair{5, 479}, {64, 1}, {639, 0}, {63, 1}, {0, 1}}) s.touch(x, y);
    collect_touched(s.bits, Scan::kWords, Scan::kWidth, Scan::kHeight, s.touched);
    EXPECT_EQ(s.touched.index, (std::vector<std::uint32_t>{Scan::at(639, 0), Scan::at(0, 1), Scan::at(63, 1),
                                                           Scan::at(64, 1), Scan::at(5, 479)}));
    ASSERT_EQ(s.touched.row_begin.size(), 481u);
    EXPECT_EQ(s.touched.rows(0, 1).size(), 1u);
    EXPECT_EQ(s.touched.rows(1, 2).size(), 3u);
    EXPECT_EQ(s.touched.rows(2, 479).size(), 0u);
    EXPECT_EQ(s.touched.rows(0, 480).size(), 5u);
    for (const std::uint64_t w : s.bits) EXPECT_EQ(w, 0u);
}

TEST(Vote, ThePatternMostEventsNameWinsAndOnlyFarPatternsAreRejected) {
    const depth::DepthLookup& lookup = tables("M3L45");
    Scan s;
    s.events(320, 240, 20, 3);
    s.events(320, 240, 21, 1);  // the next line: a late event, not an outlier
    s.events(320, 240, 30, 2);  // far from the winner: rejected
    s.events(100, 100, 7, 1);
    EXPECT_EQ(s.vote_all(lookup), 2u);
    const std::uint32_t i = Scan::at(320, 240);
    EXPECT_EQ(s.votes.best[i], 20);
    EXPECT_EQ(s.votes.weight[i], 3.0f);
    EXPECT_EQ(s.votes.x[i], lookup.line_x(20, i));
    EXPECT_EQ(s.votes.best[Scan::at(100, 100)], 7);
    EXPECT_EQ(s.votes.best[Scan::at(321, 240)], -1);  // untouched
}

TEST(Vote, WithDotsEveryOtherPatternIsRejected) {
    const depth::DepthLookup& lookup = tables("M3D45");
    Scan s;
    s.events(320, 240, 20, 3);
    s.events(320, 240, 21, 1);  // a dot pattern's neighbour in order is not a neighbour in space
    EXPECT_EQ(s.vote_all(lookup), 1u);
}

TEST(Revote, ALinesColumnOutvotesAPixelThatNamedTheNextLine) {
    const depth::DepthLookup& lookup = tables("M3L45");
    Scan s;
    // A column of seven pixels lit by line 20, three events each; the middle one's own events say 21 (two of them)
    // and 20 (one): its column's votes for 20 (3 x 6 + 1) beat its own two for 21 (counted twice: 4).
    for (int y = 237; y <= 243; ++y) {
        if (y == 240) {
            s.events(300, y, 21, 2);
            s.events(300, y, 20, 1);
        } else {
            s.events(300, y, 20, 3);
        }
    }
    // Another column where the pixel's own pattern has the majority (31 events, counted twice, against 6 x 10):
    // it keeps it, and its neighbours keep theirs (each its own 10 twice and its others' against the 31).
    for (int y = 237; y <= 243; ++y) s.events(400, y, y == 240 ? 21 : 20, y == 240 ? 31 : 10);
    s.vote_all(lookup);
    ASSERT_EQ(s.votes.best[Scan::at(300, 240)], 21);
    const std::vector<Revote> changes = s.revote_all(lookup);
    ASSERT_EQ(changes.size(), 1u);
    EXPECT_EQ(changes[0], Revote(Scan::at(300, 240), 20));
    EXPECT_EQ(s.votes.x[Scan::at(300, 240)], lookup.line_x(20, Scan::at(300, 240)));
    EXPECT_EQ(s.votes.best[Scan::at(300, 240)], 21);  // applied by the caller, once every stripe has voted
}

TEST(RefineSubpixel, OnAPlaneTheProjectorXBecomesLinearInTheCameraU) {
    // Along one row, runs of five pixels for lines 10, 11, 12 and 13, each run with one x (what the tables give a
    // line); the runs' x lie on a line in u, x = a + b u, as on a plane. Inside the interior runs (neighbours on both
    // sides) every pixel's x must come out on that line exactly.
    const depth::DepthLookup& lookup = tables("M3L45");
    Scan s;
    const int y = 200;
    for (int run = 0; run < 4; ++run) {
        for (int x = 0; x < 5; ++x) s.events(100 + 8 * run + x, y, 10 + run, 2);
    }
    collect_touched(s.bits, Scan::kWords, Scan::kWidth, Scan::kHeight, s.touched);
    const double a = -40, b = 0.9;
    for (int run = 0; run < 4; ++run) {
        double u = 0;
        for (int x = 0; x < 5; ++x) u += lookup.rectified(Scan::at(100 + 8 * run + x, y)).x() / 5.0;
        for (int x = 0; x < 5; ++x) {
            const std::uint32_t i = Scan::at(100 + 8 * run + x, y);
            s.votes.best[i] = static_cast<std::int16_t>(10 + run);
            s.votes.weight[i] = 2;
            s.votes.x[i] = static_cast<float>(a + b * u);
        }
    }
    refine_subpixel(s.touched, 0, Scan::kHeight, lookup, s.votes);
    for (int run = 1; run <= 2; ++run) {
        for (int x = 0; x < 5; ++x) {
            const std::uint32_t i = Scan::at(100 + 8 * run + x, y);
            EXPECT_NEAR(s.votes.x[i], a + b * lookup.rectified(i).x(), 1e-3) << "run " << run << " pixel " << x;
        }
    }
}

TEST(RefineSubpixel, ADepthEdgeBetweenRunsLeavesTheirX) {
    // Two runs of neighbouring lines whose x jump by far more than their u: no plane between them.
    const depth::DepthLookup& lookup = tables("M3L45");
    Scan s;
    for (int x = 0; x < 5; ++x) {
        s.events(100 + x, 50, 10, 1);
        s.events(108 + x, 50, 11, 1);
    }
    collect_touched(s.bits, Scan::kWords, Scan::kWidth, Scan::kHeight, s.touched);
    for (int x = 0; x < 5; ++x) {
        for (const auto& [px, k, value] : {std::tuple{100 + x, 10, 50.0f}, {108 + x, 11, 400.0f}}) {
            const std::uint32_t i = Scan::at(px, 50);
            s.votes.best[i] = static_cast<std::int16_t>(k);
            s.votes.weight[i] = 1;
            s.votes.x[i] = value;
        }
    }
    refine_subpixel(s.touched, 0, Scan::kHeight, lookup, s.votes);
    for (int x = 0; x < 5; ++x) {
        EXPECT_EQ(s.votes.x[Scan::at(100 + x, 50)], 50.0f);
        EXPECT_EQ(s.votes.x[Scan::at(108 + x, 50)], 400.0f);
    }
}

TEST(Triangulate, APixelsDepthIsWhereItsRayMeetsTheProjectorsPlaneAndItsTimeItsLinesOrder) {
    const depth::DepthLookup& lookup = tables("M3L45");
    Scan s;
    s.events(320, 240, 22, 1);
    s.vote_all(lookup);
    Frame f;
    f.depth = cv::Mat(Scan::kHeight, Scan::kWidth, CV_32F, cv::Scalar(0));
    f.points = cv::Mat(Scan::kHeight, Scan::kWidth, CV_32FC3, cv::Scalar::all(0));
    f.temporal = cv::Mat(Scan::kHeight, Scan::kWidth, CV_32F, cv::Scalar(-1));
    triangulate(s.touched.index, lookup, s.votes, f);
    // Independently: the rectified depth f b / disparity along the pixel's ray.
    const std::uint32_t i = Scan::at(320, 240);
    const depth::Rectification& r = lookup.rectification();
    const Eigen::Vector2f uv = lookup.rectified(i);
    const double z_rect = r.f * r.baseline / (uv.x() - lookup.line_x(22, i));
    const Eigen::Vector3d ray =
        r.camera_to_rectified.transpose() * Eigen::Vector3d((uv.x() - r.cx) / r.f, (uv.y() - r.cy) / r.f, 1.0);
    EXPECT_NEAR(f.depth.at<float>(240, 320), z_rect * ray.z(), 0.01);
    EXPECT_NEAR(f.points.at<cv::Vec3f>(240, 320)[0], z_rect * ray.x(), 0.01);
    EXPECT_FLOAT_EQ(f.temporal.at<float>(240, 320), 22.0f / 44.0f);
    EXPECT_EQ(cv::countNonZero(f.depth), 1);
}

TEST(AverageScans, DepthIsTheMedianOfTheScansThatHaveOneAndColourTheMean) {
    const depth::DepthLookup& lookup = tables("M3L45");
    std::vector<Frame> scans(4);
    const std::array<float, 4> z{700, 690, 0, 720};  // one scan without depth at (10, 20)
    for (std::size_t k = 0; k < scans.size(); ++k) {
        Frame& f = scans[k];
        f.first_scan = f.last_scan = static_cast<std::int64_t>(k) + 5;
        f.depth = cv::Mat(Scan::kHeight, Scan::kWidth, CV_32F, cv::Scalar(0));
        f.colour = cv::Mat(Scan::kHeight, Scan::kWidth, CV_32FC3, cv::Scalar::all(-1));
        f.temporal = cv::Mat(Scan::kHeight, Scan::kWidth, CV_32F, cv::Scalar(-1));
        f.depth.at<float>(20, 10) = z[k];
        f.colour.at<cv::Vec3f>(20, 10) = k == 0 ? cv::Vec3f(0.2f, 0.4f, 0.6f) : cv::Vec3f(0.4f, 0.0f, 0.2f);
        f.rejected = k;
    }
    const Frame f = average_scans(scans, lookup);
    EXPECT_EQ(f.first_scan, 5);
    EXPECT_EQ(f.last_scan, 8);
    EXPECT_EQ(f.rejected, 0u + 1 + 2 + 3);
    EXPECT_FLOAT_EQ(f.depth.at<float>(20, 10), 700.0f);  // the median of 690, 700, 720
    const cv::Vec3f c = f.colour.at<cv::Vec3f>(20, 10);
    EXPECT_NEAR(c[0], (0.2 + 3 * 0.4) / 4, 1e-6);
    EXPECT_NEAR(c[2], (0.6 + 3 * 0.2) / 4, 1e-6);
    // The point lies on the pixel's ray at that depth.
    const Eigen::Vector3f ray = lookup.ray(lookup.rectified(Scan::at(10, 20)));
    EXPECT_NEAR(f.points.at<cv::Vec3f>(20, 10)[0], 700.0f * ray.x() / ray.z(), 1e-3);
    scans[2].depth.at<float>(20, 10) = 710;  // four depths: the mean of the middle two
    EXPECT_FLOAT_EQ(average_scans(scans, lookup).depth.at<float>(20, 10), 705.0f);
}

}  // namespace
}  // namespace ergbd::frames
