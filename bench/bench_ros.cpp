// The ROS output's cost: the events into EventPacket payloads (beside the plain EVT 3.0 encoder, the baseline, in the
// same run), a frame's messages, a scan's tagged-event cloud, and writing them into an LZ4 bag.
//
//     make bench BENCH_ARGS='--benchmark_filter=Ros'

#include <filesystem>

#include <benchmark/benchmark.h>

#include "ergbd/io/random_events.hpp"
#include "ergbd/ros/bag_outlet.hpp"

namespace {

using namespace ergbd;
namespace er = ergbd::ros;  // beside ROS's own ::ros

const EventBatch& events() {
    static const EventBatch batch = [] {
        RandomEventsOptions o;
        o.mean_gap_us = 0.1;  // ~15 Mev/s, the default scene's rate
        o.trigger_period_us = 500;
        return random_events(o, 2'000'000);
    }();
    return batch;
}

// A frame of the default scene's size: depth and colour on 300,000 of its 307,200 pixels.
frames::Frame full_frame() {
    const rig::Rig rig = rig::default_rig();
    cv::Mat1f depth(rig.camera.height, rig.camera.width, 0.0f);
    cv::Mat3f points(depth.size(), cv::Vec3f(0, 0, 0)), colour(depth.size(), cv::Vec3f(-1, -1, -1));
    for (int y = 0; y < depth.rows; ++y) {
        for (int x = 0; x < depth.cols; ++x) {
            if ((x + y) % 43 == 0) continue;
            const float z = 600.0f + static_cast<float>(x % 50);
            depth(y, x) = z;
            points(y, x) = cv::Vec3f(static_cast<float>(x - 320) * z / 500, static_cast<float>(y - 240) * z / 500, z);
            colour(y, x) = cv::Vec3f(0.2f, 0.5f, static_cast<float>(y) / 480.0f);
        }
    }
    frames::Frame f;
    f.depth = depth;
    f.points = points;
    f.colour = colour;
    return f;
}

void BM_RosEventPackets(benchmark::State& state) {
    const EventBatch& batch = events();
    for (auto _ : state) {
        er::EventPacketer packeter;
        std::size_t bytes = 0;
        packeter.add(batch, [&](er::EventPacketBytes&& p) { bytes += p.words.size(); });
        packeter.flush([&](er::EventPacketBytes&& p) { bytes += p.words.size(); });
        benchmark::DoNotOptimize(bytes);
    }
    state.counters["Mev/s"] =
        benchmark::Counter(static_cast<double>(batch.cd.size()) * 1e-6, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_RosEventPackets)->Unit(benchmark::kMillisecond);

// The baseline: the same events through the EVT 3.0 encoder in one go, as `ergbd convert` writes them.
void BM_RosEventPacketsBaselineEncoder(benchmark::State& state) {
    const EventBatch& batch = events();
    for (auto _ : state) {
        raw::evt3::Encoder encoder;
        std::vector<std::uint8_t> out;
        encoder.encode(batch.cd, batch.triggers, out);
        benchmark::DoNotOptimize(out.data());
    }
    state.counters["Mev/s"] =
        benchmark::Counter(static_cast<double>(batch.cd.size()) * 1e-6, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_RosEventPacketsBaselineEncoder)->Unit(benchmark::kMillisecond);

void BM_RosFrameMessages(benchmark::State& state) {
    const frames::Frame f = full_frame();
    const rig::Rig rig = rig::default_rig();
    for (auto _ : state) {
        const auto h = er::header("ergbd_optical_frame", ::ros::Time(1, 0));
        benchmark::DoNotOptimize(er::depth_image(f, h).data.data());
        benchmark::DoNotOptimize(er::colour_image(f, h).data.data());
        benchmark::DoNotOptimize(er::camera_info(rig.camera, h).K.data());
        benchmark::DoNotOptimize(er::frame_cloud(f, h).data.data());
    }
    state.counters["frames/s"] = benchmark::Counter(1, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_RosFrameMessages)->Unit(benchmark::kMillisecond);

void BM_RosTaggedCloud(benchmark::State& state) {
    // A scan of the default scene: ~170,000 events with a depth or a colour.
    const EventBatch& batch = events();
    std::vector<tag::TaggedEvent> tagged(170'000);
    for (std::size_t i = 0; i < tagged.size(); ++i) {
        const EventCD& e = batch.cd[i];
        tagged[i] = {.t = e.t,
                     .x = e.x,
                     .y = e.y,
                     .p = e.p,
                     .pattern = 5,
                     .outcome = tag::Outcome::Depth,
                     .scan = 1,
                     .X = 10,
                     .Y = 20,
                     .Z = 600};
    }
    const cv::Mat colour = full_frame().colour;
    for (auto _ : state) {
        const auto cloud = er::tagged_cloud(tagged, colour, tagged.front().t, er::header("f", ::ros::Time(1, 0)));
        benchmark::DoNotOptimize(cloud.data.data());
    }
    state.counters["Mev/s"] =
        benchmark::Counter(static_cast<double>(tagged.size()) * 1e-6, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_RosTaggedCloud)->Unit(benchmark::kMillisecond);

// A frame's messages (depth twice, colour, two camera_info, the cloud) into an LZ4 bag.
void BM_RosBagWrite(benchmark::State& state) {
    const frames::Frame f = full_frame();
    const rig::Rig rig = rig::default_rig();
    const auto h = er::header("ergbd_optical_frame", ::ros::Time(1, 0));
    const auto depth = er::depth_image(f, h);
    const auto colour = er::colour_image(f, h);
    const auto info = er::camera_info(rig.camera, h);
    const auto cloud = er::frame_cloud(f, h);
    const double bytes = static_cast<double>(2 * depth.data.size() + colour.data.size() + cloud.data.size());
    const auto path = std::filesystem::temp_directory_path() / "ergbd_bench_ros.bag";
    std::uint32_t n = 0;
    {
        er::BagOutlet bag(path, {.reorder_s = 0});
        for (auto _ : state) {
            const ::ros::Time t(1, ++n * 1000);
            bag.write("depth", t, depth);
            bag.write("aligned", t, depth);
            bag.write("colour", t, colour);
            bag.write("info", t, info);
            bag.write("points", t, cloud);
        }
    }
    std::filesystem::remove(path);
    state.counters["MB/s"] = benchmark::Counter(bytes * 1e-6, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_RosBagWrite)->Unit(benchmark::kMillisecond);

}  // namespace
