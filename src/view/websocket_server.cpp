// C++17 (see the header): websocketpp 0.8.2 does not compile as C++20.
#include "ergbd/view/websocket_server.hpp"

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

namespace ergbd::view {
namespace {

using Server = websocketpp::server<websocketpp::config::asio>;

std::string content_type(const std::filesystem::path& path) {
    const std::string ext = path.extension().string();
    if (ext == ".html") return "text/html; charset=utf-8";
    if (ext == ".js" || ext == ".mjs") return "text/javascript";
    if (ext == ".css") return "text/css";
    if (ext == ".json") return "application/json";
    if (ext == ".png") return "image/png";
    if (ext == ".svg") return "image/svg+xml";
    return "application/octet-stream";
}

// The file a request names inside `root`, or empty: anything that resolves outside it (.., links, absolute
// paths) is refused.
std::filesystem::path file_in(const std::filesystem::path& root, std::string resource) {
    if (root.empty()) return {};
    resource = resource.substr(0, resource.find_first_of("?#"));
    if (resource.empty() || resource == "/") resource = "/index.html";
    std::error_code ec;
    const auto base = std::filesystem::weakly_canonical(root, ec);
    const auto wanted = std::filesystem::weakly_canonical(base / std::filesystem::path(resource).relative_path(), ec);
    if (ec) return {};
    const auto rel = wanted.lexically_relative(base);
    if (rel.empty() || *rel.begin() == ".." || !std::filesystem::is_regular_file(wanted, ec)) return {};
    return wanted;
}

}  // namespace

struct WebSocketServer::Impl {
    ServerOptions options;
    ServerCallbacks callbacks;
    Server server;
    std::thread thread;
    std::mutex mutex;
    std::map<ClientId, websocketpp::connection_hdl> clients;
    std::map<const void*, ClientId> ids;  // by connection
    ClientId next_id = 1;
    std::atomic<std::uint64_t> dropped{0};

    Server::connection_ptr connection(ClientId client) {
        websocketpp::connection_hdl hdl;
        {
            const std::lock_guard<std::mutex> lock(mutex);
            const auto it = clients.find(client);
            if (it == clients.end()) return nullptr;
            hdl = it->second;
        }
        std::error_code ec;
        auto con = server.get_con_from_hdl(hdl, ec);
        return ec ? nullptr : con;
    }
};

WebSocketServer::WebSocketServer(ServerOptions options, ServerCallbacks callbacks) : impl_(std::make_unique<Impl>()) {
    Impl& d = *impl_;
    d.options = std::move(options);
    d.callbacks = std::move(callbacks);
    d.server.clear_access_channels(websocketpp::log::alevel::all);
    d.server.clear_error_channels(websocketpp::log::elevel::all);
    d.server.init_asio();
    d.server.set_reuse_addr(true);
    d.server.set_validate_handler([&d](websocketpp::connection_hdl hdl) {
        auto con = d.server.get_con_from_hdl(hdl);
        for (const auto& p : con->get_requested_subprotocols()) {
            if (p == d.options.subprotocol) {
                con->select_subprotocol(p);
                return true;
            }
        }
        return d.options.subprotocol.empty();
    });
    d.server.set_open_handler([&d](websocketpp::connection_hdl hdl) {
        ClientId id = 0;
        {
            const std::lock_guard<std::mutex> lock(d.mutex);
            id = d.next_id++;
            d.clients[id] = hdl;
            d.ids[hdl.lock().get()] = id;
        }
        if (d.callbacks.opened) d.callbacks.opened(id);
    });
    d.server.set_close_handler([&d](websocketpp::connection_hdl hdl) {
        ClientId id = 0;
        {
            const std::lock_guard<std::mutex> lock(d.mutex);
            const auto it = d.ids.find(hdl.lock().get());
            if (it == d.ids.end()) return;
            id = it->second;
            d.ids.erase(it);
            d.clients.erase(id);
        }
        if (d.callbacks.closed) d.callbacks.closed(id);
    });
    d.server.set_message_handler([&d](websocketpp::connection_hdl hdl, Server::message_ptr message) {
        if (message->get_opcode() != websocketpp::frame::opcode::text || !d.callbacks.text) return;
        ClientId id = 0;
        {
            const std::lock_guard<std::mutex> lock(d.mutex);
            const auto it = d.ids.find(hdl.lock().get());
            if (it == d.ids.end()) return;
            id = it->second;
        }
        d.callbacks.text(id, message->get_payload());
    });
    d.server.set_http_handler([&d](websocketpp::connection_hdl hdl) {
        auto con = d.server.get_con_from_hdl(hdl);
        const auto path = file_in(d.options.page_dir, con->get_resource());
        if (path.empty()) {
            con->set_status(websocketpp::http::status_code::not_found);
            con->set_body("not found\n");
            return;
        }
        std::ifstream in(path, std::ios::binary);
        std::stringstream body;
        body << in.rdbuf();
        con->set_status(websocketpp::http::status_code::ok);
        con->append_header("Content-Type", content_type(path));
        con->set_body(body.str());
    });
    std::error_code ec;
    const auto address = asio::ip::make_address(d.options.bind, ec);
    if (!ec) d.server.listen(asio::ip::tcp::endpoint(address, d.options.port), ec);
    if (ec) {
        throw std::runtime_error("cannot listen on " + d.options.bind + ":" + std::to_string(d.options.port) + ": " +
                                 ec.message());
    }
    d.server.start_accept();
    d.thread = std::thread([&d] { d.server.run(); });
}

WebSocketServer::~WebSocketServer() {
    Impl& d = *impl_;
    // The acceptor and the connections are asio objects of the server's thread: they are closed there (from this
    // thread, closing raced its pending operations: a crash in a clean-clone run). Clients get a moment to answer
    // the close; one that does not read is cut off by the stop.
    asio::post(d.server.get_io_service(), [&d] {
        std::error_code ec;
        d.server.stop_listening(ec);
        std::map<ClientId, websocketpp::connection_hdl> clients;
        {
            const std::lock_guard<std::mutex> lock(d.mutex);
            clients = d.clients;
        }
        for (const auto& [id, hdl] : clients) d.server.close(hdl, websocketpp::close::status::going_away, "", ec);
    });
    for (int i = 0; i < 50; ++i) {
        {
            const std::lock_guard<std::mutex> lock(d.mutex);
            if (d.clients.empty()) break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    d.server.stop();
    if (d.thread.joinable()) d.thread.join();
}

std::uint16_t WebSocketServer::port() const {
    std::error_code ec;
    return impl_->server.get_local_endpoint(ec).port();
}

void WebSocketServer::send_text(ClientId client, const std::string& text) {
    if (auto con = impl_->connection(client)) con->send(text, websocketpp::frame::opcode::text);
}

bool WebSocketServer::send_binary(ClientId client, const std::vector<std::uint8_t>& bytes) {
    auto con = impl_->connection(client);
    if (!con || con->get_buffered_amount() > impl_->options.max_buffered_bytes) {
        ++impl_->dropped;
        return false;
    }
    con->send(bytes.data(), bytes.size(), websocketpp::frame::opcode::binary);
    return true;
}

bool WebSocketServer::congested(ClientId client) {
    auto con = impl_->connection(client);
    return !con || con->get_buffered_amount() > impl_->options.max_buffered_bytes;
}

void WebSocketServer::count_dropped_impl() {
    ++impl_->dropped;
}

std::uint64_t WebSocketServer::dropped() const {
    return impl_->dropped;
}

}  // namespace ergbd::view
