#pragma once
// The filters a frame's depth goes through: noise and pixels that took the wrong line or dot, dropped in depth,
// points and temporal map alike. Each looks only at candidate pixels (every pixel with a depth must be among them)
// and reads the depths as they were before it.

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "ergbd/frames/frame.hpp"
#include "pixel_list.hpp"
#include "stripes.hpp"

namespace ergbd::frames {

/// What backs a depth up. Lines light runs of pixels: 4 neighbours within 2% in the 5 x 5 around it. Dots light
/// small blobs a few pixels apart, so the 5 x 5 sees little more than the dot itself: 2 there, and 12 pixels within
/// 3% in the 41 x 41 around it (outside the 5 x 5), which a wrong dot's blob, alone at its depth, does not have.
struct Support {
    int near = 4;  ///< neighbours within 2% in the 5 x 5
    int wide = 0;  ///< pixels within 3% in the 41 x 41 outside the 5 x 5; 0: not asked
};
inline constexpr Support kLineSupport{4, 0};
inline constexpr Support kDotSupport{2, 12};

/// Memory the filters reuse from frame to frame (no allocation per scan).
struct FilterScratch {
    std::vector<std::vector<std::uint32_t>> dropped;  // per stripe
    cv::Mat1f bordered, far, nearest;
    PixelList with_depth;
};

/// Fewer than `support.near` neighbours within 2% in the 5 x 5, or more than 2% from its median.
std::uint64_t drop_unsupported(Frame& frame, Support support, const PixelList& candidates, FilterScratch& scratch);
/// Beside a surface 10% nearer (within three pixels): a pixel that sees through a silhouette's edge.
std::uint64_t drop_flying_pixels(Frame& frame, const PixelList& candidates, FilterScratch& scratch);
/// Fewer than `support.wide` pixels within 3% in the 41 x 41 outside the 5 x 5 (dots only).
std::uint64_t drop_lone_dots(Frame& frame, Support support, const PixelList& candidates, FilterScratch& scratch);

/// The three in turn (the last for dots only); returns how many depths they dropped.
std::uint64_t filter_depth(Frame& frame, Support support, const PixelList& candidates, FilterScratch& scratch);

/// Empties the candidates with a depth that `drops(index, x, y)`, found stripe by stripe and emptied once every
/// stripe is done (so each filter reads the depths as they were before it). Returns how many.
template <class Drops>
std::uint64_t drop_where(Frame& frame, const PixelList& candidates, FilterScratch& scratch, Drops&& drops) {
    const int width = frame.depth.cols;
    float* const depth = frame.depth.ptr<float>();
    const Stripes stripes(frame.depth.rows);
    scratch.dropped.resize(static_cast<std::size_t>(stripes.count));
    stripes.run([&](int stripe, int y0, int y1) {
        std::vector<std::uint32_t>& out = scratch.dropped[static_cast<std::size_t>(stripe)];
        out.clear();
        for (int y = y0; y < y1; ++y) {
            for (const std::uint32_t i : candidates.rows(y, y + 1)) {
                if (depth[i] > 0 && drops(i, static_cast<int>(i) - y * width, y)) out.push_back(i);
            }
        }
    });
    std::uint64_t count = 0;
    for (const std::vector<std::uint32_t>& list : scratch.dropped) {
        for (const std::uint32_t i : list) {
            depth[i] = 0;
            frame.points.ptr<cv::Vec3f>()[i] = {0, 0, 0};
            frame.temporal.ptr<float>()[i] = -1;
        }
        count += list.size();
    }
    return count;
}

}  // namespace ergbd::frames
