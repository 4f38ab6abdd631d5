// libFuzzer target: DAT files (header, type and size bytes, records) through the streaming reader.
#include "fuzz_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    ergbd::fuzz::read_checked(data, size, {.format = ergbd::EventFormat::Dat}, 1 + size % 7);
    return 0;
}
