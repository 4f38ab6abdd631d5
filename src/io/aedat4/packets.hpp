#pragma once
// AEDAT 4.0 packets: walking them, decompressing one, and its flatbuffer verified before anything reads it.
// Internal to the library.

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <flatbuffers/flatbuffers.h>

#include "../byte_source.hpp"
#include "ergbd/io/aedat4.hpp"

namespace ergbd::detail::aedat4 {

using namespace ergbd::aedat4;

/// The most bytes a packet or the IOHeader may take, compressed or not (16 M events): beyond any packet DV writes,
/// and a bound on what a malformed file can make a reader allocate.
inline constexpr std::size_t kMaxPacketBytes = std::size_t{1} << 28;

// The tables ergbd reads, with the checks flatbuffers' generated Verify() would make (layouts in aedat4.hpp).
struct IoHeaderTable : private flatbuffers::Table {
    [[nodiscard]] std::int32_t compression() const { return GetField<std::int32_t>(io_header::kCompression, 0); }
    [[nodiscard]] std::int64_t data_table_position() const {
        return GetField<std::int64_t>(io_header::kDataTablePosition, -1);
    }
    [[nodiscard]] const flatbuffers::String* info_node() const {
        return GetPointer<const flatbuffers::String*>(io_header::kInfoNode);
    }
    bool Verify(flatbuffers::Verifier& v) const {
        return VerifyTableStart(v) && VerifyField<std::int32_t>(v, io_header::kCompression, 4) &&
               VerifyField<std::int64_t>(v, io_header::kDataTablePosition, 8) &&
               VerifyOffset(v, io_header::kInfoNode) && v.VerifyString(info_node()) && v.EndTable();
    }
};

struct EventPacketTable : private flatbuffers::Table {
    /// The elements: a uint32 count, then the 16-byte events; nullptr if the packet has none.
    [[nodiscard]] const std::uint8_t* elements() const {
        return GetPointer<const std::uint8_t*>(event_packet::kElements);
    }
    bool Verify(flatbuffers::Verifier& v) const {
        return VerifyTableStart(v) && VerifyOffset(v, event_packet::kElements) &&
               (elements() == nullptr || v.VerifyVectorOrString(elements(), sizeof(Event))) && v.EndTable();
    }
};

struct TriggerTable : private flatbuffers::Table {
    [[nodiscard]] std::int64_t timestamp() const { return GetField<std::int64_t>(trigger::kTimestamp, 0); }
    [[nodiscard]] std::int8_t type() const { return GetField<std::int8_t>(trigger::kType, 0); }
    bool Verify(flatbuffers::Verifier& v) const {
        return VerifyTableStart(v) && VerifyField<std::int64_t>(v, trigger::kTimestamp, 8) &&
               VerifyField<std::int8_t>(v, trigger::kType, 1) && v.EndTable();
    }
};

struct TriggerPacketTable : private flatbuffers::Table {
    using Elements = flatbuffers::Vector<flatbuffers::Offset<TriggerTable>>;
    [[nodiscard]] const Elements* elements() const { return GetPointer<const Elements*>(trigger_packet::kElements); }
    bool Verify(flatbuffers::Verifier& v) const {
        return VerifyTableStart(v) && VerifyOffset(v, trigger_packet::kElements) && v.VerifyVector(elements()) &&
               v.VerifyVectorOfTables(elements()) && v.EndTable();
    }
};

/// Undoes a packet's compression: one LZ4 or Zstandard frame (or the bytes as they are), into a buffer that is
/// reused from packet to packet and aligned for the flatbuffer's reads.
class Decompressor {
public:
    explicit Decompressor(Compression compression);
    ~Decompressor();
    Decompressor(const Decompressor&) = delete;
    Decompressor& operator=(const Decompressor&) = delete;

    /// The decompressed bytes of `frame`, valid until the next call. Throws std::invalid_argument saying what is
    /// wrong: a corrupt or truncated frame, bytes after it, or more than its flatbuffer's size prefix (or
    /// kMaxPacketBytes) decompressed.
    std::span<const std::uint8_t> decompress(std::span<const std::uint8_t> frame);

private:
    Compression compression_;
    void* lz4_ = nullptr;   // LZ4F_dctx
    void* zstd_ = nullptr;  // ZSTD_DCtx
    std::vector<std::uint8_t> out_;
};

/// The 8 bytes before each packet.
struct PacketHeader {
    std::int32_t stream = 0;
    std::uint32_t size = 0;    ///< of the (compressed) flatbuffer that follows
    std::uint64_t offset = 0;  ///< of the header in the file
};

/// Walks the packets from the first one to the FileDataTable (or the end of the file), checking each header.
class PacketWalker {
public:
    /// `data_table`: the FileDataTable's position (the packets end there), -1 if there is none (they end with the
    /// file). `streams`: the ids the infoNode names.
    PacketWalker(std::unique_ptr<ByteSource> source, std::uint64_t begin, std::int64_t data_table,
                 Compression compression, std::vector<int> streams);

    /// The next packet's header, or nothing after the last (moving past the previous packet, loaded or not).
    /// Throws InputError for a header cut short, a size beyond the packets' end, or a stream no one named.
    std::optional<PacketHeader> next();
    /// The current packet's flatbuffer, decompressed, its size prefix and identifier checked and the whole buffer
    /// verified as a `Table`. Throws InputError naming the packet's offset if any of it fails.
    template <class Table>
    const Table& load(std::string_view identifier) {
        const std::span<const std::uint8_t> fb = body(identifier);
        flatbuffers::Verifier::Options o;
        o.max_tables = static_cast<flatbuffers::uoffset_t>(kMaxPacketBytes);  // a trigger packet: a table per trigger
        flatbuffers::Verifier verifier(fb.data(), fb.size(), o);
        if (!verifier.VerifySizePrefixedBuffer<Table>(std::string(identifier).c_str())) not_verified(identifier);
        return *flatbuffers::GetSizePrefixedRoot<Table>(fb.data());
    }

    [[nodiscard]] const std::string& name() const { return source_->name(); }
    /// Bytes of the file walked: up to the end of the current packet.
    [[nodiscard]] std::uint64_t position() const { return position_; }
    /// The bytes of a packet the file ends inside, once next() has thrown for it.
    [[nodiscard]] std::uint64_t truncated_bytes() const { return truncated_; }

private:
    std::span<const std::uint8_t> body(std::string_view identifier);
    [[noreturn]] void fail(std::uint64_t offset, std::string problem) const;
    [[noreturn]] void not_verified(std::string_view identifier) const;

    std::unique_ptr<ByteSource> source_;
    bool has_table_;
    std::uint64_t end_;
    Decompressor decompressor_;
    std::vector<int> streams_;
    PacketHeader current_;
    std::uint64_t position_;  // the next header's offset
    std::size_t decompressed_size_ = 0;
    std::uint64_t truncated_ = 0;
};

}  // namespace ergbd::detail::aedat4
