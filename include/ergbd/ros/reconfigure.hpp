#pragma once
// Settings that change while the node runs, served as a dynamic_reconfigure server serves its Config, so that
// rqt_reconfigure, `rosrun dynamic_reconfigure dynparam set` and dynamic_reconfigure.client drive them: the service
// ~set_parameters, the latched topics ~parameter_descriptions and ~parameter_updates, and the values mirrored on
// the parameter server. (Debian's dynamic_reconfigure::Server is built on the messages' std::allocator types, which
// C++20 cannot instantiate; this is the same protocol on msg::Allocator.)

#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include <dynamic_reconfigure/Config.h>
#include <dynamic_reconfigure/ConfigDescription.h>
#include <dynamic_reconfigure/ReconfigureRequest.h>
#include <dynamic_reconfigure/ReconfigureResponse.h>
#include <ros/node_handle.h>

#include "ergbd/ros/message_types.hpp"

namespace ergbd::ros {

namespace msg {
using Config = dynamic_reconfigure::Config_<Allocator<>>;
using ConfigDescription = dynamic_reconfigure::ConfigDescription_<Allocator<>>;
using ReconfigureRequest = dynamic_reconfigure::ReconfigureRequest_<Allocator<>>;
using ReconfigureResponse = dynamic_reconfigure::ReconfigureResponse_<Allocator<>>;
}  // namespace msg

/// A number (or, with is_bool, a flag) the user may change while the node runs.
struct Setting {
    std::string name;
    std::string description;
    double value = 0;
    double min = 0, max = 1;
    bool is_bool = false;
};

class ReconfigureServer {
public:
    /// `changed(name, value)` for each setting a request changes, on the thread that spins the node's callbacks
    /// (an AsyncSpinner's): values come clamped to their range.
    ReconfigureServer(const ::ros::NodeHandle& private_node, std::vector<Setting> settings,
                      std::function<void(const std::string&, double)> changed);

    [[nodiscard]] double value(const std::string& name) const;

private:
    bool set(msg::ReconfigureRequest& request, msg::ReconfigureResponse& response);
    [[nodiscard]] msg::Config config(double Setting::*which) const;

    ::ros::NodeHandle node_;
    std::vector<Setting> settings_;
    std::function<void(const std::string&, double)> changed_;
    mutable std::mutex mutex_;
    ::ros::Publisher descriptions_, updates_;
    ::ros::ServiceServer service_;
};

}  // namespace ergbd::ros

// The service's traits for the requests and responses on msg::Allocator (Debian's headers give them for the
// std::allocator ones only): the same MD5 and type, so that any dynamic_reconfigure client calls it.
namespace ros::service_traits {
template <>
struct MD5Sum<ergbd::ros::msg::ReconfigureRequest> {
    static const char* value() { return "bb125d226a21982a4a98760418dc2672"; }
    static const char* value(const ergbd::ros::msg::ReconfigureRequest&) { return value(); }
};
template <>
struct DataType<ergbd::ros::msg::ReconfigureRequest> {
    static const char* value() { return "dynamic_reconfigure/Reconfigure"; }
    static const char* value(const ergbd::ros::msg::ReconfigureRequest&) { return value(); }
};
template <>
struct MD5Sum<ergbd::ros::msg::ReconfigureResponse> {
    static const char* value() { return "bb125d226a21982a4a98760418dc2672"; }
    static const char* value(const ergbd::ros::msg::ReconfigureResponse&) { return value(); }
};
template <>
struct DataType<ergbd::ros::msg::ReconfigureResponse> {
    static const char* value() { return "dynamic_reconfigure/Reconfigure"; }
    static const char* value(const ergbd::ros::msg::ReconfigureResponse&) { return value(); }
};
}  // namespace ros::service_traits
