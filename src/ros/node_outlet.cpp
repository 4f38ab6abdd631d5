#include "ergbd/ros/node_outlet.hpp"

namespace ergbd::ros {

template <class M>
void NodeOutlet::publish(const std::string& topic, const M& m, bool latched) {
    ::ros::Publisher publisher;
    {
        const std::lock_guard lock(mutex_);
        auto it = publishers_.find(topic);
        if (it == publishers_.end()) it = publishers_.emplace(topic, node_.advertise<M>(topic, queue_, latched)).first;
        publisher = it->second;
    }
    publisher.publish(m);  // roscpp's publish is thread-safe; subscribers that are not there cost a check
}

bool NodeOutlet::wanted(const std::string& topic) {
    const std::lock_guard lock(mutex_);
    const auto it = publishers_.find(topic);
    return it == publishers_.end() || it->second.getNumSubscribers() > 0;
}

void NodeOutlet::write(const std::string& topic, const ::ros::Time&, const msg::Image& m) {
    publish(topic, m);
}
void NodeOutlet::write(const std::string& topic, const ::ros::Time&, const msg::CameraInfo& m) {
    publish(topic, m);
}
void NodeOutlet::write(const std::string& topic, const ::ros::Time&, const msg::PointCloud2& m) {
    publish(topic, m);
}
void NodeOutlet::write(const std::string& topic, const ::ros::Time&, const msg::TimeReference& m) {
    publish(topic, m);
}
void NodeOutlet::write(const std::string& topic, const ::ros::Time&, const msg::EventPacket& m) {
    publish(topic, m);
}
void NodeOutlet::write(const std::string& topic, const ::ros::Time&, const msg::TFMessage& m) {
    publish(topic, m, true);
}
void NodeOutlet::write(const std::string& topic, const ::ros::Time&, const msg::DiagnosticArray& m) {
    publish(topic, m);
}
void NodeOutlet::write(const std::string& topic, const ::ros::Time&, const msg::UInt32& m) {
    publish(topic, m);
}

}  // namespace ergbd::ros
