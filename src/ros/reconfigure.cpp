#include "ergbd/ros/reconfigure.hpp"

#include <algorithm>
#include <stdexcept>

namespace ergbd::ros {
namespace {

template <class Parameter>
Parameter parameter(const std::string& name, auto value) {
    Parameter p;
    p.name = msg::string(name);
    p.value = value;
    return p;
}

// The one group every parameter is in, as dynamic_reconfigure's generator names it.
dynamic_reconfigure::GroupState_<msg::Allocator<>> default_group_state() {
    dynamic_reconfigure::GroupState_<msg::Allocator<>> g;
    g.name = msg::string("Default");
    g.state = true;
    g.id = 0;
    g.parent = 0;
    return g;
}

}  // namespace

ReconfigureServer::ReconfigureServer(const ::ros::NodeHandle& private_node, std::vector<Setting> settings,
                                     std::function<void(const std::string&, double)> changed)
    : node_(private_node), settings_(std::move(settings)), changed_(std::move(changed)) {
    for (Setting& s : settings_) {
        if (s.min > s.max) throw std::invalid_argument("setting " + s.name + ": its range is empty");
        s.value = std::clamp(s.value, s.min, s.max);
        if (s.is_bool) {
            node_.setParam(s.name, s.value != 0);
        } else {
            node_.setParam(s.name, s.value);
        }
    }
    msg::ConfigDescription description;
    dynamic_reconfigure::Group_<msg::Allocator<>> group;
    group.name = msg::string("Default");
    group.type = msg::string("");
    group.id = 0;
    group.parent = 0;
    for (const Setting& s : settings_) {
        dynamic_reconfigure::ParamDescription_<msg::Allocator<>> p;
        p.name = msg::string(s.name);
        p.type = msg::string(s.is_bool ? "bool" : "double");
        p.level = 0;
        p.description = msg::string(s.description);
        p.edit_method = msg::string("");
        group.parameters.push_back(p);
    }
    description.groups.push_back(group);
    description.min = config(&Setting::min);
    description.max = config(&Setting::max);
    description.dflt = config(&Setting::value);
    descriptions_ = node_.advertise<msg::ConfigDescription>("parameter_descriptions", 1, true);
    updates_ = node_.advertise<msg::Config>("parameter_updates", 1, true);
    descriptions_.publish(description);
    updates_.publish(config(&Setting::value));
    service_ = node_.advertiseService("set_parameters", &ReconfigureServer::set, this);
}

msg::Config ReconfigureServer::config(double Setting::*which) const {
    msg::Config c;
    for (const Setting& s : settings_) {
        if (s.is_bool) {
            c.bools.push_back(parameter<dynamic_reconfigure::BoolParameter_<msg::Allocator<>>>(s.name, s.*which != 0));
        } else {
            c.doubles.push_back(parameter<dynamic_reconfigure::DoubleParameter_<msg::Allocator<>>>(s.name, s.*which));
        }
    }
    c.groups.push_back(default_group_state());
    return c;
}

bool ReconfigureServer::set(msg::ReconfigureRequest& request, msg::ReconfigureResponse& response) {
    std::vector<std::pair<std::string, double>> changes;
    {
        const std::lock_guard lock(mutex_);
        const auto apply = [&](const auto& name, double value) {
            const std::string key(name.begin(), name.end());
            const auto it =
                std::find_if(settings_.begin(), settings_.end(), [&](const Setting& s) { return s.name == key; });
            if (it == settings_.end()) return;  // not ours: ignored, as dynamic_reconfigure's server does
            value = std::clamp(value, it->min, it->max);
            if (value == it->value) return;
            it->value = value;
            changes.emplace_back(key, value);
        };
        for (const auto& b : request.config.bools) apply(b.name, b.value ? 1.0 : 0.0);
        for (const auto& d : request.config.doubles) apply(d.name, d.value);
        for (const auto& i : request.config.ints) apply(i.name, static_cast<double>(i.value));
        response.config = config(&Setting::value);
    }
    for (const auto& [name, value] : changes) {
        const auto& s =
            *std::find_if(settings_.begin(), settings_.end(), [&](const Setting& x) { return x.name == name; });
        if (s.is_bool) {
            node_.setParam(name, value != 0);
        } else {
            node_.setParam(name, value);
        }
        changed_(name, value);
    }
    updates_.publish(response.config);
    return true;
}

double ReconfigureServer::value(const std::string& name) const {
    const std::lock_guard lock(mutex_);
    for (const Setting& s : settings_) {
        if (s.name == name) return s.value;
    }
    throw std::invalid_argument("no setting " + name);
}

}  // namespace ergbd::ros
