// libFuzzer target: the EVT 2.1 decoder on arbitrary words, in both byte orders.
#include "ergbd/io/raw/evt21.hpp"
#include "fuzz_raw_decoders.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace ergbd;
    if (size < 1) return 0;
    const bool legacy = (data[0] & 0x80) != 0;
    const std::size_t chunk = 8 * (1 + data[0] % 32);
    std::vector<EventExtTrigger> triggers;
    raw::evt21::Decoder decoder(fuzz::kGeometry, legacy);
    fuzz::decode_checked(decoder, std::span(data + 1, size - 1), chunk, 1 + data[0] % 67, triggers);
    return 0;
}
