#include <bit>

#include "scan_passes.hpp"

namespace ergbd::frames {

void collect_touched(std::span<std::uint64_t> bits, int words_per_row, int width, int height, PixelList& touched) {
    touched.build(height, [&](int y, auto add) {
        std::uint64_t* const words = &bits[static_cast<std::size_t>(y) * static_cast<std::size_t>(words_per_row)];
        for (int w = 0; w < words_per_row; ++w) {
            for (std::uint64_t word = words[w]; word != 0; word &= word - 1) {
                add(static_cast<std::uint32_t>(y * width + w * 64 + std::countr_zero(word)));
            }
            words[w] = 0;
        }
    });
}

}  // namespace ergbd::frames
