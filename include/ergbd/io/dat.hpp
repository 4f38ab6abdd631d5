#pragma once
// Prophesee / Chronocam DAT: a "% key value" text header (Version 2 files add Width and Height, the C++ writer
// "% end"), then one byte of event type and one of record size, then 8-byte little-endian records. Files from
// before headers existed have neither header nor type bytes (read them with --input-format dat).
// Metavision writes CD events and trigger edges to "<name>_cd.dat" and "<name>_trigger.dat".

#include <cstdint>

namespace ergbd::dat {

enum RecordType : std::uint8_t {
    kEvent2d = 0,           ///< the older name of a CD record; same layout
    kEventCd = 12,          ///< u32 t, then u32: x bits 0-13, y bits 14-27, polarity bits 28-31
    kEventExtTrigger = 14,  ///< u32 t, then u32: polarity bits 0-3, channel id bits 26-31
};
inline constexpr std::uint8_t kRecordBytes = 8;
inline constexpr std::uint32_t kCoordMask = 0x3FFF;
inline constexpr unsigned kYShift = 14;
inline constexpr unsigned kPolarityShift = 28;
inline constexpr unsigned kTriggerIdShift = 26;
inline constexpr std::uint32_t kTriggerIdMask = 0x3F;
inline constexpr std::uint32_t kTriggerPolarityMask = 0xF;
inline constexpr std::int64_t kTimeWrap = std::int64_t{1} << 32;  // 32-bit microseconds wrap after ~71.6 min

}  // namespace ergbd::dat
