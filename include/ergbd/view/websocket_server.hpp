#pragma once
// A WebSocket and HTTP server on a thread of its own (websocketpp over asio): clients speaking one subprotocol,
// files served from one folder and nothing outside it, a bounded send buffer per client. This header and its source
// are C++17 (websocketpp 0.8.2 does not compile as C++20): only standard types cross it.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace ergbd::view {

struct ServerOptions {
    std::string bind = "127.0.0.1";  ///< this host only, unless told otherwise
    std::uint16_t port = 8765;       ///< 0: any free port (port() says which)
    std::string subprotocol;         ///< a WebSocket client must ask for it
    std::string page_dir;            ///< files served over HTTP (empty: none)
    /// A client's unsent bytes beyond which messages to it are dropped (a slow client loses messages, never slows
    /// the sender). About a frame's images: more only delays what follows (a control's answer) for a slow client.
    std::size_t max_buffered_bytes = std::size_t{4} << 20;
};

using ClientId = std::uint64_t;

struct ServerCallbacks {
    std::function<void(ClientId)> opened;
    std::function<void(ClientId, const std::string&)> text;
    std::function<void(ClientId)> closed;
};

class WebSocketServer {
public:
    /// Listens and serves until destroyed; throws std::runtime_error naming the address if it cannot listen.
    WebSocketServer(ServerOptions options, ServerCallbacks callbacks);
    ~WebSocketServer();
    WebSocketServer(const WebSocketServer&) = delete;
    WebSocketServer& operator=(const WebSocketServer&) = delete;

    [[nodiscard]] std::uint16_t port() const;
    void send_text(ClientId client, const std::string& text);
    /// False if dropped: the client's buffer is over the bound (or it has gone).
    bool send_binary(ClientId client, const std::vector<std::uint8_t>& bytes);
    /// Whether a message to `client` would be dropped now.
    [[nodiscard]] bool congested(ClientId client);
    /// Counts a message dropped for a slow client without offering it (its sender saw congested()).
    void count_dropped() { count_dropped_impl(); }
    /// Messages dropped so far for slow clients.
    [[nodiscard]] std::uint64_t dropped() const;

private:
    void count_dropped_impl();
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace ergbd::view
