#pragma once
// Builds AEDAT 4.0 files byte by byte for the tests, the benchmark and the fuzz seed, as DV's recorder lays them
// out: the version line, the size-prefixed IOHeader, packets of (stream id, size, compressed size-prefixed
// flatbuffer), then the FileDataTable, compressed as the packets. Written from the format's description with
// flatbuffers' builder, apart from the library's reader (src/io/aedat4/), whose slots and layouts it does not use.

#include <cstdint>
#include <cstring>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include <flatbuffers/flatbuffers.h>
#include <lz4frame.h>
#include <zstd.h>

#include "ergbd/io/events.hpp"

namespace ergbd::test::aedat4 {

enum class Compression { None = 0, Lz4 = 1, Lz4High = 2, Zstd = 3, ZstdHigh = 4 };

struct Stream {
    int id = 0;
    std::string type;  // "EVTS", "TRIG", "IMUS", "FRME"
    std::string name;  // "events", "triggers", ...
    Geometry geometry;
};

struct Trigger {
    timestamp_us t = 0;
    std::int8_t type = 0;  // 1 EXTERNAL_SIGNAL_RISING_EDGE, 2 ..._FALLING_EDGE, 3 ..._PULSE, 6 APS_FRAME_START, ...
};

/// One packet as the FileDataTable indexes it.
struct PacketEntry {
    std::int64_t byte_offset = 0;  // of the packet's flatbuffer, after its 8-byte header
    std::int32_t stream = 0;
    std::int32_t size = 0;
    std::int64_t elements = 0;
    timestamp_us first_t = 0;
    timestamp_us last_t = 0;
};

inline std::vector<std::uint8_t> compress(Compression c, std::span<const std::uint8_t> bytes) {
    std::vector<std::uint8_t> out;
    if (c == Compression::None) return {bytes.begin(), bytes.end()};
    if (c == Compression::Lz4 || c == Compression::Lz4High) {
        LZ4F_preferences_t prefs{};
        prefs.compressionLevel = c == Compression::Lz4High ? 9 : 0;
        out.resize(LZ4F_compressFrameBound(bytes.size(), &prefs));
        const std::size_t n = LZ4F_compressFrame(out.data(), out.size(), bytes.data(), bytes.size(), &prefs);
        if (LZ4F_isError(n)) throw std::runtime_error(LZ4F_getErrorName(n));
        out.resize(n);
    } else {
        out.resize(ZSTD_compressBound(bytes.size()));
        const std::size_t n =
            ZSTD_compress(out.data(), out.size(), bytes.data(), bytes.size(), c == Compression::ZstdHigh ? 19 : 3);
        if (ZSTD_isError(n)) throw std::runtime_error(ZSTD_getErrorName(n));
        out.resize(n);
    }
    return out;
}

inline std::vector<std::uint8_t> finished(flatbuffers::FlatBufferBuilder& fbb) {
    return {fbb.GetBufferPointer(), fbb.GetBufferPointer() + fbb.GetSize()};
}

/// An EventPacket: table { elements: [struct Event {int64 timestamp; int16 x; int16 y; bool polarity;}] }, each
/// struct 16 bytes (3 of padding), the vector 8-byte aligned.
inline std::vector<std::uint8_t> event_packet(std::span<const EventCD> events) {
    flatbuffers::FlatBufferBuilder fbb(64 + 16 * events.size());
    std::vector<std::uint8_t> structs(16 * events.size(), 0);
    for (std::size_t i = 0; i < events.size(); ++i) {
        std::uint8_t* s = structs.data() + 16 * i;
        const auto x = static_cast<std::int16_t>(events[i].x);
        const auto y = static_cast<std::int16_t>(events[i].y);
        std::memcpy(s, &events[i].t, 8);
        std::memcpy(s + 8, &x, 2);
        std::memcpy(s + 10, &y, 2);
        s[12] = static_cast<std::uint8_t>(events[i].p);
    }
    fbb.ForceVectorAlignment(events.size(), 16, 8);
    fbb.StartVector(events.size(), 16);
    fbb.PushBytes(structs.data(), structs.size());
    const flatbuffers::uoffset_t vec = fbb.EndVector(events.size());
    const flatbuffers::uoffset_t table = fbb.StartTable();
    fbb.AddOffset(4, flatbuffers::Offset<void>(vec));
    fbb.FinishSizePrefixed(flatbuffers::Offset<void>(fbb.EndTable(table)), "EVTS");
    return finished(fbb);
}

/// A TriggerPacket: table { elements: [table Trigger {timestamp: int64; type: int8}] }.
inline std::vector<std::uint8_t> trigger_packet(std::span<const Trigger> triggers) {
    flatbuffers::FlatBufferBuilder fbb;
    fbb.ForceDefaults(true);
    std::vector<flatbuffers::Offset<void>> tables;
    for (const Trigger& t : triggers) {
        const flatbuffers::uoffset_t start = fbb.StartTable();
        fbb.AddElement<std::int64_t>(4, t.t);
        fbb.AddElement<std::int8_t>(6, t.type);
        tables.emplace_back(fbb.EndTable(start));
    }
    const auto vec = fbb.CreateVector(tables);
    const flatbuffers::uoffset_t table = fbb.StartTable();
    fbb.AddOffset(4, vec);
    fbb.FinishSizePrefixed(flatbuffers::Offset<void>(fbb.EndTable(table)), "TRIG");
    return finished(fbb);
}

/// A packet of another type, which the reader only steps over: an empty table with the type's identifier.
inline std::vector<std::uint8_t> opaque_packet(const std::string& identifier) {
    flatbuffers::FlatBufferBuilder fbb;
    fbb.FinishSizePrefixed(flatbuffers::Offset<void>(fbb.EndTable(fbb.StartTable())), identifier.c_str());
    return finished(fbb);
}

inline std::string info_node(const std::vector<Stream>& streams) {
    std::string xml = "<dv version=\"2.0\">\n    <node name=\"outInfo\" path=\"/mainloop/Recorder/outInfo/\">\n";
    for (const Stream& s : streams) {
        const std::string path = "/mainloop/Recorder/outInfo/" + std::to_string(s.id) + "/";
        xml += "        <node name=\"" + std::to_string(s.id) + "\" path=\"" + path + "\">\n";
        xml += "            <attr key=\"originalOutputName\" type=\"string\">" + s.name + "</attr>\n";
        xml += "            <attr key=\"typeIdentifier\" type=\"string\">" + s.type + "</attr>\n";
        xml += "            <node name=\"info\" path=\"" + path + "info/\">\n";
        if (s.geometry.known()) {
            xml += "                <attr key=\"sizeX\" type=\"int\">" + std::to_string(s.geometry.width) + "</attr>\n";
            xml +=
                "                <attr key=\"sizeY\" type=\"int\">" + std::to_string(s.geometry.height) + "</attr>\n";
        }
        xml += "                <attr key=\"source\" type=\"string\">Test_Camera</attr>\n";
        xml += "            </node>\n        </node>\n";
    }
    return xml + "    </node>\n</dv>\n";
}

/// IOHeader: table { compression: int32; dataTablePosition: int64; infoNode: string }, identifier "IOHE".
inline std::vector<std::uint8_t> io_header(Compression c, std::int64_t data_table, const std::string& info) {
    flatbuffers::FlatBufferBuilder fbb;
    fbb.ForceDefaults(true);  // the position is there (rewritten when the recording closes), even when -1
    const auto text = fbb.CreateString(info);
    const flatbuffers::uoffset_t table = fbb.StartTable();
    fbb.AddElement<std::int64_t>(6, data_table);
    fbb.AddOffset(8, text);
    fbb.AddElement<std::int32_t>(4, static_cast<std::int32_t>(c));
    fbb.FinishSizePrefixed(flatbuffers::Offset<void>(fbb.EndTable(table)), "IOHE");
    return finished(fbb);
}

/// FileDataTable: table { Table: [table FileDataDefinition {ByteOffset: int64; PacketInfo: struct {int32 StreamID;
/// int32 Size}; NumElements: int64; TimestampStart: int64; TimestampEnd: int64}] }, identifier "FTAB".
inline std::vector<std::uint8_t> file_data_table(const std::vector<PacketEntry>& entries) {
    struct PacketInfo {
        std::int32_t stream;
        std::int32_t size;
    };
    flatbuffers::FlatBufferBuilder fbb;
    std::vector<flatbuffers::Offset<void>> tables;
    for (const PacketEntry& e : entries) {
        const flatbuffers::uoffset_t start = fbb.StartTable();
        fbb.AddElement<std::int64_t>(4, e.byte_offset);
        fbb.AddElement<std::int64_t>(8, e.elements);
        fbb.AddElement<std::int64_t>(10, e.first_t);
        fbb.AddElement<std::int64_t>(12, e.last_t);
        const PacketInfo info{e.stream, e.size};
        fbb.AddStruct(6, &info);
        tables.emplace_back(fbb.EndTable(start));
    }
    const auto vec = fbb.CreateVector(tables);
    const flatbuffers::uoffset_t table = fbb.StartTable();
    fbb.AddOffset(4, vec);
    fbb.FinishSizePrefixed(flatbuffers::Offset<void>(fbb.EndTable(table)), "FTAB");
    return finished(fbb);
}

/// Lays out a file: add packets in file order, then bytes().
class FileBuilder {
public:
    FileBuilder(Compression compression, std::vector<Stream> streams)
        : compression_(compression), streams_(std::move(streams)) {}

    FileBuilder& events(int stream, std::span<const EventCD> events) {
        return packet(stream, event_packet(events), static_cast<std::int64_t>(events.size()),
                      events.empty() ? 0 : events.front().t, events.empty() ? 0 : events.back().t);
    }
    FileBuilder& triggers(int stream, std::span<const Trigger> triggers) {
        return packet(stream, trigger_packet(triggers), static_cast<std::int64_t>(triggers.size()),
                      triggers.empty() ? 0 : triggers.front().t, triggers.empty() ? 0 : triggers.back().t);
    }
    /// Any flatbuffer, compressed as the file says.
    FileBuilder& packet(int stream, const std::vector<std::uint8_t>& flatbuffer, std::int64_t elements = 0,
                        timestamp_us first_t = 0, timestamp_us last_t = 0) {
        const std::vector<std::uint8_t> body = compress(compression_, flatbuffer);
        entries_.push_back({static_cast<std::int64_t>(packets_.size() + 8), stream,
                            static_cast<std::int32_t>(body.size()), elements, first_t, last_t});
        append32(packets_, static_cast<std::uint32_t>(stream));
        append32(packets_, static_cast<std::uint32_t>(body.size()));
        packets_.insert(packets_.end(), body.begin(), body.end());
        return *this;
    }

    /// The whole file; `with_table`: the FileDataTable at the end, which the IOHeader points at (else -1).
    [[nodiscard]] std::vector<std::uint8_t> bytes(bool with_table = true) const {
        const std::string info = info_node(streams_);
        const std::size_t header_end = 14 + io_header(compression_, 0, info).size();
        const std::int64_t table_at = with_table ? static_cast<std::int64_t>(header_end + packets_.size()) : -1;
        std::vector<std::uint8_t> out{'#', '!', 'A', 'E', 'R', '-', 'D', 'A', 'T', '4', '.', '0', '\r', '\n'};
        const std::vector<std::uint8_t> header = io_header(compression_, table_at, info);
        out.insert(out.end(), header.begin(), header.end());
        const std::size_t first_packet = out.size();
        out.insert(out.end(), packets_.begin(), packets_.end());
        if (with_table) {
            std::vector<PacketEntry> entries = entries_;
            for (PacketEntry& e : entries) e.byte_offset += static_cast<std::int64_t>(first_packet);
            const std::vector<std::uint8_t> table = compress(compression_, file_data_table(entries));
            out.insert(out.end(), table.begin(), table.end());
        }
        return out;
    }
    /// The offset of the first packet's header in bytes().
    [[nodiscard]] std::size_t first_packet() const {
        return 14 + io_header(compression_, 0, info_node(streams_)).size();
    }

private:
    static void append32(std::vector<std::uint8_t>& out, std::uint32_t v) {
        for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
    }

    Compression compression_;
    std::vector<Stream> streams_;
    std::vector<std::uint8_t> packets_;
    std::vector<PacketEntry> entries_;
};

}  // namespace ergbd::test::aedat4
