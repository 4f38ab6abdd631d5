// libFuzzer target: CSV text through the streaming reader.
#include "fuzz_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    ergbd::fuzz::read_checked(data, size, {.format = ergbd::EventFormat::Csv}, 1 + size % 5);
    return 0;
}
