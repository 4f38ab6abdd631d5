#include <algorithm>
#include <cmath>

#include "depth_filters.hpp"

namespace ergbd::frames {

// A wrong dot's blob lies alone at its depth; a surface's dots have others at theirs around them. The pixels at its
// depth (3%) in the 41 x 41 around it, outside the 5 x 5, are found among each row's depths by their column (they
// are in raster order); enough of them end the search.
std::uint64_t drop_lone_dots(Frame& frame, Support support, const PixelList& candidates, FilterScratch& scratch) {
    constexpr int kWide = 20;
    const int height = frame.depth.rows, width = frame.depth.cols;
    const float* const depth = frame.depth.ptr<float>();
    PixelList& with_depth = scratch.with_depth;  // so that a row holds only what can count
    with_depth.build(height, [&](int y, auto add) {
        for (const std::uint32_t i : candidates.rows(y, y + 1)) {
            if (depth[i] > 0) add(i);
        }
    });
    return drop_where(frame, candidates, scratch, [&](std::uint32_t i, int x, int y) {
        const float z = depth[i];
        int found = 0;
        // Rows nearest first: the search mostly ends there.
        for (int step = 0; step <= 2 * kWide && found < support.wide; ++step) {
            const int yy = y + (step % 2 == 0 ? step / 2 : -(step + 1) / 2);
            if (yy < 0 || yy >= height) continue;
            const std::span<const std::uint32_t> row = with_depth.rows(yy, yy + 1);
            const auto row_start = static_cast<std::uint32_t>(yy * width);
            for (auto c = std::lower_bound(row.begin(), row.end(), row_start + std::max(0, x - kWide));
                 c != row.end() && *c <= row_start + std::min(width - 1, x + kWide); ++c) {
                const int dx = static_cast<int>(*c - row_start) - x;
                if (std::abs(dx) <= 2 && std::abs(yy - y) <= 2) continue;
                found += std::abs(depth[*c] - z) <= 0.03f * z;
            }
        }
        return found < support.wide;
    });
}

}  // namespace ergbd::frames
