#pragma once
// A live run's output as ROS topics: one sink, written to an Outlet that is a bag (bag_outlet.hpp) or a node's
// publishers (node_outlet.hpp), so that a bag holds exactly what the node publishes.
//
//     ergbd::ros::BagOutlet bag("run.bag", {});
//     ergbd::ros::TopicsSink topics(bag, rig, {});
//     ergbd::live::run(*source, rig, candidates, {&topics}, options);

#include <atomic>
#include <optional>
#include <string>

#include "ergbd/live/pipeline.hpp"
#include "ergbd/ros/messages.hpp"
#include "ergbd/ros/time_keeper.hpp"

namespace ergbd::ros {

/// Where the messages go. Called from the source's thread (events), the sinks' thread (frames) and the caller's
/// (diagnostics): an outlet is thread-safe.
class Outlet {
public:
    virtual ~Outlet() = default;
    /// A topic's name is relative to the node's namespace (a bag puts "/" before it) or global ("/tf_static").
    virtual void write(const std::string& topic, const ::ros::Time& stamp, const msg::Image& m) = 0;
    virtual void write(const std::string& topic, const ::ros::Time& stamp, const msg::CameraInfo& m) = 0;
    virtual void write(const std::string& topic, const ::ros::Time& stamp, const msg::PointCloud2& m) = 0;
    virtual void write(const std::string& topic, const ::ros::Time& stamp, const msg::TimeReference& m) = 0;
    virtual void write(const std::string& topic, const ::ros::Time& stamp, const msg::EventPacket& m) = 0;
    /// The static transforms, given once at the start: a topic keeps them for late subscribers (latched), a bag
    /// split into parts repeats them at the start of each.
    virtual void write(const std::string& topic, const ::ros::Time& stamp, const msg::TFMessage& m) = 0;
    virtual void write(const std::string& topic, const ::ros::Time& stamp, const msg::DiagnosticArray& m) = 0;
    virtual void write(const std::string& topic, const ::ros::Time& stamp, const msg::UInt32& m) = 0;
    /// Whether a message on `topic` would go anywhere (a topic nobody subscribes to costs nothing, not even the
    /// message's making).
    [[nodiscard]] virtual bool wanted(const std::string& /*topic*/) { return true; }
    /// After the last message.
    virtual void close() {}
};

/// An Outlet whose every write() is one template, Derived::put(topic, stamp, message), for the outlets that treat
/// all messages alike.
template <class Derived>
class OutletOf : public Outlet {
public:
    using Stamp = ::ros::Time;
    void write(const std::string& t, const Stamp& s, const msg::Image& m) override { self().put(t, s, m); }
    void write(const std::string& t, const Stamp& s, const msg::CameraInfo& m) override { self().put(t, s, m); }
    void write(const std::string& t, const Stamp& s, const msg::PointCloud2& m) override { self().put(t, s, m); }
    void write(const std::string& t, const Stamp& s, const msg::TimeReference& m) override { self().put(t, s, m); }
    void write(const std::string& t, const Stamp& s, const msg::EventPacket& m) override { self().put(t, s, m); }
    void write(const std::string& t, const Stamp& s, const msg::TFMessage& m) override { self().put(t, s, m); }
    void write(const std::string& t, const Stamp& s, const msg::DiagnosticArray& m) override { self().put(t, s, m); }
    void write(const std::string& t, const Stamp& s, const msg::UInt32& m) override { self().put(t, s, m); }

private:
    Derived& self() { return static_cast<Derived&>(*this); }
};

struct TopicsOptions {
    Names names;
    /// Depth, colour and clouds at most this often (sensor time; RealSense's default rate), 0: every frame (a frame
    /// per scan is ~80 Hz, 350 MB/s of messages with the tagged events). The events and the tagged events' clouds
    /// are never thinned.
    double frame_rate_hz = 30;
    bool events = true;     ///< the camera's events (event_camera_msgs/EventPacket)
    bool tagged = true;     ///< the tagged events, a cloud per scan
    bool points = true;     ///< each frame's coloured cloud
    bool temporal = false;  ///< each frame's temporal map (32-bit floats: for a viewer more than for a bag)
    PacketLimits packets;
    /// Host time follows the sensor's clock (a live or paced source); false: stamps are the host time the run
    /// started plus sensor time (a replay at full speed, the twin).
    bool follow_clock = true;
};

/// Frames to depth, colour, their camera_info and clouds, the time reference; the events to packets and their rate;
/// the tagged events to a cloud per scan; the status to /diagnostics; the rig to /tf_static at the start.
class TopicsSink final : public live::Sink {
public:
    TopicsSink(Outlet& outlet, const rig::Rig& rig, TopicsOptions options);
    [[nodiscard]] bool wants_tagged() const override { return options_.tagged; }
    [[nodiscard]] bool wants_events() const override { return true; }
    void take_events(const EventBatch& batch, std::chrono::steady_clock::time_point arrived) override;
    void take(const live::Output& output) override;
    void take_status(const live::Status& status) override;
    void finish(const live::RunReport& report) override;

    /// While it runs (from any thread): the frames' rate, and which of the optional topics are written. The tagged
    /// events can be turned on only if they were at the start (the reconstruction keeps them only then).
    void set_frame_rate_hz(double hz) { frame_rate_hz_ = hz; }
    [[nodiscard]] double frame_rate_hz() const { return frame_rate_hz_; }
    void set_topics(bool events, bool tagged, bool points) {
        events_ = events;
        tagged_ = tagged && options_.tagged;
        points_ = points;
    }

    /// Messages written so far, of all topics.
    [[nodiscard]] std::uint64_t messages() const { return messages_; }
    [[nodiscard]] const TimeKeeper& clock() const { return clock_; }

private:
    // Makes and writes a message on `leaf` (a topic under the camera, or a global one) if the outlet wants it.
    template <class Make>
    void publish(std::string_view leaf, const ::ros::Time& stamp, Make make);
    void publish_frame(const frames::Frame& frame);
    void publish_tagged_scan();
    void publish_packet(EventPacketBytes&& packet);
    [[nodiscard]] std::string topic(std::string_view leaf) const { return options_.names.relative(leaf); }
    [[nodiscard]] ::ros::Time stamp(timestamp_us sensor_us) const { return ros_time(clock_.host_ns(sensor_us)); }

    Outlet& outlet_;
    rig::Rig rig_;
    TopicsOptions options_;
    TimeKeeper clock_;
    std::atomic<double> frame_rate_hz_;
    std::atomic<bool> events_, tagged_, points_;
    std::atomic<std::uint64_t> messages_ = 0;
    std::atomic<timestamp_us> last_t_ = 0;  // the latest event's
    // The source's thread:
    EventPacketer packeter_;
    std::uint64_t packet_seq_ = 0;
    bool statics_written_ = false;
    // The sinks' thread:
    std::optional<timestamp_us> last_frame_t_;
    std::vector<tag::TaggedEvent> scan_events_;  // the scan in progress's tagged events
    cv::Mat scan_colour_;
    // The caller's thread:
    std::optional<live::Status> last_status_;
};

}  // namespace ergbd::ros
