// End to end: the simulator's recordings reconstructed and compared with their exact ground truth.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "ergbd/eval/depth_metrics.hpp"
#include "ergbd/frames/persistent_colour.hpp"
#include "ergbd/reconstruct/candidates.hpp"
#include "ergbd/reconstruct/reconstructor.hpp"
#include "ergbd/sim/simulate.hpp"
#include "test_support.hpp"

namespace ergbd::reconstruct {
namespace {

struct Simulated {
    std::vector<EventBatch> batches;
    sim::GroundTruth truth;
    pattern::Sequence sequence;
    rig::Rig rig = rig::default_rig();
};

Simulated simulate(const std::string& scene, double depth, const std::string& sequence, double duration_s,
                   const sim::SensorModel& sensor = {}) {
    Simulated out;
    out.sequence = pattern::make_sequence(pattern::parse_sequence_name(sequence));
    sim::SimulationOptions o;
    o.duration_s = duration_s;
    o.sensor = sensor;
    sim::Simulator s(sim::builtin_scene(scene, depth), out.rig, out.sequence, o);
    EventBatch b;
    while (s.next(b)) out.batches.push_back(b);
    out.truth = s.ground_truth();
    return out;
}

// Reconstructed from what a real rig gives: the events and triggers, every sequence the project names (the triggers
// must say which), a calibrated rig (not the simulator's true one), the latency found in the events.
std::vector<frames::Frame> reconstruct(const Simulated& sim, ReconstructOptions options = {}, std::size_t split = 0,
                                       const std::vector<pattern::Sequence>& candidates = test::every_sequence()) {
    Reconstructor rec(test::calibrated_rig(), candidates, options);
    std::vector<frames::Frame> frames;
    for (const EventBatch& b : sim.batches) {
        if (split == 0) {
            rec.push(b);
        } else {
            // The same stream cut into small batches: CD events in pieces, each piece's triggers with it.
            std::size_t t = 0;
            for (std::size_t i = 0; i < b.cd.size(); i += split) {
                EventBatch piece;
                piece.cd.assign(b.cd.begin() + static_cast<long>(i),
                                b.cd.begin() + static_cast<long>(std::min(b.cd.size(), i + split)));
                while (t < b.triggers.size() && b.triggers[t].t <= piece.cd.back().t)
                    piece.triggers.push_back(b.triggers[t++]);
                rec.push(piece);
            }
            EventBatch rest;
            rest.triggers.assign(b.triggers.begin() + static_cast<long>(t), b.triggers.end());
            rec.push(rest);
        }
        for (auto& f : rec.take_frames()) frames.push_back(std::move(f));
    }
    rec.finish();
    for (auto& f : rec.take_frames()) frames.push_back(std::move(f));
    return frames;
}

eval::GroundTruth truth_of(const sim::GroundTruth& t) {
    eval::GroundTruth gt;
    gt.depth = t.depth.clone();
    gt.lit = t.depth_pattern > 0;
    gt.lit.setTo(0, t.depth <= 0);
    gt.visible = t.visible;
    return gt;
}

// The floors for one scan: RMSE at most 1% of the mean depth, ESL fill rate at least 85%, completeness at
// least 95% (less where a test says why).
void expect_depth_floors(const eval::DepthMetrics& m, double completeness = 0.95) {
    EXPECT_LE(m.rmse_mm, 0.01 * m.mean_gt_mm);
    EXPECT_GE(m.fill_rate, 0.85);
    EXPECT_GE(m.completeness, completeness);
}

// The second scan: the first one's pixels start at rest.
template <class Frames>
const frames::Frame& second_scan(const Frames& frames) {
    for (const auto& f : frames) {
        if (f.last_scan == 1) return f;
    }
    throw std::runtime_error("no second scan");
}

class Plane : public ::testing::Test {
protected:
    static void SetUpTestSuite() { plane_ = new Simulated(simulate("plane", 700, "M3L45", 0.026)); }
    static void TearDownTestSuite() {
        delete plane_;
        plane_ = nullptr;
    }
    static Simulated* plane_;
};
Simulated* Plane::plane_ = nullptr;

TEST_F(Plane, OneScanMeetsTheDepthFloorsAtAKnownDepth) {
    const auto frames = reconstruct(*plane_);
    const auto& f = second_scan(frames);
    const auto gt = truth_of(plane_->truth);
    const auto m = eval::compare_depth(gt, f.depth);
    EXPECT_NEAR(m.mean_gt_mm, 700.0, 1e-3);  // the plane is where the scene put it
    expect_depth_floors(m);
    // Unbiased: the estimates' mean is the plane's depth.
    double sum = 0;
    std::size_t n = 0;
    for (auto it = f.depth.begin<float>(); it != f.depth.end<float>(); ++it) {
        if (*it > 0) {
            sum += *it;
            ++n;
        }
    }
    EXPECT_NEAR(sum / static_cast<double>(n), 700.0, 1.0);
}

TEST_F(Plane, SubpixelRefinementCutsTheRmseByAtLeastThirtyPercent) {
    ReconstructOptions integer;
    integer.frames.subpixel = false;
    const auto gt = truth_of(plane_->truth);
    const auto refined = eval::compare_depth(gt, second_scan(reconstruct(*plane_)).depth);
    const auto plain = eval::compare_depth(gt, second_scan(reconstruct(*plane_, integer)).depth);
    EXPECT_LE(refined.rmse_mm, 0.7 * plain.rmse_mm) << refined.rmse_mm << " vs " << plain.rmse_mm;
}

TEST_F(Plane, RawFramesKeepEveryLitPixelAtItsLinesDepth) {
    // The paper's frames: no neighbours' votes, no filter, no refinement. Nothing is dropped, so at least the
    // refined frame's pixels have a depth; each is its line's centre, so the typical error is within half a line's
    // width of disparity (a native column is 2 projector units, each Z^2 / (f B) of depth), and the RMSE, with every
    // event that named a neighbouring line left in, well above the refined one's.
    ReconstructOptions raw;
    raw.frames.raw = true;
    const auto gt = truth_of(plane_->truth);
    const auto refined = eval::compare_depth(gt, second_scan(reconstruct(*plane_)).depth);
    const auto plain = eval::compare_depth(gt, second_scan(reconstruct(*plane_, raw)).depth);
    EXPECT_GE(plain.completeness, refined.completeness);
    const rig::Rig& rig = plane_->rig;
    const double per_unit_mm = 700.0 * 700.0 / (rig.projector.fx * rig.baseline_mm());
    const double half_line_units = plane_->sequence.lines.front().width;  // (2 x width) / 2
    EXPECT_LE(plain.median_abs_mm, half_line_units * per_unit_mm);
    EXPECT_GT(plain.rmse_mm, 3 * refined.rmse_mm);  // measured: 39.8 against 1.32 mm
}

TEST_F(Plane, SmallBatchesGiveExactlyTheSameFrames) {
    const auto whole = reconstruct(*plane_);
    const auto pieces = reconstruct(*plane_, {}, 777);
    ASSERT_EQ(whole.size(), pieces.size());
    for (std::size_t i = 0; i < whole.size(); ++i) {
        EXPECT_EQ(cv::norm(whole[i].depth, pieces[i].depth, cv::NORM_INF), 0.0) << "frame " << i;
    }
}

TEST_F(Plane, AScanGivenAgainStartsAfreshAndTouchesOnlyItsOwnPixels) {
    // The second scan's tagged events, then the same scan number again with only the left half's events: the second
    // frame has the plane's depth on the left half and nothing on the right (no state is left from the first).
    ReconstructOptions o;
    o.keep_tagged = true;
    Reconstructor rec(plane_->rig, {plane_->sequence}, o);
    std::vector<tag::TaggedEvent> scan;
    for (const EventBatch& b : plane_->batches) {
        rec.push(b);
        for (const auto& te : rec.tagged()) {
            if (te.scan == 1) scan.push_back(te);
        }
    }
    ASSERT_GT(scan.size(), 10000u);
    std::vector<tag::TaggedEvent> left;
    for (const auto& te : scan) {
        if (te.x < 320) left.push_back(te);
    }
    frames::ScanAccumulator acc(std::make_shared<depth::Lookups>(plane_->rig, std::vector{plane_->sequence}));
    acc.add(scan);
    acc.finish();
    acc.add(left);
    acc.finish();
    const std::vector<frames::Frame> made = acc.take_frames();
    ASSERT_EQ(made.size(), 2u);
    const cv::Mat1f whole = made.front().depth, half = made.back().depth;
    const auto lit_and_near = [](const cv::Mat1f& depth, int x0, int x1) {
        int lit = 0, near = 0;
        for (int y = 0; y < depth.rows; ++y) {
            for (int x = x0; x < x1; ++x) {
                lit += depth(y, x) > 0;
                near += std::abs(depth(y, x) - 700.0f) < 7.0f;  // within 1% of the plane
            }
        }
        return std::pair{lit, near};
    };
    const auto [whole_right, whole_right_near] = lit_and_near(whole, 320, whole.cols);
    const auto [half_left, half_left_near] = lit_and_near(half, 0, 320);
    const auto [half_right, half_right_near] = lit_and_near(half, 320, half.cols);
    EXPECT_GT(whole_right, 10000);  // the first frame has the right half
    EXPECT_EQ(half_right, 0);       // the second has none of it
    EXPECT_GT(half_left, 10000);
    EXPECT_GE(half_left_near, 0.95 * half_left);
}

TEST_F(Plane, FramesAtAFixedRateComeAtThatRateWithTheRightDepth) {
    ReconstructOptions o;
    o.rate_hz = 2000;
    const auto frames = reconstruct(*plane_, o);
    // From the first event (~1 ms) to the end (26 ms): one frame every 500 us.
    ASSERT_GE(frames.size(), 48u);
    ASSERT_LE(frames.size(), 52u);
    const auto gt = truth_of(plane_->truth);
    for (std::size_t i = 1; i < frames.size(); ++i) EXPECT_EQ(frames[i].end - frames[i - 1].end, 500);
    // A late frame holds the last scan's worth of per-event depths: on the plane, unrefined but within the floor.
    const auto m = eval::compare_depth(gt, frames[frames.size() - 2].depth);
    EXPECT_GT(m.compared, 30000u);
    EXPECT_LE(m.rmse_mm, 0.01 * 700);
}

TEST(Reconstruct, TiltedPlaneMeetsTheDepthFloors) {
    const auto sim = simulate("tilted-plane", 600, "M3L45", 0.026);
    expect_depth_floors(eval::compare_depth(truth_of(sim.truth), second_scan(reconstruct(sim)).depth));
}

TEST(Reconstruct, DotPatternsMeetTheDepthFloorsWithoutADepthRangeAndTheirRefinementCutsTheRmse) {
    // Each dot pattern has one dot per row of dots: with the default range an event's epipolar line meets one dot.
    const auto sim = simulate("plane", 700, "M3D45", 0.026);
    const auto gt = truth_of(sim.truth);
    const auto refined = eval::compare_depth(gt, second_scan(reconstruct(sim)).depth);
    expect_depth_floors(refined);
    ReconstructOptions integer;
    integer.frames.subpixel = false;
    const auto plain = eval::compare_depth(gt, second_scan(reconstruct(sim, integer)).depth);
    EXPECT_LE(refined.rmse_mm, 0.7 * plain.rmse_mm) << refined.rmse_mm << " vs " << plain.rmse_mm;
}

TEST(Reconstruct, DotsOnDarkSpheresIgnoreTheColourFlashesBacklog) {
    // The blue sphere is dark to the camera, bright under the blue pattern: that flash's backlog drains into the
    // next scan's first dot pattern, which has a dot on every row. Those events get no depth (Outcome::Backlog).
    const auto sim = simulate("spheres", 600, "M3D45", 0.026);
    const auto m = eval::compare_depth(truth_of(sim.truth), second_scan(reconstruct(sim)).depth);
    EXPECT_LE(m.rmse_mm, 0.01 * m.mean_gt_mm);
    EXPECT_GE(m.fill_rate, 0.85);
}

TEST(Reconstruct, DotsOnTheDefaultSceneLeaveAlmostNoDepthMoreThanThreePercentOff) {
    // A dim pixel's late events name a dot of the next pattern, somewhere else on its row: a small blob alone at a
    // wrong depth, which the 5 x 5 around it cannot tell from a dot. The pixels around it at dot spacing can: 1.4%
    // of the depths were more than 3% off before the wide support (RMSE 1.3% of the mean depth), 0.2% with it.
    const auto sim = simulate("duck", 600, "M3D45", 0.026);
    const auto gt = truth_of(sim.truth);
    const cv::Mat1f depth = second_scan(reconstruct(sim)).depth;
    int estimated = 0, off = 0;
    for (int y = 0; y < depth.rows; ++y) {
        for (int x = 0; x < depth.cols; ++x) {
            const float z = depth(y, x), g = gt.depth(y, x);
            if (!(z > 0) || !(g > 0)) continue;
            ++estimated;
            off += std::abs(z - g) > 0.03f * g;
        }
    }
    ASSERT_GT(estimated, 5000);
    EXPECT_LE(off, estimated / 200) << off << " of " << estimated;
    const auto m = eval::compare_depth(gt, depth);
    EXPECT_LE(m.rmse_mm, 0.011 * m.mean_gt_mm);  // about 1%: 0.98% on 50 ms's last scan, 1.05% with seed 2
    EXPECT_GE(m.fill_rate, 0.85);
}

TEST(Reconstruct, FramesAreTheSameWhateverTheNumberOfThreads) {
    // A frame's passes run in stripes of rows on OpenCV's threads; a pixel near a stripe's edge votes and is
    // filtered with neighbours from the next one. Three threads (twelve stripes) against one (four), lines and
    // dots. (Three first: once limited to one, TBB keeps the limit.)
    const int threads = cv::getNumThreads();
    for (const char* sequence : {"M3L45", "M3D45"}) {
        const auto sim = simulate("duck", 600, sequence, 0.026);
        cv::setNumThreads(3);
        const auto three = reconstruct(sim);
        cv::setNumThreads(1);
        const auto one = reconstruct(sim);
        cv::setNumThreads(threads);
        ASSERT_EQ(one.size(), three.size());
        EXPECT_GT(cv::countNonZero(second_scan(one).depth), 5000) << sequence;
        for (std::size_t i = 0; i < one.size(); ++i) {
            for (const auto& [a, b] : {std::pair{one[i].depth, three[i].depth},
                                       {one[i].points, three[i].points},
                                       {one[i].colour, three[i].colour},
                                       {one[i].temporal, three[i].temporal}}) {
                EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0) << sequence << " frame " << i;
            }
            EXPECT_EQ(one[i].rejected, three[i].rejected);
            EXPECT_EQ(one[i].isolated, three[i].isolated);
        }
    }
}

TEST(Reconstruct, DefaultSceneMeetsTheRmseAndFillFloorsFromOneScan) {
    // The bunny, a box and a colour chart before a wall on a table, 0.5 to 0.9 m: edges, slopes, dark patches.
    // (Completeness is 91% here, short of the 95% floor: dim pixels, on the grazing table and the dark patches,
    // answer their line up to a pattern late, in the next line's window; with a dark gap they do not, below.)
    const auto sim = simulate("duck", 600, "M3L45", 0.026);
    expect_depth_floors(eval::compare_depth(truth_of(sim.truth), second_scan(reconstruct(sim)).depth), 0.88);
}

TEST(Reconstruct, WithADarkGapTheDefaultSceneMeetsEveryDepthFloorWithLinesAndWithDots) {
    // 230 us dark after each pattern (the -gap variants): a dim pixel's late answer lands in its own pattern's
    // window and gap, not in the next pattern's.
    for (const char* name : {"M3L45-gap", "M3D45-gap"}) {
        const auto sim = simulate("duck", 600, name, 0.048);
        SCOPED_TRACE(name);
        expect_depth_floors(eval::compare_depth(truth_of(sim.truth), second_scan(reconstruct(sim)).depth));
    }
}

TEST(Reconstruct, OnAThreePercentBoardOnlyADarkGapKeepsTheLinesApart) {
    // The colour checker's board reflects 3%: its pixels answer 200-450 us after their line's onset against ~200 us
    // for bright ones, one line late without a gap (+33 mm at 600 mm), in their line's gap with one.
    const auto plain = simulate("colorchecker", 600, "M3L45", 0.026);
    const auto late = eval::compare_depth(truth_of(plain.truth), second_scan(reconstruct(plain)).depth);
    EXPECT_GT(late.rmse_mm, 0.05 * late.mean_gt_mm);
    const auto gap = simulate("colorchecker", 600, "M3L45-gap", 0.048);
    expect_depth_floors(eval::compare_depth(truth_of(gap.truth), second_scan(reconstruct(gap)).depth));
}

TEST(Reconstruct, ColourMasksColourTheWholeViewInOneScanWhereSolidFlashesCannot) {
    // A grey wall filling the view, every pixel lit: a solid flash makes all of them answer within ~100 us, far more
    // than the bus reads (50 Mev/s behind a 16,384-event queue), and most answers are dropped. Sixteen masks flash
    // 1/16 of the view at a time with time to drain: one scan colours almost every pixel, with its depth as good.
    double coverage[2] = {};
    int k = 0;
    for (const char* name : {"M3L31-gap", "M3L31-masks16-gap"}) {
        SCOPED_TRACE(name);
        const pattern::Sequence seq = pattern::make_sequence(pattern::parse_sequence_name(name));
        const auto sim = simulate("plane", 700, name, 2.2 * static_cast<double>(seq.duration_us) * 1e-6);
        const auto frames = reconstruct(sim, {}, 0, {seq});
        const frames::Frame& scan = second_scan(frames);
        coverage[k++] = frames::colour_coverage(scan.colour, sim.truth.visible);
        expect_depth_floors(eval::compare_depth(truth_of(sim.truth), scan.depth));
    }
    EXPECT_LT(coverage[0], 0.3);
    EXPECT_GT(coverage[1], 0.95);
}

TEST(Reconstruct, LatencyEstimateFollowsTheSensorsLatency) {
    // Events arrive a pixel latency after their pattern's onset, and the refractory period spaces a burst's later
    // events: the estimate is where they arrive. Slowing the sensor by 100 us must move it by 100 us.
    sim::SensorModel sensor;
    sensor.readout_rate_ev_per_s = std::numeric_limits<double>::infinity();
    sensor.queue_capacity = std::numeric_limits<std::size_t>::max();
    std::vector<double> estimates;
    for (const double latency : {150.0, 250.0}) {
        sensor.latency_us = latency;
        const auto sim = simulate("plane", 700, "M3L23", 0.02, sensor);
        Reconstructor rec(test::calibrated_rig(), test::every_sequence());
        for (const auto& b : sim.batches) rec.push(b);
        rec.finish();
        ASSERT_TRUE(rec.latency().estimated);
        EXPECT_GT(rec.latency().latency_us, latency);
        EXPECT_LT(rec.latency().latency_us, latency + 80);  // ~70 us later on a bus that drops nothing
        estimates.push_back(rec.latency().latency_us);
        const auto m = eval::compare_depth(truth_of(sim.truth), second_scan(rec.take_frames()).depth);
        EXPECT_GE(m.fill_rate, 0.85) << "latency " << latency;
    }
    EXPECT_NEAR(estimates[1] - estimates[0], 100, 5);
}

TEST(Reconstruct, EveryNamedSequenceIsToldByItsTriggersAlone) {
    // Three scans of each and the next one's ID, among all of the project's names: each is found, every scan, and
    // nothing else (without the next ID, a last scan of M3L23 would still be M3L45's first 26 patterns).
    const std::vector<pattern::Sequence>& all = test::every_sequence();
    for (std::size_t c = 0; c < all.size(); ++c) {
        SCOPED_TRACE(all[c].name);
        trigger::Sequencer s(all);  // refuses candidates with the same pulses
        auto edges = all[c].trigger_edges(1000, 4);
        edges.resize(3 * 2 * all[c].patterns.size() + 2);
        for (const auto& e : edges) s.push({static_cast<std::int16_t>(e.rising), e.t, 0});
        s.finish();
        std::vector<std::uint64_t> expected(all.size(), 0);
        expected[c] = 3;
        EXPECT_EQ(s.scans_per_candidate(), expected);
    }
}

// The sensor of a matrix case: a preset and its latency, far from a Gen3's 200 us.
struct SensorCase {
    const char* preset;
    double latency_us;
};

void PrintTo(const SensorCase& k, std::ostream* out) {
    *out << k.preset << " sensor, latency " << k.latency_us << " us";
}

class RecordingAlone : public ::testing::TestWithParam<SensorCase> {};

// The ground truth's pixels beside a depth step of more than 3% (within their 3 x 3): a silhouette's edge.
cv::Mat1b depth_steps(const cv::Mat1f& depth) {
    cv::Mat1f nearest, farthest;
    cv::erode(depth, nearest, cv::Mat());
    cv::dilate(depth, farthest, cv::Mat());
    const cv::Mat steps = farthest - nearest > 0.03f * depth;
    return steps;
}

TEST_P(RecordingAlone, FindsTheSequenceAndTheLatencyAndMeetsTheDepthFloors) {
    // On the default sensor (its bus saturated by each colour flash) and the ideal one (no jitter or refractory
    // period, OFF events): each scan found to be its sequence among all of the project's; the latency where the events
    // arrive (the ideal sensor's at once; the default's 20-60 us later, the photoreceptor and the refractory period's
    // later events, and up to 140 us with a dark gap, whose window takes in dim pixels' later answers); the second
    // scan within the floors of the test above that reconstructs the same scene.
    const SensorCase k = GetParam();
    sim::SensorModel sensor = sim::SensorModel::preset(k.preset);
    sensor.latency_us = k.latency_us;
    const bool ideal = std::string(k.preset) == "ideal";
    struct Scene {
        const char* scene;
        double depth_mm;
        const char* sequence;
        double duration_s, completeness;
    };
    for (const Scene c :
         {Scene{"plane", 700, "M3L23", 0.02, 0.95}, Scene{"tilted-plane", 600, "M3L45", 0.026, 0.95},
          Scene{"plane", 700, "M3D45", 0.026, 0.95}, Scene{"duck", 600, "M3L45", 0.026, 0.88},
          Scene{"duck", 600, "M3D45-gap", 0.048, 0.95}, Scene{"colorchecker", 600, "M3L45-gap", 0.048, 0.95}}) {
        SCOPED_TRACE(std::string(c.scene) + " " + c.sequence);
        const auto sim = simulate(c.scene, c.depth_mm, c.sequence, c.duration_s, sensor);
        Reconstructor rec(test::calibrated_rig(), test::every_sequence());
        for (const auto& b : sim.batches) rec.push(b);
        rec.finish();
        const auto& all = test::every_sequence();
        const auto index = static_cast<std::size_t>(
            std::find_if(all.begin(), all.end(), [&](const auto& q) { return q.name == c.sequence; }) - all.begin());
        EXPECT_GE(rec.sequencer().counts().scans, 2u);
        EXPECT_EQ(rec.sequencer().scans_per_candidate().at(index), rec.sequencer().counts().scans);
        ASSERT_TRUE(rec.latency().estimated);
        const bool gap = std::string(c.sequence).ends_with("-gap");
        EXPECT_GE(rec.latency().latency_us, k.latency_us + (ideal ? -0.5 : 20));
        EXPECT_LE(rec.latency().latency_us, k.latency_us + (ideal ? 0.5 : gap ? 140 : 60));
        const auto gt = truth_of(sim.truth);
        const cv::Mat1f depth = second_scan(rec.take_frames()).depth;
        const auto m = eval::compare_depth(gt, depth);
        if (!(ideal && std::string(c.scene) == "duck")) {
            expect_depth_floors(m, c.completeness);
            continue;
        }
        // The ideal sensor on the duck: 1.07% (lines) and 1.32% (dots), all of it from a few dozen pixels at the
        // silhouettes, whose centre sees the background in the projector's shadow and the rest the lit foreground:
        // only the foreground's light comes, the events cannot tell. Away from the depth steps the floor holds.
        EXPECT_LE(m.rmse_mm, 0.015 * m.mean_gt_mm);
        EXPECT_GE(m.fill_rate, 0.85);
        EXPECT_GE(m.completeness, c.completeness);
        eval::GroundTruth away = gt;
        away.lit.setTo(0, depth_steps(gt.depth));
        cv::Mat1f off_steps = depth.clone();
        off_steps.setTo(0, depth_steps(gt.depth));
        EXPECT_LE(eval::compare_depth(away, off_steps).rmse_mm, 0.01 * m.mean_gt_mm);
    }
}

INSTANTIATE_TEST_SUITE_P(
    Sensors, RecordingAlone,
    ::testing::Values(SensorCase{"default", 0}, SensorCase{"default", 100}, SensorCase{"default", 400},
                      SensorCase{"default", 700}, SensorCase{"default", 1000}, SensorCase{"ideal", 0},
                      SensorCase{"ideal", 100}, SensorCase{"ideal", 400}, SensorCase{"ideal", 700}),
    [](const ::testing::TestParamInfo<SensorCase>& c) {
        return std::string(c.param.preset) + "_" + std::to_string(static_cast<int>(c.param.latency_us)) + "us";
    });

}  // namespace
}  // namespace ergbd::reconstruct
