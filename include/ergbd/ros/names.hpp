#pragma once
// The names a ROS user of the sensor sees: topics under the camera's namespace as RealSense and metavision_driver
// name theirs, and the TF frames.

#include <string>
#include <string_view>

namespace ergbd::ros {

/// The topics, relative to the camera's namespace.
namespace topic {
inline constexpr std::string_view kEvents = "events";                ///< event_camera_msgs/EventPacket, evt3
inline constexpr std::string_view kTagged = "events/tagged";         ///< sensor_msgs/PointCloud2, one per scan
inline constexpr std::string_view kEventsRate = "events_rate";       ///< std_msgs/UInt32, events per millisecond
inline constexpr std::string_view kDepth = "depth/image_rect_raw";   ///< sensor_msgs/Image 16UC1, mm, 0 none
inline constexpr std::string_view kDepthInfo = "depth/camera_info";  ///< sensor_msgs/CameraInfo
inline constexpr std::string_view kColour = "color/image_raw";       ///< sensor_msgs/Image rgb8
inline constexpr std::string_view kColourInfo = "color/camera_info";
inline constexpr std::string_view kAlignedDepth = "aligned_depth_to_color/image_raw";  ///< the same depth
inline constexpr std::string_view kPoints = "depth/color/points";     ///< sensor_msgs/PointCloud2 x, y, z, rgb
inline constexpr std::string_view kTimeReference = "time_reference";  ///< sensor_msgs/TimeReference, per frame
/// sensor_msgs/Image 32FC1: the temporal map, each pixel's depth pattern 0..1 in scan order, negative none
inline constexpr std::string_view kTemporal = "temporal/image_raw";
}  // namespace topic

/// Global topics.
inline constexpr std::string_view kDiagnostics = "/diagnostics";
inline constexpr std::string_view kTfStatic = "/tf_static";

struct Names {
    std::string camera = "ergbd";  ///< the namespace and the frames' prefix

    /// "ergbd/depth/image_rect_raw": relative, so that a node's own namespace goes in front.
    [[nodiscard]] std::string relative(std::string_view leaf) const { return camera + "/" + std::string(leaf); }
    /// "/ergbd/depth/image_rect_raw", as a bag names it.
    [[nodiscard]] std::string absolute(std::string_view leaf) const { return "/" + relative(leaf); }
    [[nodiscard]] std::string link_frame() const { return camera + "_link"; }
    /// z forward, x right, y down: depth, colour and the events share the camera's pixels, so one frame.
    [[nodiscard]] std::string optical_frame() const { return camera + "_optical_frame"; }
    /// The projector's, as an optical frame too (its z along its axis).
    [[nodiscard]] std::string projector_frame() const { return camera + "_projector_frame"; }
};

/// Throws std::invalid_argument unless `camera` is a ROS graph name's base: a letter, then letters, digits, '_'.
void check_camera_name(std::string_view camera);

}  // namespace ergbd::ros
