#pragma once
// The topics published by a ROS node (roscpp): each advertised when its first message comes, the static transforms
// latched. Needs ros::init() and a master.

#include <map>
#include <mutex>
#include <string>

#include <ros/node_handle.h>
#include <ros/publisher.h>

#include "ergbd/ros/topics_sink.hpp"

namespace ergbd::ros {

class NodeOutlet final : public OutletOf<NodeOutlet> {
public:
    /// Topics relative to `node`'s namespace; `queue` messages per topic wait for a slow subscriber (older ones are
    /// dropped, as roscpp does), and `event_queue` event packets: a second of them, the sensor's raw data, which a
    /// subscriber busy for a few milliseconds would otherwise lose.
    explicit NodeOutlet(const ::ros::NodeHandle& node, std::uint32_t queue = 10, std::uint32_t event_queue = 1000)
        : node_(node), queue_(queue), event_queue_(event_queue) {}

    /// Until its first message a topic is not advertised, so it is wanted then; after, while it has subscribers.
    [[nodiscard]] bool wanted(const std::string& topic) override;

    /// Publishes on `topic`, advertised at its first message (the static transforms latched).
    template <class M>
    void put(const std::string& topic, const ::ros::Time& stamp, const M& m);

private:
    ::ros::NodeHandle node_;
    std::uint32_t queue_, event_queue_;
    std::mutex mutex_;
    std::map<std::string, ::ros::Publisher> publishers_;
};

}  // namespace ergbd::ros
