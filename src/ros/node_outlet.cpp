#include "ergbd/ros/node_outlet.hpp"

namespace ergbd::ros {

template <class M>
void NodeOutlet::put(const std::string& topic, const ::ros::Time& /*stamp: the header's*/, const M& m) {
    constexpr bool latched = std::is_same_v<M, msg::TFMessage>;
    ::ros::Publisher publisher;
    {
        const std::lock_guard lock(mutex_);
        auto it = publishers_.find(topic);
        if (it == publishers_.end()) {
            const std::uint32_t queue = std::is_same_v<M, msg::EventPacket> ? event_queue_ : queue_;
            it = publishers_.emplace(topic, node_.advertise<M>(topic, queue, latched)).first;
        }
        publisher = it->second;
    }
    publisher.publish(m);  // roscpp's publish is thread-safe; subscribers that are not there cost a check
}

bool NodeOutlet::wanted(const std::string& topic) {
    const std::lock_guard lock(mutex_);
    const auto it = publishers_.find(topic);
    return it == publishers_.end() || it->second.getNumSubscribers() > 0;
}

}  // namespace ergbd::ros
