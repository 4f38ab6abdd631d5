#pragma once
// iniVation AEDAT 4.0 (DV, dv-processing; DVXplorer and DAVIS cameras): the version line "#!AER-DAT4.0\r\n", then
// the IOHeader, then packets, then optionally the FileDataTable. Every flatbuffer is size-prefixed (a little-endian
// uint32 of the bytes that follow). The IOHeader (uncompressed, identifier "IOHE") gives the compression of every
// packet, the byte offset of the FileDataTable (-1: none) and the infoNode, an XML text naming each stream (its id,
// type identifier and, for events and frames, the sensor's sizeX and sizeY). A packet is an 8-byte header (int32
// stream id, int32 size of what follows), then its flatbuffer, compressed as one LZ4 or Zstandard frame unless the
// compression is NONE. The FileDataTable (identifier "FTAB", compressed as the packets) indexes every packet.
// docs/io.md says where each fact was read.

#include <array>
#include <cstdint>
#include <string_view>

namespace ergbd::aedat4 {

inline constexpr std::string_view kVersionLine = "#!AER-DAT4.0\r\n";
inline constexpr std::uint64_t kHeaderSizeOffset = kVersionLine.size();  ///< the IOHeader's size prefix
inline constexpr std::size_t kPacketHeaderBytes = 8;                     ///< int32 stream id, int32 size

enum class Compression : std::int32_t { None = 0, Lz4 = 1, Lz4High = 2, Zstd = 3, ZstdHigh = 4 };
inline constexpr std::array<std::string_view, 5> kCompressionNames{"NONE", "LZ4", "LZ4_HIGH", "ZSTD", "ZSTD_HIGH"};

// The flatbuffers' file identifiers: the IOHeader, the FileDataTable, and the packets of each stream type.
inline constexpr std::string_view kIoHeaderId = "IOHE";
inline constexpr std::string_view kFileDataTableId = "FTAB";
inline constexpr std::string_view kEventsId = "EVTS";
inline constexpr std::string_view kTriggersId = "TRIG";
inline constexpr std::string_view kImuId = "IMUS";
inline constexpr std::string_view kFrameId = "FRME";

// Table fields, as flatbuffers' vtable offsets (4 + 2 x the field's index in the schema).
namespace io_header {
inline constexpr std::uint16_t kCompression = 4;        ///< int32 Compression, default NONE
inline constexpr std::uint16_t kDataTablePosition = 6;  ///< int64 byte offset of the FileDataTable, default -1
inline constexpr std::uint16_t kInfoNode = 8;           ///< string, the streams as XML
}  // namespace io_header
namespace event_packet {
inline constexpr std::uint16_t kElements = 4;  ///< vector of struct Event
}
namespace trigger_packet {
inline constexpr std::uint16_t kElements = 4;  ///< vector of table Trigger
}
namespace trigger {
inline constexpr std::uint16_t kTimestamp = 4;  ///< int64 us
inline constexpr std::uint16_t kType = 6;       ///< int8 TriggerType, default TIMESTAMP_RESET
}  // namespace trigger
namespace file_data_definition {
inline constexpr std::uint16_t kByteOffset = 4;       ///< int64, of the packet's flatbuffer (after its header)
inline constexpr std::uint16_t kPacketInfo = 6;       ///< struct PacketHeader {int32 stream id; int32 size}
inline constexpr std::uint16_t kNumElements = 8;      ///< int64
inline constexpr std::uint16_t kTimestampStart = 10;  ///< int64 us, the packet's first element
inline constexpr std::uint16_t kTimestampEnd = 12;    ///< int64 us, its last
}  // namespace file_data_definition
namespace file_data_table {
inline constexpr std::uint16_t kTable = 4;  ///< vector of table FileDataDefinition
}

/// One element of an EventPacket: a flatbuffers struct, so 8-byte aligned with 3 bytes of padding at the end.
struct Event {
    std::int64_t timestamp;  ///< us (Unix time as DV records it)
    std::int16_t x;
    std::int16_t y;
    std::uint8_t polarity;  ///< bool: 1 ON, 0 OFF
    std::uint8_t padding[3];
};
static_assert(sizeof(Event) == 16 && alignof(Event) == 8);

/// Trigger::type. Only the external input's edges are trigger edges in ergbd; the rest are counted.
enum TriggerType : std::int8_t {
    kTimestampReset = 0,
    kExternalSignalRisingEdge = 1,   ///< the External Input module saw a rising edge
    kExternalSignalFallingEdge = 2,  ///< ... a falling edge
    kExternalSignalPulse = 3,        ///< ... a pulse (one timestamp, no width)
    kExternalGeneratorRisingEdge = 4,
    kExternalGeneratorFallingEdge = 5,
    kApsFrameStart = 6,
    kApsFrameEnd = 7,
    kApsExposureStart = 8,
    kApsExposureEnd = 9,
};
inline constexpr std::array<std::string_view, 10> kTriggerTypeNames{
    "TIMESTAMP_RESET",
    "EXTERNAL_SIGNAL_RISING_EDGE",
    "EXTERNAL_SIGNAL_FALLING_EDGE",
    "EXTERNAL_SIGNAL_PULSE",
    "EXTERNAL_GENERATOR_RISING_EDGE",
    "EXTERNAL_GENERATOR_FALLING_EDGE",
    "APS_FRAME_START",
    "APS_FRAME_END",
    "APS_EXPOSURE_START",
    "APS_EXPOSURE_END",
};

}  // namespace ergbd::aedat4
