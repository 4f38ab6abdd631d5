#include "ergbd/ros/topics_sink.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ergbd::ros {
namespace {

std::int64_t host_now_ns(std::chrono::steady_clock::time_point arrived) {
    // The arrival on the steady clock, moved to the wall clock's epoch.
    const auto wall = std::chrono::system_clock::now() - (std::chrono::steady_clock::now() - arrived);
    return std::chrono::duration_cast<std::chrono::nanoseconds>(wall.time_since_epoch()).count();
}

}  // namespace

TopicsSink::TopicsSink(Outlet& outlet, const rig::Rig& rig, TopicsOptions options)
    : outlet_(outlet),
      rig_(rig),
      options_(std::move(options)),
      frame_rate_hz_(options_.frame_rate_hz),
      events_(options_.events),
      tagged_(options_.tagged),
      points_(options_.points),
      packeter_(options_.packets) {
    check_camera_name(options_.names.camera);
}

void TopicsSink::take_events(const EventBatch& batch, std::chrono::steady_clock::time_point arrived) {
    if (batch.cd.empty() && batch.triggers.empty()) return;
    timestamp_us first = std::numeric_limits<timestamp_us>::max(), last = std::numeric_limits<timestamp_us>::min();
    if (!batch.cd.empty()) {
        first = batch.cd.front().t;
        last = batch.cd.back().t;
    }
    if (!batch.triggers.empty()) {
        first = std::min(first, batch.triggers.front().t);
        last = std::max(last, batch.triggers.back().t);
    }
    clock_.observe(last, host_now_ns(arrived), options_.follow_clock);
    last_t_ = last;
    if (!statics_written_) {  // before everything else, stamped as the first event
        outlet_.write(std::string(kTfStatic), stamp(first), static_transforms(rig_, options_.names, stamp(first)));
        ++messages_;  // always: a latched topic keeps it for whoever subscribes later
        statics_written_ = true;
    }
    if (events_ && outlet_.wanted(topic(topic::kEvents))) {
        packeter_.add(batch, [this](EventPacketBytes&& p) { publish_packet(std::move(p)); });
    }
}

void TopicsSink::publish_packet(EventPacketBytes&& packet) {
    const ::ros::Time t = stamp(packet.first_t);
    const Geometry geometry{rig_.camera.width, rig_.camera.height};
    const std::uint64_t seq = packet_seq_++;  // counted whether sent or not: a subscriber sees what it missed
    publish(topic::kEvents, t,
            [&] { return event_packet(std::move(packet), geometry, seq, header(options_.names.optical_frame(), t)); });
}

template <class Make>
void TopicsSink::publish(std::string_view leaf, const ::ros::Time& stamp, Make make) {
    const std::string name = leaf.starts_with('/') ? std::string(leaf) : topic(leaf);
    if (!outlet_.wanted(name)) return;
    outlet_.write(name, stamp, make());
    ++messages_;
}

void TopicsSink::publish_frame(const frames::Frame& frame) {
    const ::ros::Time t = stamp(frame.end);
    const msg::Header h = header(options_.names.optical_frame(), t);
    const auto info = [&] { return camera_info(rig_.camera, h); };
    std::optional<msg::Image> depth;
    const auto depth_once = [&] {
        if (!depth) depth = depth_image(frame, h);
        return *depth;
    };
    publish(topic::kDepth, t, depth_once);
    publish(topic::kDepthInfo, t, info);
    publish(topic::kAlignedDepth, t, depth_once);
    publish(topic::kColour, t, [&] { return colour_image(frame, h); });
    publish(topic::kColourInfo, t, info);
    if (points_) publish(topic::kPoints, t, [&] { return frame_cloud(frame, h); });
    if (options_.temporal) publish(topic::kTemporal, t, [&] { return temporal_image(frame, h); });
    publish(topic::kTimeReference, t, [&] {
        msg::TimeReference ref;
        ref.header = h;
        ref.time_ref = ros_time(frame.end * 1000);
        ref.source = "sensor";
        return ref;
    });
}

void TopicsSink::publish_tagged_scan() {
    if (scan_events_.empty()) return;
    const timestamp_us t0 = scan_events_.front().t;
    const ::ros::Time t = stamp(t0);
    publish(topic::kTagged, t,
            [&] { return tagged_cloud(scan_events_, scan_colour_, t0, header(options_.names.optical_frame(), t)); });
    scan_events_.clear();
}

void TopicsSink::take(const live::Output& output) {
    if (tagged_ && outlet_.wanted(topic(topic::kTagged))) {
        if (!output.colour.empty()) scan_colour_ = output.colour;
        for (const tag::TaggedEvent& e : output.tagged) {
            if (e.outcome != tag::Outcome::Depth && e.outcome != tag::Outcome::Colour) continue;
            if (!scan_events_.empty() && e.scan != scan_events_.front().scan) publish_tagged_scan();
            scan_events_.push_back(e);
        }
        if (output.at_end) publish_tagged_scan();
    } else {
        scan_events_.clear();  // nobody wants them: none kept, none sent stale later
    }
    for (const frames::Frame& frame : output.frames) {
        const double rate_hz = frame_rate_hz_;
        const double period_us = rate_hz > 0 ? 1e6 / rate_hz : 0;
        if (last_frame_t_ && static_cast<double>(frame.end - *last_frame_t_) < period_us) continue;
        last_frame_t_ = frame.end;
        publish_frame(frame);
    }
}

void TopicsSink::take_status(const live::Status& status) {
    if (!clock_.started()) return;  // no event yet: nothing to stamp it with
    const ::ros::Time t = stamp(last_t_);
    const live::Status before = last_status_.value_or(live::Status{});
    publish(kDiagnostics, t, [&] { return diagnostics(status, before, options_.names, t); });
    publish(topic::kEventsRate, t, [&] {
        msg::UInt32 rate;
        rate.data = static_cast<std::uint32_t>(std::llround(1e-3 * status.events_in_per_s));
        return rate;
    });
    last_status_ = status;
}

void TopicsSink::finish(const live::RunReport& /*report*/) {
    packeter_.flush([this](EventPacketBytes&& p) { publish_packet(std::move(p)); });
    outlet_.close();
}

}  // namespace ergbd::ros
