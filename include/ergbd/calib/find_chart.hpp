#pragma once
// Finding the colour checker in a recording, from its events alone: no ground truth, no corners given.
//
//     const auto chart = ergbd::calib::find_chart("chart.raw", {640, 480});  // then calibrate_colour(...)
//
// Every patch but black reflects far more than the chart's dark board, so its pixels fire far more ON events under
// the projector's patterns: the count of ON events per pixel shows 23 or 24 bright squares on a grid. The grid's
// 6 x 4 positions are fitted to the squares found (a missing one, black, is where the fit puts it), and the darkest
// corner is black: that orients the chart (docs/calibration.md). It needs a recording under solid colour flashes
// (modes 1 and 3), which light the whole chart: lines alone (mode 4) light it in stripes.

#include <filesystem>
#include <vector>

#include <opencv2/core.hpp>

#include "ergbd/eval/colour_metrics.hpp"

namespace ergbd::calib {

/// The 24 patches (chart_from_corners' squares, half the grid's pitch wide, with X-Rite's values) where the
/// recording shows them. Throws InputError saying what was found instead when there is no chart to be seen.
std::vector<eval::Patch> find_chart(const std::filesystem::path& recording, cv::Size image);

/// The ON events per pixel over the whole recording (the picture find_chart looks at).
cv::Mat1f on_event_counts(const std::filesystem::path& recording, cv::Size image);

}  // namespace ergbd::calib
