#include <cmath>

#include "depth_filters.hpp"

namespace ergbd::frames {

// True surfaces give runs along each line; a depth that its neighbourhood does not back up is noise or a pixel that
// took the wrong line.
std::uint64_t drop_unsupported(Frame& frame, Support support, const PixelList& candidates, FilterScratch& scratch) {
    const float* const depth = frame.depth.ptr<float>();
    // Bordered with empty pixels, so that every neighbourhood is a whole 5 x 5 (a fixed loop the compiler unrolls).
    cv::copyMakeBorder(frame.depth, scratch.bordered, 2, 2, 2, 2, cv::BORDER_CONSTANT, cv::Scalar(0));
    const cv::Mat1f& bordered = scratch.bordered;
    return drop_where(frame, candidates, scratch, [&](std::uint32_t i, int x, int y) {
        const float z = depth[i];
        // The median m of the neighbourhood is within 2% of z (z / 1.02 <= m <= z / 0.98) exactly when at most
        // half of the depths lie below z / 1.02 and more than half at or below z / 0.98: counts, no sorting.
        const float low = z / 1.02f, high = z / 0.98f;
        int found = 0, agree = -1, below = 0, at_most = 0;  // agree: not itself
        for (int dy = 0; dy < 5; ++dy) {
            const float* near = bordered[y + dy] + x;  // rows y - 2 .. y + 2, columns x - 2 .. x + 2
            for (int dx = 0; dx < 5; ++dx) {
                // Without branches: most neighbours are empty, in no pattern a predictor could learn.
                const float d = near[dx];
                const int has = d > 0;
                found += has;
                agree += has & (std::abs(d - z) <= 0.02f * z);
                below += has & (d < low);
                at_most += has & (d <= high);
            }
        }
        return !(agree >= support.near && below <= found / 2 && at_most > found / 2);
    });
}

}  // namespace ergbd::frames
