#pragma once
// The sensor's output as ROS 1 messages, in the conventions RealSense and event-camera users expect: depth in
// 16UC1 millimetres (0 none) and rgb8 colour on the event pixels' grid, their camera_info, coloured point clouds in
// metres in the optical frame, the tagged events as a cloud, the rig's static transforms, diagnostics.

#include <span>
#include <string>

#include <ros/time.h>

#include "ergbd/frames/frame.hpp"
#include "ergbd/live/pipeline.hpp"
#include "ergbd/rig/rig.hpp"
#include "ergbd/ros/event_packets.hpp"
#include "ergbd/ros/message_types.hpp"
#include "ergbd/ros/names.hpp"
#include "ergbd/tag/tagged_event.hpp"

namespace ergbd::ros {

/// Nanoseconds since the epoch as a ROS time.
[[nodiscard]] ::ros::Time ros_time(std::int64_t ns);

[[nodiscard]] msg::Header header(const std::string& frame_id, const ::ros::Time& stamp);

/// 16UC1, millimetres rounded, 0 where there is no depth (REP 118's raw form).
[[nodiscard]] msg::Image depth_image(const frames::Frame& frame, const msg::Header& header);
/// rgb8, sRGB, black where there is no colour (as colour.png).
[[nodiscard]] msg::Image colour_image(const frames::Frame& frame, const msg::Header& header);
/// 32FC1, the temporal map as the frame holds it (0..1, negative none).
[[nodiscard]] msg::Image temporal_image(const frames::Frame& frame, const msg::Header& header);
/// plumb_bob: the camera's K and distortion; R identity; P = [K | 0] (the images are not rectified further).
[[nodiscard]] msg::CameraInfo camera_info(const rig::Intrinsics& camera, const msg::Header& header);
/// Every pixel with depth: x, y, z (float32, m), rgb (a float32 holding 0x00RRGGBB; grey without colour).
/// Unordered (height 1), dense.
[[nodiscard]] msg::PointCloud2 frame_cloud(const frames::Frame& frame, const msg::Header& header);

/// A scan's tagged events with a depth or a colour: x, y, z (float32, m; NaN for a colour event), rgb (the pixel's
/// colour then, grey without), t (uint32, ns after `t0_us`, the header's time), u, v (uint16, the pixel), polarity
/// (uint8, 1 ON, 0 OFF), pattern (int16, in its sequence). `colour` is CV_32FC3 linear RGB, negative none, as
/// live::Output holds it.
[[nodiscard]] msg::PointCloud2 tagged_cloud(std::span<const tag::TaggedEvent> events, const cv::Mat& colour,
                                            timestamp_us t0_us, const msg::Header& header);

/// One EventPacket of EVT 3.0 words.
[[nodiscard]] msg::EventPacket event_packet(EventPacketBytes&& packet, const Geometry& geometry, std::uint64_t seq,
                                            const msg::Header& header);

/// link -> optical (the camera's body to its optical axes) and optical -> projector (the rig's pose), for
/// /tf_static.
[[nodiscard]] msg::TFMessage static_transforms(const rig::Rig& rig, const Names& names, const ::ros::Time& stamp);

/// The run's health for /diagnostics: WARN when scans were dropped, words came garbled or trigger pulses did not fit
/// since the status `before`, or the bus is near its ceiling; the figures as key-values.
[[nodiscard]] msg::DiagnosticArray diagnostics(const live::Status& status, const live::Status& before,
                                               const Names& names, const ::ros::Time& stamp);

}  // namespace ergbd::ros
