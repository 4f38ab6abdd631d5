#include <algorithm>
#include <cmath>

#include "scan_passes.hpp"

namespace ergbd::frames {

// A late or early event (jitter, a dim pixel's slow photoreceptor) names the pattern before or after its own, and
// its neighbours outvote it.
void revote(std::span<const PixelScan> pixels, const PixelList& touched, int y0, int y1,
            const depth::DepthLookup& lookup, ScanVotes& votes, std::vector<Revote>& changes) {
    const int width = lookup.width(), height = lookup.height(), patterns = lookup.depth_patterns();
    const int rx = lookup.lines() ? 0 : 1, ry = lookup.lines() ? 3 : 1;
    std::vector<std::int16_t>& best = votes.best;
    changes.clear();
    for (int y = y0; y < y1; ++y) {
        for (const std::uint32_t i : touched.rows(y, y + 1)) {
            if (best[i] < 0) continue;
            const int x = static_cast<int>(i) - y * width;
            const int dy0 = std::max(-ry, -y), dy1 = std::min(ry, height - 1 - y);
            const int dx0 = std::max(-rx, -x), dx1 = std::min(rx, width - 1 - x);
            // Where every neighbour's own winner is this pixel's (or it has none), each one's count for it is its
            // largest, so their sum is too: the pixel keeps its pattern. Most pixels; the vote is for the others.
            bool agree = true;
            for (int dy = dy0; dy <= dy1 && agree; ++dy) {
                for (int dx = dx0; dx <= dx1; ++dx) {
                    const std::int16_t k = best[static_cast<std::size_t>((y + dy) * width + x + dx)];
                    agree = agree && (k < 0 || k == best[i]);
                }
            }
            if (agree) continue;
            // Votes for the patterns best - 1, best and best + 1; the pixel's own count twice.
            std::array<int, 3> score{};
            const auto add_votes = [&](std::size_t at) {
                if (best[at] < 0) return;  // no depth event there (only the changes change best)
                const PixelScan& px = pixels[at];
                for (std::size_t s = 0; s < px.k.size(); ++s) {
                    const int d = px.k[s] - best[i] + 1;
                    if (px.k[s] >= 0 && d >= 0 && d <= 2) score[static_cast<std::size_t>(d)] += px.count[s];
                }
            };
            add_votes(i);
            for (int dy = dy0; dy <= dy1; ++dy) {
                for (int dx = dx0; dx <= dx1; ++dx) add_votes(static_cast<std::size_t>((y + dy) * width + x + dx));
            }
            int best_score = -1, best_k = best[i];
            for (int k = best[i] - 1; k <= best[i] + 1; ++k) {
                if (k < 0 || k >= patterns) continue;
                const int sc = score[static_cast<std::size_t>(k - best[i] + 1)];
                if (sc > best_score || (sc == best_score && k == best[i])) {
                    best_score = sc;
                    best_k = k;
                }
            }
            if (best_k == best[i]) continue;
            // x is no neighbour's vote: it changes now, the pattern once every pixel has voted.
            bool ambiguous = false;
            votes.x[i] = lookup.lines() ? lookup.line_x(best_k, i) : lookup.dot_x(best_k, i, ambiguous);
            changes.emplace_back(i, std::isnan(votes.x[i]) ? std::int16_t{-1} : static_cast<std::int16_t>(best_k));
        }
    }
}

}  // namespace ergbd::frames
