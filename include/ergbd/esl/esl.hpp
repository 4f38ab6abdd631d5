#pragma once
// ESL, the baseline the paper compares against (Muglikar, Gallego and Scaramuzza, "ESL: Event-based Structured
// Light", 3DV 2021), for our DLP sequences:
//   1. a camera time map per scan: per pixel the time of its last ON event during the depth patterns, scaled to
//      0..1 between the arrival of the first and the last depth pattern's light (TimeMapBuilder; ESL scales between
//      its earliest and latest pixel, which the colour flashes around our depth patterns would stretch);
//   2. the projector's time map: a DMD cell's time is the order of the depth pattern that lights it, k / (n - 1)
//      (ESL's raster laser becomes our line or dot scan); cells no depth pattern lights are dark;
//   3. ESL-init: per camera pixel, along its rectified row, the projector position whose time is closest (the first
//      one in order of rising disparity, as ESL's search takes it), within the depth range;
//   4. the refinement: per pixel, the depth within one disparity step of ESL-init's that minimises the difference
//      between a 3 x 3 patch of the camera time map and the patch around where that depth projects in the
//      projector's time map (dark cells and pixels count as -1, so that they match each other and not the first
//      pattern's time 0);
//   5. the regularisation: a bilateral filter (5 px, 30 mm, 3 px) then total-variation denoising (ROF, weight 2 mm),
//      ESL's parameters converted from its centimetres.
// Depth is the camera frame's Z, as ours (ESL's code reports the rectified frame's).
//
// Differences from ESL's published code, each to ESL's benefit: the refinement samples its interval densely and
// takes the middle of the lowest plateau (the patch cost is piecewise constant; a bounded Brent search stops on any
// plateau), and the total variation leaves pixels without a depth out of the data term (instead of pulling the
// surface to 0 there). The filters run on the refined depth, as ESL's code does since December 2021 (its commit
// 9ec999d; its first version filtered ESL-init's). ESL's own evaluation keeps only depths between 20 cm and 1.2 m:
// eval::compare_depth_within scores by that protocol.

#include <cstdint>
#include <deque>
#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "ergbd/depth/lookup.hpp"
#include "ergbd/pattern/sequence.hpp"
#include "ergbd/rig/rig.hpp"
#include "ergbd/tag/tagged_event.hpp"

namespace ergbd::esl {

/// One scan's camera time map: CV_32F, 0..1, -1 where the pixel had no ON event during the depth patterns.
struct TimeMap {
    std::int64_t scan = 0;
    int sequence = 0;
    cv::Mat1f time;
};

/// The order of each pattern of `sequence` among the depth patterns ESL scans, -1 for the others. Mode 4 shows the
/// depth patterns once per colour: ESL takes the first pass.
std::vector<int> scan_order(const pattern::Sequence& sequence);

/// Camera time maps from tagged events (time order), one per scan, closed when a later scan begins or at finish().
class TimeMapBuilder {
public:
    TimeMapBuilder(int width, int height, const std::vector<pattern::Sequence>& sequences);
    /// From the pattern onsets to where their light's events arrive (the tagger's estimate): used when a scan has
    /// no event to measure it from.
    void set_latency(double latency_us) { latency_us_ = latency_us; }
    void add(std::span<const tag::TaggedEvent> events);
    void finish();
    [[nodiscard]] std::deque<TimeMap>& maps() { return maps_; }

private:
    void close();
    int width_, height_;
    std::vector<std::vector<int>> order_;  // per sequence
    cv::Mat1d last_;                       // us, NaN none
    cv::Mat1d first_onset_;                // us, the onset of the pattern of its first event
    std::vector<double> onsets_;           // this scan's depth pattern onsets by order, -1 unseen
    double latency_us_ = 0;
    std::int64_t scan_ = -1;
    int sequence_ = 0;
    std::deque<TimeMap> maps_;
};

struct EslOptions {
    depth::DepthRange range;
    int refine_samples = 17;  ///< depths tried across the refinement's interval
    int bilateral_diameter = 5;
    double bilateral_sigma_mm = 30, bilateral_sigma_px = 3;
    double tv_weight_mm = 2;
    int tv_iterations = 100;
};

class Esl {
public:
    Esl(const rig::Rig& rig, const pattern::Sequence& sequence, EslOptions options = {});

    /// ESL-init: camera-frame Z in mm, 0 none.
    [[nodiscard]] cv::Mat1f initial(const cv::Mat1f& camera_time) const;
    /// The per-pixel refinement of an initial depth map.
    [[nodiscard]] cv::Mat1f refine(const cv::Mat1f& camera_time, const cv::Mat1f& initial) const;
    /// Bilateral filter and total variation; pixels without depth stay without.
    [[nodiscard]] cv::Mat1f regularise(const cv::Mat1f& depth) const;

    /// The projector's time map in orthogonal DMD coordinates (1140 x 1824), -1 dark.
    [[nodiscard]] const cv::Mat1f& projector_time() const { return projector_time_; }
    [[nodiscard]] const depth::DepthLookup& lookup() const { return lookup_; }

private:
    rig::Rig rig_;
    EslOptions options_;
    depth::DepthLookup lookup_;
    cv::Mat1f projector_time_;
    // The projector's time map resampled on the rectified rows, three samples a pixel along them (ESL rectifies to
    // three times the size), for ESL-init's search.
    cv::Mat1f rectified_time_;
    double rect_x0_ = 0, rect_v0_ = 0;
    static constexpr double kStep = 1.0 / 3.0;
};

/// Total-variation denoising (ROF, anisotropic, Chambolle-Pock primal-dual): minimises
/// sum over pixels with mask of (u - f)^2 / 2 + weight * (|du/dx| + |du/dy|). Pixels outside the mask are
/// filled by the regulariser alone.
cv::Mat1f tv_denoise(const cv::Mat1f& f, const cv::Mat1b& mask, double weight, int iterations);

}  // namespace ergbd::esl
