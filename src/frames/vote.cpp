#include <algorithm>
#include <cstdlib>

#include "scan_passes.hpp"

namespace ergbd::frames {

std::uint64_t vote(std::span<const PixelScan> pixels, const PixelList& touched, int y0, int y1,
                   const depth::DepthLookup& lookup, ScanVotes& votes) {
    const auto width = static_cast<std::ptrdiff_t>(lookup.width());
    std::fill(votes.best.begin() + y0 * width, votes.best.begin() + y1 * width, std::int16_t{-1});
    std::uint64_t rejected = 0;
    for (const std::uint32_t i : touched.rows(y0, y1)) {
        const PixelScan& px = pixels[i];
        std::size_t b = 0;
        for (std::size_t s = 1; s < px.k.size(); ++s) {
            if (px.count[s] > px.count[b]) b = s;
        }
        if (px.count[b] == 0) continue;
        votes.best[i] = px.k[b];
        bool ambiguous = false;
        votes.x[i] = lookup.lines() ? lookup.line_x(px.k[b], i) : lookup.dot_x(px.k[b], i, ambiguous);
        votes.weight[i] = px.count[b];
        for (std::size_t s = 0; s < px.k.size(); ++s) {
            const bool neighbour = lookup.lines() && std::abs(px.k[s] - px.k[b]) == 1;
            if (s != b && !neighbour) rejected += px.count[s];
        }
    }
    return rejected;
}

}  // namespace ergbd::frames
