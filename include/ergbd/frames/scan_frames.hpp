#pragma once
// From tagged events to frames: per pixel and scan, one refined depth and one colour; a depth map, a colour image,
// a temporal map and a point cloud per completed scan (or averaged over several).
//
// Depth per pixel: the depth pattern most of its ON events name wins; events of other patterns that are not its
// neighbours are rejected as outliers. Sub-pixel refinement: along each camera row, the pixels lit by one line (or
// one dot) form a run whose centroid is where the line's (dot's) centre falls; between the centroids of neighbouring
// patterns' runs the projector's x varies smoothly, so each pixel gets x = x_line + (u - centroid) * slope, the
// slope from the neighbouring runs (none at a depth edge: the pixel keeps the line's x). Dots qualify because a
// dot's neighbour along a row of dots is the next pattern's (pattern/sequence.hpp).
//
// Colour per pixel: what the pixel answered to each of the red, green and blue patterns (colour::ChannelAnswer),
// turned into linear RGB by the colour response (colour/response.hpp).

#include <array>
#include <cstdint>
#include <deque>
#include <functional>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "ergbd/colour/response.hpp"
#include "ergbd/tag/tagger.hpp"

namespace ergbd::frames {

struct FrameOptions {
    bool subpixel = true;
    /// The paper's frames: each pixel the depth of the pattern most of its events name, at the line's (dot's) centre;
    /// no neighbours' votes, sub-pixel refinement or filters. About twice as fast, far noisier.
    bool raw = false;
    int average_scans = 1;  ///< each frame averages this many consecutive scans (depth: median, colour: mean)
    std::optional<colour::Response> colour;  ///< else the rig's
    /// Called as each scan closes with every pixel's answers to the colour patterns (calib/colour.hpp fits on them).
    std::function<void(std::int32_t scan, const std::vector<colour::PixelAnswer>& answers)> on_scan_answers;
};

struct Frame {
    std::int64_t first_scan = 0, last_scan = 0;
    timestamp_us start = 0, end = 0;  ///< the scans' span (pattern times)
    int sequence = 0;
    cv::Mat depth;               ///< CV_32F, camera-frame Z in mm, 0 none
    cv::Mat points;              ///< CV_32FC3, camera-frame X, Y, Z in mm (Z 0 none)
    cv::Mat colour;              ///< CV_32FC3, linear RGB 0..1 (R, G, B order), negative none
    cv::Mat temporal;            ///< CV_32F, the pixel's depth pattern normalised to 0..1, negative none
    std::uint64_t rejected = 0;  ///< depth events that disagreed with their pixel's others
    std::uint64_t isolated = 0;  ///< pixels dropped because their neighbourhood did not back their depth up
};

struct FrameStats {
    std::uint64_t scans = 0;
    std::uint64_t frames = 0;
    std::uint64_t rejected = 0;
    std::uint64_t isolated = 0;
};

/// Some pixels of an image in raster order, row by row: row y's are index[row_begin[y]] .. index[row_begin[y + 1] - 1]
/// (index = y * width + x).
struct PixelList {
    std::vector<std::uint32_t> index;
    std::vector<std::uint32_t> row_begin;  ///< rows + 1 entries
    void clear(int rows) {
        index.clear();
        row_begin.assign(static_cast<std::size_t>(rows) + 1, 0);
    }
};

/// What backs a depth up. Lines light runs of pixels: 4 neighbours within 2% in the 5 x 5 around it. Dots light
/// small blobs a few pixels apart, so the 5 x 5 sees little more than the dot itself: 2 there, and 12 pixels within
/// 3% in the 41 x 41 around it (outside the 5 x 5), which a wrong dot's blob, alone at its depth, does not have.
struct Support {
    int near = 4;  ///< neighbours within 2% in the 5 x 5
    int wide = 0;  ///< pixels within 3% in the 41 x 41 outside the 5 x 5; 0: not asked
};
inline constexpr Support kLineSupport{4, 0};
inline constexpr Support kDotSupport{2, 12};

/// Drops depths their neighbourhood does not back up (`support`; and more than 2% from the median of the 5 x 5),
/// then depths beside a surface 10% nearer (flying pixels at silhouettes), in depth (CV_32F), points and temporal
/// alike. Returns how many.
std::uint64_t drop_unsupported(cv::Mat& depth, cv::Mat& points, cv::Mat& temporal, Support support);
/// The same, looking only at `candidates` (every pixel with a depth must be among them).
std::uint64_t drop_unsupported(cv::Mat& depth, cv::Mat& points, cv::Mat& temporal, Support support,
                               const PixelList& candidates);

class ScanAccumulator {
public:
    ScanAccumulator(tag::Tagger& tagger, FrameOptions options);
    /// Tagged events in time order; a scan closes when the first event of a later scan comes (or at finish()).
    void add(std::span<const tag::TaggedEvent> events);
    void finish();
    [[nodiscard]] std::deque<Frame>& frames() { return frames_; }
    [[nodiscard]] const FrameStats& stats() const { return stats_; }
    /// The pixel's colour from the last closed scan (linear RGB, negative none), for per-event colour.
    [[nodiscard]] const cv::Mat& last_colour() const { return last_colour_; }

private:
    // 32 bytes, aligned: an event's update touches one cache line.
    struct alignas(32) PixelScan {
        std::array<std::int16_t, 4> k{-1, -1, -1, -1};  // depth patterns seen
        std::array<std::uint16_t, 4> count{};
        colour::PixelAnswer answer;
        bool touched = false;  // by the open scan (its bit in touched_ is set); cleared as the scan closes
    };
    static_assert(sizeof(PixelScan) == 32);
    struct ScanResult {
        std::int64_t scan = 0;
        timestamp_us start = 0, end = 0;
        int sequence = 0;
        cv::Mat depth, points, colour, temporal;
        std::uint64_t rejected = 0;
        std::uint64_t isolated = 0;
    };
    void close_scan();
    void emit_frame();

    tag::Tagger& tagger_;
    FrameOptions options_;
    colour::Response response_;
    std::vector<colour::PixelAnswer> answers_;  // with on_scan_answers
    int width_ = 0, height_ = 0;
    std::vector<PixelScan> pixels_;
    // The pixels the open scan has touched (a bit each, rows padded to whole words), and as a list when it closes.
    int words_per_row_ = 0;
    std::vector<std::uint64_t> touched_;
    PixelList touched_pixels_;
    std::int32_t scan_ = -1;
    int sequence_ = 0;
    timestamp_us scan_start_ = 0, scan_end_ = 0;
    std::deque<ScanResult> recent_;
    std::array<cv::Mat, 4> work_;  // a scan's images, reused when nobody holds them any more
    std::vector<std::int16_t> best_;
    std::vector<float> x_, weight_;
    std::vector<std::vector<std::pair<std::uint32_t, std::int16_t>>> revoted_;  // per stripe of rows
    std::deque<Frame> frames_;
    FrameStats stats_;
    cv::Mat last_colour_;
};

}  // namespace ergbd::frames
