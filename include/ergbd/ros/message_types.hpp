#pragma once
// The ROS 1 messages ergbd writes, for C++20. ROS 1's generated messages and its serialisation name their
// containers through ContainerAllocator::rebind, which std::allocator lost in C++20: the same message templates on
// an allocator that keeps it. Same fields, MD5 sums and bytes on the wire; only the C++ type differs
// (ergbd::ros::msg::Image for sensor_msgs::Image), and strings are msg::String.

#include <memory>
#include <string>
#include <string_view>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <event_camera_msgs/EventPacket.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/TimeReference.h>
#include <std_msgs/Header.h>
#include <std_msgs/UInt32.h>
#include <tf2_msgs/TFMessage.h>

namespace ergbd::ros::msg {

template <class T = void>
struct Allocator : std::allocator<T> {
    Allocator() = default;
    template <class U>
    Allocator(const Allocator<U>& /*other*/) noexcept {}  // NOLINT: converting, as std::allocator's
    template <class U>
    struct rebind {
        using other = Allocator<U>;
    };
};

using String = std::basic_string<char, std::char_traits<char>, Allocator<char>>;
[[nodiscard]] inline String string(std::string_view s) {
    return {s.begin(), s.end()};
}

using Header = std_msgs::Header_<Allocator<>>;
using UInt32 = std_msgs::UInt32_<Allocator<>>;
using Image = sensor_msgs::Image_<Allocator<>>;
using CameraInfo = sensor_msgs::CameraInfo_<Allocator<>>;
using PointField = sensor_msgs::PointField_<Allocator<>>;
using PointCloud2 = sensor_msgs::PointCloud2_<Allocator<>>;
using TimeReference = sensor_msgs::TimeReference_<Allocator<>>;
using EventPacket = event_camera_msgs::EventPacket_<Allocator<>>;
using TransformStamped = geometry_msgs::TransformStamped_<Allocator<>>;
using TFMessage = tf2_msgs::TFMessage_<Allocator<>>;
using KeyValue = diagnostic_msgs::KeyValue_<Allocator<>>;
using DiagnosticStatus = diagnostic_msgs::DiagnosticStatus_<Allocator<>>;
using DiagnosticArray = diagnostic_msgs::DiagnosticArray_<Allocator<>>;

}  // namespace ergbd::ros::msg
