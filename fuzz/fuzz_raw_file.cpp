// libFuzzer target: a whole RAW file (header and data) through format detection and the streaming reader.
#include "fuzz_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    ergbd::fuzz::read_checked(data, size, {}, 1 + size % 13);
    return 0;
}
