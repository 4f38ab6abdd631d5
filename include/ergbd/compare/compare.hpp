#pragma once
// The paper's comparison: E-RGB-D against ESL (init and full) on the same recording, each evaluated against the
// ground truth, with the time per frame of each measured in the same run. What `ergbd compare` does per case.
//
//     auto c = ergbd::compare::compare_folder("sim/duck_M3L45");   // a folder as `ergbd simulate` writes it
//     fmt::print("{} mm against {} mm\n", c.ergbd.depth.rmse_mm, c.esl.depth.rmse_mm);

#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "ergbd/esl/esl.hpp"
#include "ergbd/eval/colour_metrics.hpp"
#include "ergbd/eval/depth_metrics.hpp"

namespace ergbd::compare {

struct MethodScore {
    eval::DepthMetrics depth;
    eval::DepthMetrics
        depth_esl_protocol;   ///< under ESL's own evaluation: 20 cm < depth < 1.2 m (compare_depth_within)
    double colour_rmse = -1;  ///< 8-bit RMSE; negative: the method gives no colour
    double ms_per_frame = 0;  ///< wall time per depth frame (on OpenCV's threads, as every method)
    cv::Mat1f depth_map;      ///< mm, 0 none
};

struct CaseResult {
    std::string scene, sequence;
    bool dynamic = false;  ///< a moving scene, evaluated against its scan's own ground truth
    std::int64_t scan = -1;
    MethodScore ergbd, esl_init, esl;
    cv::Mat3b colour;  ///< E-RGB-D's colour image (sRGB, BGR)
    eval::GroundTruth truth;
};

struct CompareOptions {
    esl::EslOptions esl;
};

/// Reconstructs the recording of `dir` (recording.raw, rig.yaml, manifest.json and the ground truth) with E-RGB-D
/// and with ESL (both within options.esl.range), and evaluates the last complete scan (for a moving scene, the last
/// with its own ground truth). Throws FileError / InputError for a folder that lacks what it needs.
CaseResult compare_folder(const std::filesystem::path& dir, const std::string& scene,
                          const CompareOptions& options = {});

/// The table laid out like the paper's static-scene figure: per scene and sequence, colour RMSE, depth RMSE, median
/// error, fill rate and time per frame of each method, how much faster E-RGB-D is than full ESL, and the depth RMSE
/// and fill rate of E-RGB-D and ESL under ESL's own evaluation.
std::string table_markdown(const std::vector<CaseResult>& cases);
std::string table_csv(const std::vector<CaseResult>& cases);
/// One row per case: ground truth, E-RGB-D colour, depth by E-RGB-D, ESL-init and ESL, and the two error maps.
cv::Mat3b picture_grid(const std::vector<CaseResult>& cases);

}  // namespace ergbd::compare
