// The viewer's server with a client that never reads: its messages are dropped, then not even made, and writing
// never waits for it.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <string>

#include "ergbd/view/foxglove_outlet.hpp"

namespace ergbd::view {
namespace {

// A WebSocket client by hand (RFC 6455): the upgrade, then masked text frames; it reads nothing after the
// handshake's response, as a stalled browser tab would.
class StalledClient {
public:
    explicit StalledClient(std::uint16_t port) {
        fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
        int small = 4096;  // a small receive buffer: the server's send buffer fills soon
        ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
        sockaddr_in a{};
        a.sin_family = AF_INET;
        a.sin_port = htons(port);
        a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        if (::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) throw std::runtime_error("connect");
        send_all(
            "GET / HTTP/1.1\r\nHost: localhost\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
            "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n"
            "Sec-WebSocket-Protocol: foxglove.websocket.v1\r\n\r\n");
        std::string response;
        char c = 0;
        while (response.find("\r\n\r\n") == std::string::npos && ::read(fd_, &c, 1) == 1) response += c;
        if (response.find(" 101 ") == std::string::npos) throw std::runtime_error("no upgrade: " + response);
    }
    ~StalledClient() { ::close(fd_); }
    void send_text(const std::string& text) {
        std::string frame{static_cast<char>(0x81)};
        if (text.size() < 126) {
            frame += static_cast<char>(0x80 | text.size());
        } else {
            frame += static_cast<char>(0x80 | 126);
            frame += static_cast<char>(text.size() >> 8);
            frame += static_cast<char>(text.size() & 0xFF);
        }
        const char mask[4] = {1, 2, 3, 4};
        frame.append(mask, 4);
        for (std::size_t i = 0; i < text.size(); ++i) frame += static_cast<char>(text[i] ^ mask[i % 4]);
        send_all(frame);
    }

private:
    void send_all(const std::string& bytes) {
        for (std::size_t sent = 0; sent < bytes.size();) {
            const auto n = ::send(fd_, bytes.data() + sent, bytes.size() - sent, 0);
            if (n <= 0) throw std::runtime_error("send");
            sent += static_cast<std::size_t>(n);
        }
    }
    int fd_ = -1;
};

TEST(Viewer, AClientThatNeverReadsLosesMessagesAndCostsNothing) {
    const ros::Names names;
    ServerOptions options;
    options.port = 0;
    options.max_buffered_bytes = 4 << 20;
    FoxgloveOutlet outlet(names, options);
    const std::string depth = names.relative(ros::topic::kDepth);
    EXPECT_FALSE(outlet.wanted(depth));  // nobody subscribed: not even made

    StalledClient client(outlet.port());
    // Channel ids in the order the outlet adds them (docs/viewer.md): the first eight include the depth image.
    client.send_text(
        R"({"op":"subscribe","subscriptions":[)"
        R"({"id":1,"channelId":1},{"id":2,"channelId":2},{"id":3,"channelId":3},{"id":4,"channelId":4},)"
        R"({"id":5,"channelId":5},{"id":6,"channelId":6},{"id":7,"channelId":7},{"id":8,"channelId":8}]})");
    ros::msg::Image image;
    image.height = 480;
    image.width = 640;
    image.encoding = "16UC1";
    image.step = 1280;
    image.data.resize(1280 * 480, 7);
    int written = 0;
    for (int i = 0; i < 400 && !(written > 0 && !outlet.wanted(depth)); ++i) {
        if (i == 0) {
            // The subscription is read on the server's thread: wait until it has been.
            for (int k = 0; k < 200 && !outlet.wanted(depth); ++k) ::usleep(10'000);
            ASSERT_TRUE(outlet.wanted(depth)) << "the subscription did not arrive";
        }
        outlet.write(depth, ::ros::Time(1, static_cast<std::uint32_t>(i)), image);  // never waits for the client
        ++written;
    }
    // 4 MB of its bound and the socket's buffers: a few dozen images, then its channel is not wanted any more.
    EXPECT_LT(written, 400);
    EXPECT_FALSE(outlet.wanted(depth));
    EXPECT_GT(outlet.dropped(), 0u);
}

}  // namespace
}  // namespace ergbd::view
