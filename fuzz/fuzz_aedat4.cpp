// libFuzzer target: AEDAT 4.0 files (version line, IOHeader and its infoNode XML, packet headers, LZ4 frames,
// flatbuffers) through the streaming reader, both streams' cursors over the same bytes.
#include "fuzz_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    ergbd::fuzz::read_checked(data, size, {.format = ergbd::EventFormat::Aedat4}, 1 + size % 7);
    return 0;
}
