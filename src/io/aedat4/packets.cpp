#include "packets.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>

#include <fmt/format.h>
#include <lz4frame.h>
#include <zstd.h>

#include "ergbd/io/errors.hpp"
#include "ergbd/io/raw/decoder.hpp"

namespace ergbd::detail::aedat4 {
namespace {

std::string printable(std::span<const std::uint8_t> bytes) {
    const bool text = std::all_of(bytes.begin(), bytes.end(), [](std::uint8_t c) { return c >= 0x20 && c < 0x7F; });
    if (text) return fmt::format("'{}'", std::string(bytes.begin(), bytes.end()));
    std::string hex;
    for (const std::uint8_t c : bytes) hex += fmt::format("{:02x}", c);
    return fmt::format("0x{}", hex);
}

std::string_view table_name(std::string_view identifier) {
    if (identifier == kEventsId) return "EventPacket";
    if (identifier == kTriggersId) return "TriggerPacket";
    return "flatbuffer";
}

}  // namespace

Decompressor::Decompressor(Compression compression) : compression_(compression) {
    if (compression == Compression::Lz4 || compression == Compression::Lz4High) {
        LZ4F_dctx* ctx = nullptr;
        if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION))) throw std::bad_alloc();
        lz4_ = ctx;
    } else if (compression == Compression::Zstd || compression == Compression::ZstdHigh) {
        zstd_ = ZSTD_createDCtx();
        if (zstd_ == nullptr) throw std::bad_alloc();
    }
}

Decompressor::~Decompressor() {
    if (lz4_ != nullptr) LZ4F_freeDecompressionContext(static_cast<LZ4F_dctx*>(lz4_));
    if (zstd_ != nullptr) ZSTD_freeDCtx(static_cast<ZSTD_DCtx*>(zstd_));
}

std::span<const std::uint8_t> Decompressor::decompress(std::span<const std::uint8_t> frame) {
    if (compression_ == Compression::None) {
        // Copied all the same: the flatbuffer's reads need the alignment of a buffer of its own.
        if (out_.size() < frame.size()) out_.resize(frame.size());
        std::copy(frame.begin(), frame.end(), out_.begin());
        return {out_.data(), frame.size()};
    }
    const bool lz4 = lz4_ != nullptr;
    const char* name = lz4 ? "LZ4" : "Zstandard";
    if (lz4) {
        LZ4F_resetDecompressionContext(static_cast<LZ4F_dctx*>(lz4_));
    } else {
        ZSTD_DCtx_reset(static_cast<ZSTD_DCtx*>(zstd_), ZSTD_reset_session_only);
    }
    if (out_.size() < (std::size_t{1} << 16)) out_.resize(std::size_t{1} << 16);
    // Once the flatbuffer's size prefix is out, no more than it (and one byte to see a frame that holds more) is
    // asked for, so that a small frame cannot make the buffer grow without bound.
    std::size_t limit = kMaxPacketBytes + 1;
    std::size_t in_at = 0;
    std::size_t out_at = 0;
    for (bool done = false; !done;) {
        if (out_at >= 4 && limit == kMaxPacketBytes + 1) {
            limit = std::min<std::size_t>(raw::load_le<std::uint32_t>(out_.data()) + std::size_t{5}, limit);
        }
        if (out_at >= limit) {
            throw std::invalid_argument(
                fmt::format("the {} frame decompresses to more than its flatbuffer's size prefix (or {} MiB) says",
                            name, kMaxPacketBytes >> 20));
        }
        if (out_at == out_.size()) out_.resize(std::min(limit, 2 * out_.size()));
        const std::size_t room = std::min(limit, out_.size()) - out_at;
        std::size_t consumed = 0;
        std::size_t produced = 0;
        if (lz4) {
            std::size_t dst = room;
            std::size_t src = frame.size() - in_at;
            const std::size_t r = LZ4F_decompress(static_cast<LZ4F_dctx*>(lz4_), out_.data() + out_at, &dst,
                                                  frame.data() + in_at, &src, nullptr);
            if (LZ4F_isError(r)) {
                throw std::invalid_argument(fmt::format("the LZ4 frame is corrupt: {}", LZ4F_getErrorName(r)));
            }
            consumed = src;
            produced = dst;
            done = r == 0;
        } else {
            ZSTD_inBuffer in{frame.data(), frame.size(), in_at};
            ZSTD_outBuffer out{out_.data(), out_at + room, out_at};
            const std::size_t r = ZSTD_decompressStream(static_cast<ZSTD_DCtx*>(zstd_), &out, &in);
            if (ZSTD_isError(r)) {
                throw std::invalid_argument(fmt::format("the Zstandard frame is corrupt: {}", ZSTD_getErrorName(r)));
            }
            consumed = in.pos - in_at;
            produced = out.pos - out_at;
            done = r == 0;
        }
        in_at += consumed;
        out_at += produced;
        if (!done && consumed == 0 && produced == 0) {
            throw std::invalid_argument(fmt::format("the {} frame ends early: it is truncated", name));
        }
    }
    if (in_at != frame.size()) {
        throw std::invalid_argument(
            fmt::format("{} byte(s) follow the {} frame: expected one frame per packet", frame.size() - in_at, name));
    }
    return {out_.data(), out_at};
}

PacketWalker::PacketWalker(std::unique_ptr<ByteSource> source, std::uint64_t begin, std::int64_t data_table,
                           Compression compression, std::vector<int> streams)
    : source_(std::move(source)),
      has_table_(data_table >= 0),
      end_(has_table_ ? static_cast<std::uint64_t>(data_table) : source_->size()),
      decompressor_(compression),
      streams_(std::move(streams)),
      position_(begin) {}

void PacketWalker::fail(std::uint64_t offset, std::string problem) const {
    throw InputError(source_->name(), offset, std::move(problem));
}

std::optional<PacketHeader> PacketWalker::next() {
    const std::uint64_t file_end = source_->size();
    const std::uint64_t stop = std::min(end_, file_end);
    if (position_ == end_) return std::nullopt;
    if (position_ + kPacketHeaderBytes > stop) {
        const std::uint64_t left = stop - position_;
        if (has_table_ && stop == end_) {
            fail(position_, fmt::format("{} byte(s) before the FileDataTable at byte {}: expected an 8-byte packet "
                                        "header",
                                        left, end_));
        }
        truncated_ = left;
        if (left == 0) {
            fail(position_, fmt::format("the file ends here, before the FileDataTable the IOHeader places at byte {}: "
                                        "it is truncated",
                                        end_));
        }
        fail(position_, fmt::format("the file is truncated: it ends with {} of a packet header's 8 bytes", left));
    }
    if (source_->position() != position_) source_->seek(position_);
    const std::span<const std::uint8_t> h = source_->next(kPacketHeaderBytes);
    if (h.size() != kPacketHeaderBytes) fail(position_, "the file ends inside a packet header");
    const auto stream = static_cast<std::int32_t>(raw::load_le<std::uint32_t>(h.data()));
    const auto size = static_cast<std::int32_t>(raw::load_le<std::uint32_t>(h.data() + 4));
    if (std::find(streams_.begin(), streams_.end(), stream) == streams_.end()) {
        std::string named;
        for (const int s : streams_) named += fmt::format("{}{}", named.empty() ? "" : ", ", s);
        fail(position_, fmt::format("a packet of stream {}, which the infoNode does not name: expected a packet "
                                    "header of stream {}",
                                    stream, named.empty() ? "(none named)" : named));
    }
    if (size <= 0 || static_cast<std::size_t>(size) > kMaxPacketBytes) {
        fail(position_ + 4,
             fmt::format("a packet of stream {} with size {}: expected 1 to {} bytes", stream, size, kMaxPacketBytes));
    }
    const std::uint64_t body_end = position_ + kPacketHeaderBytes + static_cast<std::uint64_t>(size);
    if (body_end > stop) {
        if (has_table_ && stop == end_) {
            fail(position_ + 4,
                 fmt::format("a packet of {} bytes, which runs past the FileDataTable at byte {}", size, end_));
        }
        truncated_ = file_end - position_;
        fail(position_, fmt::format("the file is truncated: this packet of stream {} declares {} bytes, {} follow",
                                    stream, size, file_end - position_ - kPacketHeaderBytes));
    }
    current_ = {stream, static_cast<std::uint32_t>(size), position_};
    position_ = body_end;
    return current_;
}

std::span<const std::uint8_t> PacketWalker::body(std::string_view identifier) {
    const std::uint64_t at = current_.offset + kPacketHeaderBytes;
    if (source_->position() != at) source_->seek(at);
    const std::span<const std::uint8_t> bytes = source_->next(current_.size);
    if (bytes.size() != current_.size) fail(at, "the file ends inside this packet");
    std::span<const std::uint8_t> fb;
    try {
        fb = decompressor_.decompress(bytes);
    } catch (const std::invalid_argument& e) {
        fail(at, fmt::format("the packet of stream {} ({}): {}", current_.stream, identifier, e.what()));
    }
    decompressed_size_ = fb.size();
    if (fb.size() < 8) {
        fail(at, fmt::format("the packet of stream {} holds {} byte(s): expected a size-prefixed flatbuffer",
                             current_.stream, fb.size()));
    }
    if (const std::uint32_t prefix = raw::load_le<std::uint32_t>(fb.data()); prefix != fb.size() - 4) {
        fail(at, fmt::format("the packet of stream {}: its flatbuffer's size prefix says {} bytes, {} follow it",
                             current_.stream, prefix, fb.size() - 4));
    }
    if (std::memcmp(fb.data() + 8, identifier.data(), 4) != 0) {
        fail(at, fmt::format("the packet of stream {} holds a {} flatbuffer: expected '{}', the type the infoNode "
                             "gives the stream",
                             current_.stream, printable(fb.subspan(8, 4)), identifier));
    }
    return fb;
}

void PacketWalker::not_verified(std::string_view identifier) const {
    fail(current_.offset + kPacketHeaderBytes,
         fmt::format("the packet of stream {} does not verify as a flatbuffer {} (an offset, vector or field lies "
                     "outside its {} bytes, or is misaligned)",
                     current_.stream, table_name(identifier), decompressed_size_));
}

}  // namespace ergbd::detail::aedat4
