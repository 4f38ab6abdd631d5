#include <cstdlib>

#include "scan_passes.hpp"

namespace ergbd::frames {

// x is written in place: a row's runs are all measured before any of its x changes.
void refine_subpixel(const PixelList& touched, int y0, int y1, const depth::DepthLookup& lookup, ScanVotes& votes) {
    struct Run {
        int k = 0;
        std::uint32_t begin = 0, end = 0;  // in touched.index
        double u = 0, x = 0;               // the centroid's rectified camera u and projector x
    };
    const std::vector<std::int16_t>& best = votes.best;
    std::vector<float>& x = votes.x;
    const std::vector<float>& weight = votes.weight;
    std::vector<Run> runs;
    for (int y = y0; y < y1; ++y) {
        runs.clear();
        const std::uint32_t row_end = touched.row_begin[static_cast<std::size_t>(y) + 1];
        for (std::uint32_t j = touched.row_begin[static_cast<std::size_t>(y)]; j < row_end;) {
            const std::int16_t k = best[touched.index[j]];
            if (k < 0) {
                ++j;
                continue;
            }
            Run run{k, j, j, 0, 0};
            double w = 0;
            // Along the run the pixels are touched, next to each other, and on one line.
            while (run.end < row_end && best[touched.index[run.end]] == k &&
                   touched.index[run.end] == touched.index[j] + (run.end - j)) {
                const std::uint32_t i = touched.index[run.end];
                run.u += weight[i] * lookup.rectified(i).x();
                run.x += weight[i] * x[i];
                w += weight[i];
                ++run.end;
            }
            run.u /= w;
            run.x /= w;
            runs.push_back(run);
            j = run.end;
        }
        for (std::size_t j = 0; j < runs.size(); ++j) {
            double slope_sum = 0;
            int slopes = 0;
            for (const std::size_t o : {j - 1, j + 1}) {
                if (o >= runs.size() || std::abs(runs[o].k - runs[j].k) != 1) continue;
                const double s = (runs[o].x - runs[j].x) / (runs[o].u - runs[j].u);
                if (s > 0.25 && s < 4) {  // 1 on a plane facing the rig; other values: a depth edge between
                    slope_sum += s;
                    ++slopes;
                }
            }
            if (slopes == 0) continue;
            const double slope = slope_sum / slopes;
            for (std::uint32_t m = runs[j].begin; m < runs[j].end; ++m) {
                const std::uint32_t i = touched.index[m];
                x[i] = static_cast<float>(runs[j].x + (lookup.rectified(i).x() - runs[j].u) * slope);
            }
        }
    }
}

}  // namespace ergbd::frames
