#pragma once
// The passes that turn a scan's per-pixel state into its frame, in the order ScanAccumulator runs them. Each works
// on a stripe of rows (stripes.hpp) and visits only the pixels the scan touched.

#include <array>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "ergbd/colour/response.hpp"
#include "ergbd/depth/lookup.hpp"
#include "ergbd/frames/frame.hpp"
#include "pixel_list.hpp"

namespace ergbd::frames {

/// A pixel's state over the open scan: the depth patterns its ON events named, with their counts, and what it
/// answered to the colour patterns. 32 bytes, aligned: an event's update touches one cache line.
struct alignas(32) PixelScan {
    std::array<std::int16_t, 4> k{-1, -1, -1, -1};
    std::array<std::uint16_t, 4> count{};
    colour::PixelAnswer answer;
};
static_assert(sizeof(PixelScan) == 32);

/// Per pixel of the image: the depth pattern it takes (-1 none), that pattern's rectified projector x, and how many
/// of its events named it (the weight of its x in a sub-pixel run).
struct ScanVotes {
    std::vector<std::int16_t> best;
    std::vector<float> x, weight;
};

/// A pattern's change of mind by the re-vote: the pixel and its new pattern (-1: it reaches no projector x).
using Revote = std::pair<std::uint32_t, std::int16_t>;

/// The pixels whose bit is set (a bit per pixel, rows padded to whole words), in raster order; clears the bits.
void collect_touched(std::span<std::uint64_t> bits, int words_per_row, int width, int height, PixelList& touched);

/// Sets rows y0 .. y1 - 1 of the frame's images that exist to none: depth 0, points 0, colour and temporal -1.
void empty_rows(Frame& scan, int y0, int y1);

/// Rows y0 .. y1 - 1: each touched pixel's pattern is the one most of its events named, with its projector x; the
/// other pixels' is -1. Returns the events that named neither that pattern nor (lines) one beside it.
std::uint64_t vote(std::span<const PixelScan> pixels, const PixelList& touched, int y0, int y1,
                   const depth::DepthLookup& lookup, ScanVotes& votes);

/// Each of `touched`'s colour from its answers, into `colour` (CV_32FC3).
void colour_pixels(std::span<const PixelScan> pixels, std::span<const std::uint32_t> touched,
                   const colour::Response& response, cv::Mat& colour);

/// A pixel's pattern by the vote of its neighbours: a line's column, three rows up and down (a line is lit along
/// the column), or a dot's 3 x 3. Rows y0 .. y1 - 1; the changes are listed (x updated), for the caller to apply
/// once every stripe has voted.
void revote(std::span<const PixelScan> pixels, const PixelList& touched, int y0, int y1,
            const depth::DepthLookup& lookup, ScanVotes& votes, std::vector<Revote>& changes);

/// Rows y0 .. y1 - 1: each pixel of a run (neighbours on one row with one pattern) gets its own projector x from
/// the run's centroid and the slope to the neighbouring patterns' runs.
void refine_subpixel(const PixelList& touched, int y0, int y1, const depth::DepthLookup& lookup, ScanVotes& votes);

/// Depth, point and temporal value of each of `touched` from its pattern and projector x.
void triangulate(std::span<const std::uint32_t> touched, const depth::DepthLookup& lookup, const ScanVotes& votes,
                 Frame& scan);

/// One frame from consecutive scans' frames: depth the median of the scans that have one (points along the pixel's
/// ray), colour the mean, the temporal map the last scan's.
Frame average_scans(std::span<const Frame> scans, const depth::DepthLookup& lookup);

}  // namespace ergbd::frames
