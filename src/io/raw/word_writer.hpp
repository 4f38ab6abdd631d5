#pragma once
// Appending little-endian words to a byte buffer, for the encoders.

#include <cstdint>
#include <cstring>
#include <vector>

namespace ergbd::raw {

template <class Word>
inline void append_word(std::vector<std::uint8_t>& out, Word w) {
    const std::size_t n = out.size();
    out.resize(n + sizeof w);
    std::memcpy(out.data() + n, &w, sizeof w);
}

}  // namespace ergbd::raw
