// libFuzzer target: the EVT 3.0 decoder on arbitrary words, and the encoder's round trip of what it decoded.
#include "ergbd/io/raw/evt3.hpp"
#include "fuzz_raw_decoders.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    ergbd::fuzz::decode_and_round_trip<ergbd::raw::evt3::Decoder, ergbd::raw::evt3::Encoder>(data, size);
    return 0;
}
