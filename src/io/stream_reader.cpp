// Readers of recordings still being made: a byte source over a file descriptor that waits for more instead of
// ending, in whole words, behind the usual format detection and decoders.

#include "ergbd/io/stream_reader.hpp"

#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <thread>

#include <fmt/format.h>

#include "byte_source.hpp"
#include "percent_header.hpp"
#include "reader_impl.hpp"

namespace ergbd {
namespace {

using Clock = std::chrono::steady_clock;

// Whether `bytes` hold a whole header: closed by "% end", or followed by a byte of data, or no header at all.
bool header_complete(std::span<const std::uint8_t> bytes) {
    if (bytes.empty()) return false;
    if (bytes[0] != '%') return true;
    const PercentHeader h = parse_percent_header(bytes);
    return h.complete && (h.ended_by_marker || h.data_offset < bytes.size());
}

// Every word format divides this: the source hands out whole words, counted from where the reader last went.
constexpr std::uint64_t kWordAlign = 8;
// The stream's first bytes stay, so that the reader can go back to the data after reading the header; later ones
// are let go once returned.
constexpr std::uint64_t kKeptBytes = std::uint64_t{1} << 20;
constexpr std::size_t kReadBytes = std::size_t{1} << 20;

class StreamSource final : public ByteSource {
public:
    // `follow`: at the end of what is there, wait for more (a file growing); else the end is the end (a pipe).
    StreamSource(int fd, bool owned, std::string name, bool follow, StreamOptions options)
        : fd_(fd), owned_(owned), name_(std::move(name)), follow_(follow), options_(std::move(options)) {}
    ~StreamSource() override {
        if (owned_) ::close(fd_);
    }
    StreamSource(const StreamSource&) = delete;
    StreamSource& operator=(const StreamSource&) = delete;

    std::span<const std::uint8_t> next(std::size_t max_bytes) override {
        if (position_ > kKeptBytes && position_ - base_ >= kReadBytes) {  // let go of what has been returned
            data_.erase(data_.begin(), data_.begin() + static_cast<std::ptrdiff_t>(position_ - base_));
            base_ = position_;
        }
        // The reader looks at the header first: wait until it is whole.
        while (position_ == 0 && !ended_ && !header_complete(data_) && data_.size() < max_bytes) read_more();
        std::uint64_t n = 0;
        while (true) {
            n = std::min<std::uint64_t>(base_ + data_.size() - position_, max_bytes);
            if (!ended_ || stopped_) n -= (position_ + n - origin_) % kWordAlign;  // whole words only
            if (n > 0 || ended_) break;
            read_more();
        }
        const std::span<const std::uint8_t> view(data_.data() + (position_ - base_), static_cast<std::size_t>(n));
        position_ += n;
        return view;
    }

    void seek(std::uint64_t offset) override {
        if (offset < base_ || offset > base_ + data_.size()) {
            throw FileError(fmt::format("{}: cannot go to byte {} of a stream: bytes {} to {} are at hand", name_,
                                        offset, base_, base_ + data_.size()));
        }
        position_ = origin_ = offset;
    }
    [[nodiscard]] std::uint64_t position() const override { return position_; }
    [[nodiscard]] std::uint64_t size() const override { return 0; }  // unknown: still growing
    [[nodiscard]] const std::string& name() const override { return name_; }

private:
    // Appends what the descriptor has now, waiting for at least a byte unless the stream ends: the pipe closed, the
    // file idle for idle_s, or stop asked.
    void read_more() {
        const auto idle_since = Clock::now();
        while (true) {
            if (options_.stop && options_.stop()) {
                ended_ = stopped_ = true;
                return;
            }
            if (!follow_) {
                pollfd p{fd_, POLLIN, 0};
                const int ready = ::poll(&p, 1, static_cast<int>(options_.poll.count()));
                if (ready < 0 && errno != EINTR) throw FileError(fmt::format("{}: {}", name_, std::strerror(errno)));
                if (ready <= 0) continue;
            }
            const std::size_t at = data_.size();
            data_.resize(at + kReadBytes);
            const ssize_t got = ::read(fd_, data_.data() + at, kReadBytes);
            data_.resize(at + static_cast<std::size_t>(std::max<ssize_t>(got, 0)));
            if (got > 0) return;
            if (got < 0) {
                if (errno == EINTR || errno == EAGAIN) continue;
                throw FileError(
                    fmt::format("{}: read error after byte {}: {}", name_, base_ + data_.size(), std::strerror(errno)));
            }
            if (!follow_ || std::chrono::duration<double>(Clock::now() - idle_since).count() >= options_.idle_s) {
                ended_ = true;
                return;
            }
            std::this_thread::sleep_for(options_.poll);
        }
    }

    int fd_;
    bool owned_;
    std::string name_;
    bool follow_;
    StreamOptions options_;
    std::vector<std::uint8_t> data_;  // bytes base_ to base_ + size of the stream
    std::uint64_t base_ = 0;
    std::uint64_t position_ = 0;
    std::uint64_t origin_ = 0;  // the last seek: words are counted from here
    bool ended_ = false;
    bool stopped_ = false;  // ended by stop: a word cut short is dropped rather than reported truncated
};

std::unique_ptr<EventReader> open_stream(std::unique_ptr<ByteSource> source, const std::string& name,
                                         const ReaderOptions& options) {
    auto reader = detail::open_detected(std::move(source), std::nullopt, options);
    if (reader->info().format == EventFormat::Csv) {
        throw InputError(name, std::nullopt,
                         "a CSV recording cannot be followed as it grows: its lines may be cut anywhere; expected "
                         "RAW (EVT 2.0, 2.1, 3.0) or DAT");
    }
    return reader;
}

}  // namespace

std::unique_ptr<EventReader> open_following_reader(const std::filesystem::path& path, const StreamOptions& stream,
                                                   const ReaderOptions& options) {
    const std::string name = path.string();
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) {
        throw FileError(fmt::format("{}: is a directory, expected an event recording", name));
    }
    const int fd = ::open(name.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw FileError(fmt::format("{}: cannot open for reading: {}", name, std::strerror(errno)));
    return open_stream(std::make_unique<StreamSource>(fd, true, name, true, stream), name, options);
}

std::unique_ptr<EventReader> open_descriptor_reader(int fd, const std::string& name, const StreamOptions& stream,
                                                    const ReaderOptions& options) {
    return open_stream(std::make_unique<StreamSource>(fd, false, name, false, stream), name, options);
}

}  // namespace ergbd
