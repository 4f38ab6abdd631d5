#include "ergbd/view/foxglove_outlet.hpp"

#include <algorithm>
#include <cstring>
#include <optional>

#include <ros/serialization.h>
#include <nlohmann/json.hpp>

namespace ergbd::view {
namespace {

std::string absolute(const std::string& topic) {
    return topic.starts_with('/') ? topic : "/" + topic;
}

template <class M>
std::vector<std::uint8_t> serialise(const M& m) {
    std::vector<std::uint8_t> bytes(::ros::serialization::serializationLength(m));
    ::ros::serialization::OStream out(bytes.data(), static_cast<std::uint32_t>(bytes.size()));
    ::ros::serialization::serialize(out, m);
    return bytes;
}

// Message Data: opcode 0x01, the client's subscription id, the timestamp (ns), the payload; little-endian.
std::vector<std::uint8_t> message_data(std::uint32_t subscription, std::uint64_t stamp_ns,
                                       const std::vector<std::uint8_t>& payload) {
    std::vector<std::uint8_t> out(1 + 4 + 8 + payload.size());
    out[0] = 0x01;
    std::memcpy(&out[1], &subscription, 4);
    std::memcpy(&out[5], &stamp_ns, 8);
    std::memcpy(&out[13], payload.data(), payload.size());
    return out;
}

}  // namespace

FoxgloveOutlet::FoxgloveOutlet(const ros::Names& names, ServerOptions options) {
    namespace t = ros::topic;
    add_channel<ros::msg::EventPacket>(names.absolute(t::kEvents));
    add_channel<ros::msg::PointCloud2>(names.absolute(t::kTagged));
    add_channel<ros::msg::UInt32>(names.absolute(t::kEventsRate));
    add_channel<ros::msg::Image>(names.absolute(t::kDepth));
    add_channel<ros::msg::CameraInfo>(names.absolute(t::kDepthInfo));
    add_channel<ros::msg::Image>(names.absolute(t::kColour));
    add_channel<ros::msg::CameraInfo>(names.absolute(t::kColourInfo));
    add_channel<ros::msg::Image>(names.absolute(t::kAlignedDepth));
    add_channel<ros::msg::PointCloud2>(names.absolute(t::kPoints));
    add_channel<ros::msg::TimeReference>(names.absolute(t::kTimeReference));
    add_channel<ros::msg::Image>(names.absolute(t::kTemporal));
    add_channel<ros::msg::DiagnosticArray>(std::string(ros::kDiagnostics));
    add_channel<ros::msg::TFMessage>(std::string(ros::kTfStatic));
    options.subprotocol = kFoxgloveSubprotocol;
    server_ = std::make_unique<WebSocketServer>(
        std::move(options),
        ServerCallbacks{[this](ClientId c) { opened(c); }, [this](ClientId c, const std::string& s) { received(c, s); },
                        [this](ClientId c) { closed(c); }});
}

FoxgloveOutlet::~FoxgloveOutlet() {
    server_.reset();
}  // its thread stopped before the channels go

template <class M>
void FoxgloveOutlet::add_channel(const std::string& topic) {
    Channel c;
    c.id = static_cast<std::uint32_t>(channels_.size() + 1);
    c.topic = topic;
    c.schema_name = ::ros::message_traits::datatype<M>();
    c.schema = ::ros::message_traits::definition<M>();
    channels_[topic] = std::move(c);
}

void FoxgloveOutlet::opened(ClientId client) {
    nlohmann::json info = {
        {"op", "serverInfo"}, {"name", "ergbd"}, {"capabilities", {"parameters", "parametersSubscribe"}}};
    nlohmann::json channels = nlohmann::json::array();
    for (const auto& [topic, c] : channels_) {
        channels.push_back({{"id", c.id},
                            {"topic", c.topic},
                            {"encoding", "ros1"},
                            {"schemaName", c.schema_name},
                            {"schema", c.schema}});
    }
    {
        const std::lock_guard lock(mutex_);
        subscriptions_[client];
    }
    server_->send_text(client, info.dump());
    server_->send_text(client, nlohmann::json{{"op", "advertise"}, {"channels", channels}}.dump());
}

void FoxgloveOutlet::closed(ClientId client) {
    const std::lock_guard lock(mutex_);
    subscriptions_.erase(client);
    parameter_subscribers_.erase(client);
}

void FoxgloveOutlet::received(ClientId client, const std::string& text) {
    const auto status = [&](int level, const std::string& message) {
        server_->send_text(client, nlohmann::json{{"op", "status"}, {"level", level}, {"message", message}}.dump());
    };
    nlohmann::json request;
    try {
        request = nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception&) {
        status(2, "not JSON: " + text.substr(0, 80));
        return;
    }
    const std::string op = request.value("op", "");
    std::vector<std::pair<std::uint32_t, std::uint32_t>> latched;  // new subscriptions to /tf_static
    if (op == "subscribe" && request.contains("subscriptions") && request["subscriptions"].is_array()) {
        const std::lock_guard lock(mutex_);
        auto& mine = subscriptions_[client];
        for (const auto& s : request["subscriptions"]) {
            if (!s.contains("id") || !s.contains("channelId") || !s["id"].is_number_unsigned() ||
                !s["channelId"].is_number_unsigned()) {
                continue;
            }
            const auto id = s["id"].get<std::uint32_t>();
            const auto channel = s["channelId"].get<std::uint32_t>();
            if (channel < 1 || channel > channels_.size() || mine.count(id)) continue;
            mine[id] = channel;
            if (channel == channels_.at(std::string(ros::kTfStatic)).id) latched.emplace_back(id, channel);
        }
    } else if (op == "unsubscribe" && request.contains("subscriptionIds") && request["subscriptionIds"].is_array()) {
        const std::lock_guard lock(mutex_);
        auto& mine = subscriptions_[client];
        for (const auto& id : request["subscriptionIds"]) {
            if (id.is_number_unsigned()) mine.erase(id.get<std::uint32_t>());
        }
    } else if (op.ends_with("arameters") || op.ends_with("ParameterUpdates")) {
        parameter_request(client, op, request);
    } else {
        status(1, "ergbd's server does not take '" + op + "'");
    }
    std::optional<std::vector<std::uint8_t>> transforms;
    std::uint64_t stamp = 0;
    {
        const std::lock_guard lock(mutex_);
        transforms = transforms_;
        stamp = transforms_stamp_;
    }
    if (transforms) {
        for (const auto& [id, channel] : latched) server_->send_binary(client, message_data(id, stamp, *transforms));
    }
}

void FoxgloveOutlet::add_parameter(Parameter parameter) {
    const std::lock_guard lock(mutex_);
    const std::string name = parameter.name;
    parameters_[name] = std::move(parameter);
}

nlohmann::json FoxgloveOutlet::parameter_values(const std::vector<std::string>& names) {
    nlohmann::json values = nlohmann::json::array();
    const std::lock_guard lock(mutex_);
    for (const auto& [name, p] : parameters_) {
        if (!names.empty() && std::find(names.begin(), names.end(), name) == names.end()) continue;
        std::visit([&](const auto& v) { values.push_back({{"name", name}, {"value", v}}); }, p.get());
    }
    return values;
}

void FoxgloveOutlet::parameters_changed(const std::vector<std::string>& names) {
    std::vector<ClientId> to;
    {
        const std::lock_guard lock(mutex_);
        for (const auto& [client, wanted] : parameter_subscribers_) {
            const bool any = wanted.empty() || std::any_of(names.begin(), names.end(), [&](const std::string& n) {
                                 return std::find(wanted.begin(), wanted.end(), n) != wanted.end();
                             });
            if (any) to.push_back(client);
        }
    }
    if (to.empty()) return;
    const std::string text = nlohmann::json{{"op", "parameterValues"}, {"parameters", parameter_values(names)}}.dump();
    for (const ClientId client : to) server_->send_text(client, text);
}

// getParameters, setParameters, subscribeParameterUpdates, unsubscribeParameterUpdates: as the protocol's spec
// says; an empty list of names means all of them.
void FoxgloveOutlet::parameter_request(ClientId client, const std::string& op, const nlohmann::json& request) {
    const auto status = [&](const std::string& message) {
        server_->send_text(client, nlohmann::json{{"op", "status"}, {"level", 1}, {"message", message}}.dump());
    };
    std::vector<std::string> names;
    const char* list = op == "setParameters" ? "parameters" : "parameterNames";
    if (!request.contains(list) || !request[list].is_array()) {
        status(op + ": expected an array '" + list + "'");
        return;
    }
    if (op == "setParameters") {
        for (const auto& p : request["parameters"]) {
            if (!p.is_object() || !p.contains("name") || !p["name"].is_string() || !p.contains("value")) continue;
            const auto name = p["name"].get<std::string>();
            std::function<std::string(const ParameterValue&)> set;
            ParameterValue now;
            {
                const std::lock_guard lock(mutex_);
                const auto it = parameters_.find(name);
                if (it == parameters_.end()) {
                    status("setParameters: no parameter '" + name + "'");
                    continue;
                }
                set = it->second.set;
                now = it->second.get();
            }
            const nlohmann::json& v = p["value"];
            std::optional<ParameterValue> value;
            if (std::holds_alternative<bool>(now) && v.is_boolean()) value = v.get<bool>();
            if (std::holds_alternative<double>(now) && v.is_number()) value = v.get<double>();
            if (std::holds_alternative<std::string>(now) && v.is_string()) value = v.get<std::string>();
            const std::string refused = !set     ? "it is read-only"
                                        : !value ? "the value is not of its type (" + v.dump() + ")"
                                                 : set(*value);
            if (!refused.empty()) status("setParameters: " + name + ": " + refused);
            names.push_back(name);
        }
        if (request.contains("id")) {
            server_->send_text(client, nlohmann::json{{"op", "parameterValues"},
                                                      {"parameters", parameter_values(names)},
                                                      {"id", request["id"]}}
                                           .dump());
        }
        if (!names.empty()) parameters_changed(names);
        return;
    }
    for (const auto& n : request["parameterNames"]) {
        if (n.is_string()) names.push_back(n.get<std::string>());
    }
    if (op == "getParameters") {
        nlohmann::json reply = {{"op", "parameterValues"}, {"parameters", parameter_values(names)}};
        if (request.contains("id")) reply["id"] = request["id"];
        server_->send_text(client, reply.dump());
    } else if (op == "subscribeParameterUpdates") {
        const std::lock_guard lock(mutex_);
        auto& wanted = parameter_subscribers_[client];
        wanted.insert(wanted.end(), names.begin(), names.end());
        if (names.empty()) wanted.clear();
    } else if (op == "unsubscribeParameterUpdates") {
        const std::lock_guard lock(mutex_);
        parameter_subscribers_.erase(client);
    } else {
        status("ergbd's server does not take '" + op + "'");
    }
}

bool FoxgloveOutlet::passes(const std::string& topic) const {
    return !paused_ || topic == ros::kDiagnostics || topic == ros::kTfStatic;
}

bool FoxgloveOutlet::wanted(const std::string& topic) {
    const auto it = channels_.find(absolute(topic));
    if (it == channels_.end() || !passes(it->first)) return false;
    if (topic == ros::kTfStatic) return true;  // latched: kept for whoever subscribes later
    std::vector<ClientId> subscribers;
    {
        const std::lock_guard lock(mutex_);
        for (const auto& [client, subs] : subscriptions_) {
            for (const auto& [id, channel] : subs) {
                if (channel == it->second.id) subscribers.push_back(client);
            }
        }
    }
    // Wanted if a subscriber can take it: a message only slow clients want is not even made (counted as dropped).
    const bool any =
        std::any_of(subscribers.begin(), subscribers.end(), [&](ClientId c) { return !server_->congested(c); });
    if (!any && !subscribers.empty()) server_->count_dropped();
    return any;
}

template <class M>
void FoxgloveOutlet::put(const std::string& topic, const ::ros::Time& stamp, const M& m) {
    const auto it = channels_.find(absolute(topic));
    if (it == channels_.end() || !passes(it->first)) return;
    const std::vector<std::uint8_t> payload = serialise(m);
    std::vector<std::pair<ClientId, std::uint32_t>> to;
    {
        const std::lock_guard lock(mutex_);
        if (it->first == ros::kTfStatic) {
            transforms_ = payload;
            transforms_stamp_ = stamp.toNSec();
        }
        for (const auto& [client, subs] : subscriptions_) {
            for (const auto& [id, channel] : subs) {
                if (channel == it->second.id) to.emplace_back(client, id);
            }
        }
    }
    for (const auto& [client, id] : to) server_->send_binary(client, message_data(id, stamp.toNSec(), payload));
}

}  // namespace ergbd::view
