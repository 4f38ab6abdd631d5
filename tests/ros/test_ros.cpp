// The ros stage against independent values: the upstream message's MD5, events decoded back by the project's EVT
// 3.0 reader, a plane at a known depth, the rig's pose, bags read back by rosbag_storage's own reader.

#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <cmath>
#include <cstring>

#include "ergbd/io/errors.hpp"
#include "ergbd/io/random_events.hpp"
#include "ergbd/io/reader.hpp"
#include "ergbd/ros/bag_outlet.hpp"
#include "ergbd/ros/messages.hpp"
#include "ergbd/ros/time_keeper.hpp"
#include "test_support.hpp"

namespace ergbd::ros {
namespace {

Recording decode(const std::vector<std::uint8_t>& words) {
    ReaderOptions options;
    options.format = EventFormat::Evt3;
    options.geometry = Geometry{640, 480};
    auto reader = open_memory_reader(std::span<const std::uint8_t>(words), "<packets>", options);
    return read_all(*reader);
}

EventBatch random_stream(std::size_t events) {
    RandomEventsOptions options;
    options.start_t = 17'000'000;  // past the EVT 3.0 counter's first wrap (2^24 us)
    options.mean_gap_us = 10;
    options.trigger_period_us = 700;
    return random_events(options, events);
}

TEST(EventPacketMessage, HasTheUpstreamDefinitionsMd5) {
    // genmsg's MD5 of ros-event-camera/event_camera_msgs' msg_ros1/EventPacket.msg: what its tools check.
    EXPECT_STREQ(::ros::message_traits::md5sum<msg::EventPacket>(), "8a6101b351a64529ac77bd8b71074e52");
    EXPECT_STREQ(::ros::message_traits::datatype<msg::EventPacket>(), "event_camera_msgs/EventPacket");
}

TEST(EventPackets, SpanAMillisecondAndTogetherDecodeToTheEventsExactly) {
    const EventBatch stream = random_stream(200'000);
    EventPacketer packeter;
    std::vector<EventPacketBytes> packets;
    // In uneven batches, as a source gives them.
    std::size_t i = 0, k = 0;
    for (std::size_t n = 1000; i < stream.cd.size(); n = n * 7 % 9973 + 500) {
        EventBatch b;
        const std::size_t end = std::min(stream.cd.size(), i + n);
        b.cd.assign(stream.cd.begin() + static_cast<std::ptrdiff_t>(i),
                    stream.cd.begin() + static_cast<std::ptrdiff_t>(end));
        while (k < stream.triggers.size() && stream.triggers[k].t <= b.cd.back().t)
            b.triggers.push_back(stream.triggers[k++]);
        packeter.add(b, [&](EventPacketBytes&& p) { packets.push_back(std::move(p)); });
        i = end;
    }
    packeter.flush([&](EventPacketBytes&& p) { packets.push_back(std::move(p)); });
    ASSERT_GT(packets.size(), 10u);
    std::vector<std::uint8_t> all;
    std::uint64_t events = 0;
    for (const auto& p : packets) {
        EXPECT_LT(p.last_t - p.first_t, 1000);
        all.insert(all.end(), p.words.begin(), p.words.end());
        events += p.events;
    }
    const Recording r = decode(all);
    EXPECT_EQ(events, stream.cd.size() + k);
    ASSERT_EQ(r.cd.size(), stream.cd.size());
    EXPECT_TRUE(std::equal(r.cd.begin(), r.cd.end(), stream.cd.begin()));
    ASSERT_EQ(r.triggers.size(), k);
    EXPECT_TRUE(std::equal(r.triggers.begin(), r.triggers.end(), stream.triggers.begin()));
}

TEST(EventPackets, EachDecodesAloneToItsOwnEventsBarTheCounterWraps) {
    const EventBatch stream = random_stream(50'000);
    EventPacketer packeter;
    std::vector<EventPacketBytes> packets;
    packeter.add(stream, [&](EventPacketBytes&& p) { packets.push_back(std::move(p)); });
    packeter.flush([&](EventPacketBytes&& p) { packets.push_back(std::move(p)); });
    constexpr timestamp_us kLoop = timestamp_us{1} << 24;
    std::size_t at = 0;
    for (const auto& p : packets) {
        const Recording r = decode(p.words);
        ASSERT_FALSE(r.cd.empty());
        for (const EventCD& e : r.cd) {
            const EventCD& want = stream.cd[at++];
            ASSERT_EQ(e.x, want.x);
            ASSERT_EQ(e.y, want.y);
            ASSERT_EQ(e.p, want.p);
            ASSERT_EQ(e.t % kLoop, want.t % kLoop);  // a packet alone cannot know the wraps before it
        }
    }
    EXPECT_EQ(at, stream.cd.size());
}

TEST(EventPackets, CloseNearTheirByteLimit) {
    const EventBatch stream = random_stream(100'000);
    EventPacketer packeter({.span_us = 1'000'000, .bytes = 20'000});
    std::vector<EventPacketBytes> packets;
    packeter.add(stream, [&](EventPacketBytes&& p) { packets.push_back(std::move(p)); });
    packeter.flush([&](EventPacketBytes&& p) { packets.push_back(std::move(p)); });
    ASSERT_GT(packets.size(), 3u);
    for (std::size_t n = 0; n + 1 < packets.size(); ++n) {
        EXPECT_GE(packets[n].words.size(), 20'000u);
        EXPECT_LT(packets[n].words.size(), 20'000u + 4096 * 6);  // at most one piece past it
    }
}

frames::Frame plane_frame(const rig::Intrinsics& camera, float z_mm) {
    cv::Mat1f depth(camera.height, camera.width, 0.0f);
    cv::Mat3f points(camera.height, camera.width, cv::Vec3f(0, 0, 0));
    cv::Mat3f colour(camera.height, camera.width, cv::Vec3f(-1, -1, -1));
    for (int y = 100; y < 200; ++y) {
        for (int x = 50; x < 250; ++x) {
            const Eigen::Vector3d ray = camera.ray(x, y);
            depth(y, x) = z_mm;
            points(y, x) = cv::Vec3f(static_cast<float>(ray.x() * z_mm), static_cast<float>(ray.y() * z_mm), z_mm);
            colour(y, x) = cv::Vec3f(1, 0, 0);  // pure red: sRGB 255, 0, 0
        }
    }
    frames::Frame f;
    f.depth = depth;
    f.points = points;
    f.colour = colour;
    return f;
}

TEST(Messages, APlaneAtAKnownDepthInTheDepthCamerasConventions) {
    const rig::Rig rig = rig::default_rig();
    const frames::Frame f = plane_frame(rig.camera, 600.4f);
    const msg::Header h = header("cam_optical_frame", ::ros::Time(5, 0));
    const msg::Image depth = depth_image(f, h);
    ASSERT_EQ(depth.encoding, "16UC1");
    ASSERT_EQ(depth.step, 2u * depth.width);
    auto mm = [&](int x, int y) {
        std::uint16_t v = 0;
        std::memcpy(&v, &depth.data[static_cast<std::size_t>(y) * depth.step + 2 * static_cast<std::size_t>(x)], 2);
        return v;
    };
    EXPECT_EQ(mm(60, 150), 600);
    EXPECT_EQ(mm(10, 10), 0);

    const msg::Image colour = colour_image(f, h);
    ASSERT_EQ(colour.encoding, "rgb8");
    const std::size_t at = 150 * colour.step + 60 * 3;
    EXPECT_EQ(colour.data[at], 255);
    EXPECT_EQ(colour.data[at + 1], 0);
    EXPECT_EQ(colour.data[at + 2], 0);

    const msg::PointCloud2 cloud = frame_cloud(f, h);
    ASSERT_EQ(cloud.width, 100u * 200u);
    ASSERT_EQ(cloud.fields.size(), 4u);
    EXPECT_EQ(cloud.fields[3].name, "rgb");
    for (std::size_t n = 0; n < cloud.width; n += 997) {
        float xyz[3];
        std::uint32_t rgb = 0;
        std::memcpy(xyz, &cloud.data[n * cloud.point_step], 12);
        std::memcpy(&rgb, &cloud.data[n * cloud.point_step + 12], 4);
        EXPECT_NEAR(xyz[2], 0.6004, 1e-6);  // metres
        // Back through the camera: the pixel the point came from, inside the plane's rectangle.
        const Eigen::Vector2d uv = rig.camera.project(Eigen::Vector3d(xyz[0], xyz[1], xyz[2]));
        EXPECT_GE(uv.x(), 49.5);
        EXPECT_LT(uv.x(), 249.5);
        EXPECT_EQ(rgb, 0xFF0000u);
    }
}

TEST(Messages, CameraInfoIsTheRigsCamera) {
    rig::Intrinsics c;
    c.width = 640;
    c.height = 480;
    c.fx = 500;
    c.fy = 510;
    c.cx = 320.5;
    c.cy = 240.25;
    c.dist = {0.1, -0.2, 0.001, 0.002, 0.05};
    const msg::CameraInfo info = camera_info(c, header("f", ::ros::Time(1, 0)));
    EXPECT_EQ(info.K[0], 500);
    EXPECT_EQ(info.K[2], 320.5);
    EXPECT_EQ(info.K[4], 510);
    EXPECT_EQ(info.K[5], 240.25);
    EXPECT_EQ(info.P[3], 0);
    EXPECT_EQ(info.distortion_model, "plumb_bob");
    EXPECT_EQ(std::vector<double>(info.D.begin(), info.D.end()), std::vector<double>(c.dist.begin(), c.dist.end()));
}

TEST(Messages, TheProjectorFrameSitsAtTheProjectorsCentre) {
    rig::Rig rig = rig::default_rig();
    rig.R = Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()).toRotationMatrix();
    rig.T = Eigen::Vector3d(-120, 3, 5);
    const Names names{"left"};
    const msg::TFMessage tf = static_transforms(rig, names, ::ros::Time(1, 0));
    ASSERT_EQ(tf.transforms.size(), 2u);
    const auto& link = tf.transforms[0];
    EXPECT_EQ(link.header.frame_id, "left_link");
    EXPECT_EQ(link.child_frame_id, "left_optical_frame");
    // The optical frame's z (forward) is the body's x; its x (right) is the body's -y.
    const Eigen::Quaterniond q(link.transform.rotation.w, link.transform.rotation.x, link.transform.rotation.y,
                               link.transform.rotation.z);
    EXPECT_TRUE((q * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d::UnitX(), 1e-12));
    EXPECT_TRUE((q * Eigen::Vector3d::UnitX()).isApprox(-Eigen::Vector3d::UnitY(), 1e-12));
    const auto& proj = tf.transforms[1];
    EXPECT_EQ(proj.child_frame_id, "left_projector_frame");
    // A point in the projector frame, mapped into the camera frame, must satisfy p_proj = R p_cam + T.
    const Eigen::Quaterniond qp(proj.transform.rotation.w, proj.transform.rotation.x, proj.transform.rotation.y,
                                proj.transform.rotation.z);
    const Eigen::Vector3d t(proj.transform.translation.x, proj.transform.translation.y, proj.transform.translation.z);
    const Eigen::Vector3d p_proj(0.1, -0.2, 0.9);  // m
    const Eigen::Vector3d p_cam = qp * p_proj + t;
    EXPECT_TRUE((rig.R * (1e3 * p_cam) + rig.T).isApprox(1e3 * p_proj, 1e-9));
}

TEST(Messages, ATaggedScansCloudCarriesEachEventsPixelTimeAndPoint) {
    std::vector<tag::TaggedEvent> events(3);
    events[0] = {.t = 1000,
                 .x = 5,
                 .y = 6,
                 .p = 1,
                 .pattern = 3,
                 .outcome = tag::Outcome::Depth,
                 .scan = 2,
                 .X = 10,
                 .Y = -20,
                 .Z = 600};
    events[1] = {.t = 1010, .x = 7, .y = 8, .p = 0, .pattern = 4, .outcome = tag::Outcome::Off, .scan = 2};
    events[2] = {
        .t = 1250, .x = 9, .y = 1, .p = 1, .pattern = 9, .channel = 1, .outcome = tag::Outcome::Colour, .scan = 2};
    const msg::PointCloud2 cloud = tagged_cloud(events, cv::Mat(), 1000, header("f", ::ros::Time(1, 0)));
    ASSERT_EQ(cloud.width, 2u);  // the OFF event has neither depth nor colour
    std::map<std::string, std::uint32_t> at;
    for (const auto& f : cloud.fields) at[std::string(f.name.begin(), f.name.end())] = f.offset;
    auto get = [&](std::size_t n, const std::string& field, auto value) {
        std::memcpy(&value, &cloud.data[n * cloud.point_step + at.at(field)], sizeof value);
        return value;
    };
    EXPECT_FLOAT_EQ(get(0, "z", 0.0f), 0.6f);
    EXPECT_FLOAT_EQ(get(0, "y", 0.0f), -0.02f);
    EXPECT_EQ(get(0, "u", std::uint16_t{}), 5);
    EXPECT_EQ(get(0, "pattern", std::int16_t{}), 3);
    EXPECT_EQ(get(0, "t", std::uint32_t{}), 0u);
    EXPECT_TRUE(std::isnan(get(1, "z", 0.0f)));
    EXPECT_EQ(get(1, "t", std::uint32_t{}), 250'000u);  // ns after the header's time
    EXPECT_EQ(get(1, "v", std::uint16_t{}), 1);
    EXPECT_EQ(get(1, "polarity", std::uint8_t{}), 1);
    EXPECT_EQ(cloud.point_step % 4, 0u);
}

TEST(TimeKeeper, FollowsADriftingClockAndSmoothsTheArrivalJitter) {
    TimeKeeper keeper(2.0);
    const std::int64_t host0 = 1'700'000'000'000'000'000;
    std::mt19937 rng(3);
    std::uniform_int_distribution<int> jitter_us(0, 3000);  // each batch waits 0 to 3 ms on its way
    double worst_late_s = 0;
    for (timestamp_us t = 0; t <= 60'000'000; t += 1000) {
        // The sensor's clock runs 50 ppm slow against the host's.
        const auto true_host = host0 + static_cast<std::int64_t>(static_cast<double>(t) * 1000 * (1 + 50e-6));
        keeper.observe(t, true_host + 1000 * jitter_us(rng));
        if (t > 20'000'000) {
            worst_late_s = std::max(worst_late_s, std::abs(1e-9 * static_cast<double>(keeper.host_ns(t) - true_host)));
        }
    }
    // Within the mean wait (1.5 ms) plus what the drift adds over the time constant (50 ppm x 2 s = 0.1 ms),
    // and far steadier than the 3 ms jitter.
    EXPECT_LT(worst_late_s, 2.2e-3);
    EXPECT_GT(worst_late_s, 0.8e-3);
}

TEST(TimeKeeper, ANotPacedSourceKeepsTheFirstOffset) {
    TimeKeeper keeper;
    keeper.observe(1000, 5'000'000'000, false);
    keeper.observe(2'000'000, 9'000'000'000, false);  // a replay at full speed: its times run ahead of the clock
    EXPECT_EQ(keeper.host_ns(2'000'000), 5'000'000'000 + (2'000'000 - 1000) * 1000);
}

class Bags : public test::ScratchDir {};

TEST_F(Bags, AreIndexedAndSplitEachPartWithTheTransforms) {
    const rig::Rig rig = rig::default_rig();
    BagOutlet outlet(path("run.bag"), {.split_mb = 0.05});
    TopicsOptions every_frame;
    every_frame.frame_rate_hz = 0;
    TopicsSink sink(outlet, rig, every_frame);
    const EventBatch stream = random_stream(60'000);
    sink.take_events(stream, std::chrono::steady_clock::now());
    for (int n = 0; n < 6; ++n) {
        live::Output out;
        frames::Frame f = plane_frame(rig.camera, 700.0f + 10.0f * static_cast<float>(n));
        f.start = stream.cd.front().t + 1000 * n;
        f.end = f.start + 1000;
        out.frames.push_back(f);
        sink.take(out);
    }
    sink.finish({});
    const auto parts = outlet.paths();
    ASSERT_GE(parts.size(), 2u);
    EXPECT_EQ(parts[0].filename(), "run_0.bag");
    std::uint64_t messages = 0;
    for (const auto& part : parts) {
        EXPECT_FALSE(std::filesystem::exists(part.string() + ".active"));
        rosbag::Bag bag(part.string(), rosbag::bagmode::Read);  // throws if it is not indexed
        rosbag::View view(bag);
        ::ros::Time transforms_at;
        int transforms = 0;
        for (const rosbag::MessageInstance& m : view) {
            if (m.getTopic() == "/tf_static") {
                ++transforms;
                transforms_at = m.getTime();
            }
            ++messages;
        }
        EXPECT_EQ(transforms, 1);
        EXPECT_EQ(transforms_at, view.getBeginTime());  // a part stands alone: its transforms come first
    }
    EXPECT_EQ(messages, outlet.messages() + parts.size() - 1);  // the transforms once more in each later part
}

TEST_F(Bags, APathThatCannotBeWrittenIsAFileErrorNamingIt) {
    try {
        BagOutlet outlet(path("no/such/folder/run.bag"));
        FAIL() << "no error";
    } catch (const FileError& e) {
        EXPECT_NE(std::string(e.what()).find("no/such/folder/run.bag"), std::string::npos) << e.what();
    }
}

TEST(Names, ACameraNameMustBeARosName) {
    EXPECT_NO_THROW(check_camera_name("left_2"));
    EXPECT_THROW(check_camera_name("2left"), std::invalid_argument);
    EXPECT_THROW(check_camera_name("le/ft"), std::invalid_argument);
    EXPECT_THROW(check_camera_name(""), std::invalid_argument);
}

}  // namespace
}  // namespace ergbd::ros
