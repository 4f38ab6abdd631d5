#pragma once
// The sensor's ROS topics over the Foxglove WebSocket protocol (foxglove.websocket.v1): every topic a channel, its
// messages in ROS 1 encoding (the bytes a bag holds) with the message definition as its schema, so that Foxglove,
// Lichtblick and the viewer's own page connect to the same port. A channel costs nothing until a client subscribes
// (ros::TopicsSink asks wanted() before making a message); a slow client loses messages, it never slows the run.
//
//     ergbd::view::FoxgloveOutlet outlet(names, {.port = 8765});
//     ergbd::ros::TopicsSink topics(outlet, rig, {});   // a sink of ergbd::live::run

#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "ergbd/ros/topics_sink.hpp"
#include "ergbd/view/websocket_server.hpp"

namespace ergbd::view {

inline constexpr const char* kFoxgloveSubprotocol = "foxglove.websocket.v1";

/// A setting a client reads and sets through the protocol's parameters (getParameters, setParameters,
/// subscribeParameterUpdates): the viewer's controls, and Foxglove's Parameters panel.
using ParameterValue = std::variant<bool, double, std::string>;
struct Parameter {
    std::string name;
    std::function<ParameterValue()> get;
    /// Applies a value a client sets (of the type get() gives); returns why it refused it, empty if it took it.
    /// Empty function: read-only.
    std::function<std::string(const ParameterValue&)> set;
};

class FoxgloveOutlet final : public ros::OutletOf<FoxgloveOutlet> {
public:
    /// Serves `names`' topics on `options` (its subprotocol is set to Foxglove's); throws std::runtime_error if it
    /// cannot listen.
    FoxgloveOutlet(const ros::Names& names, ServerOptions options);
    ~FoxgloveOutlet() override;

    /// To every client subscribed to the topic's channel (whose buffer is not full).
    template <class M>
    void put(const std::string& topic, const ::ros::Time& stamp, const M& m);
    /// Whether any client subscribes to the topic's channel.
    [[nodiscard]] bool wanted(const std::string& topic) override;

    /// Offers a parameter to the clients (before or while they are connected).
    void add_parameter(Parameter parameter);
    /// Sends the parameters' current values to the clients that subscribed to their updates (a value the run
    /// changed itself: the frame a player shows).
    void parameters_changed(const std::vector<std::string>& names);
    /// While paused, only /diagnostics and /tf_static are sent (the run goes on; the view stands still).
    void set_paused(bool paused) { paused_ = paused; }
    [[nodiscard]] bool paused() const { return paused_; }

    [[nodiscard]] std::uint16_t port() const { return server_->port(); }
    /// Messages not sent to a client whose buffer was full.
    [[nodiscard]] std::uint64_t dropped() const { return server_->dropped(); }

private:
    struct Channel {
        std::uint32_t id = 0;
        std::string topic, schema_name, schema;
    };
    template <class M>
    void add_channel(const std::string& topic);
    void opened(ClientId client);
    void received(ClientId client, const std::string& text);
    void closed(ClientId client);
    void parameter_request(ClientId client, const std::string& op, const nlohmann::json& request);
    [[nodiscard]] nlohmann::json parameter_values(const std::vector<std::string>& names);
    [[nodiscard]] bool passes(const std::string& topic) const;

    std::map<std::string, Channel> channels_;  // by topic (absolute); fixed once built
    std::mutex mutex_;
    std::map<ClientId, std::map<std::uint32_t, std::uint32_t>> subscriptions_;  // client: subscription -> channel
    std::optional<std::vector<std::uint8_t>> transforms_;  // the latched /tf_static, serialised, and its stamp
    std::uint64_t transforms_stamp_ = 0;
    std::atomic<bool> paused_ = false;
    std::map<std::string, Parameter> parameters_;
    std::map<ClientId, std::vector<std::string>> parameter_subscribers_;  // empty list: all
    std::unique_ptr<WebSocketServer> server_;                             // last: its thread stops first
};

}  // namespace ergbd::view
