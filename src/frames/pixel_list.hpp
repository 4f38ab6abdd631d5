#pragma once
// Some pixels of an image in raster order, row by row: what a scan's passes visit instead of the whole image (a
// quarter of it on a typical scene), so that the neighbours a vote or a filter reads are in cache.

#include <cstdint>
#include <span>
#include <vector>

namespace ergbd::frames {

/// Row y's pixels are index[row_begin[y]] .. index[row_begin[y + 1] - 1] (index = y * width + x).
struct PixelList {
    std::vector<std::uint32_t> index;
    std::vector<std::uint32_t> row_begin;  ///< rows + 1 entries

    /// Rebuilds the list: for_row(y, add) calls add(index) for each of row y's pixels, in raster order.
    template <class ForRow>
    void build(int rows, ForRow&& for_row) {
        index.clear();
        row_begin.assign(static_cast<std::size_t>(rows) + 1, 0);
        const auto add = [this](std::uint32_t i) { index.push_back(i); };
        for (int y = 0; y < rows; ++y) {
            for_row(y, add);
            row_begin[static_cast<std::size_t>(y) + 1] = static_cast<std::uint32_t>(index.size());
        }
    }
    /// The pixels of rows y0 .. y1 - 1.
    [[nodiscard]] std::span<const std::uint32_t> rows(int y0, int y1) const {
        return {index.data() + row_begin[static_cast<std::size_t>(y0)],
                index.data() + row_begin[static_cast<std::size_t>(y1)]};
    }
};

}  // namespace ergbd::frames
