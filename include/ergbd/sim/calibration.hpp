#pragma once
// Simulated calibration sets: the target of rig/calibration_target.hpp (a board of blinking LEDs, the projector's
// blinking circle grid on it) in N poses over the working volume, one recording per pose, through the same pixels and
// readout as every other simulation, with the exact image positions of every LED and circle centre.
//
//     const auto poses = ergbd::sim::calibration_poses(target, rig, 12, seed);
//     for (const auto& pose : poses) ergbd::sim::simulate_calibration_view(target, rig, pose, options, path);

#include <cstdint>
#include <filesystem>
#include <functional>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core/types.hpp>

#include "ergbd/rig/calibration_target.hpp"
#include "ergbd/rig/rig.hpp"
#include "ergbd/sim/simulate.hpp"

namespace ergbd::sim {

/// Where the board is: board point (x, y, 0) mm -> camera frame. The board's x runs along the LED rows, y down
/// them, z away from the camera.
struct BoardPose {
    Eigen::Isometry3d board_to_camera = Eigen::Isometry3d::Identity();
};

/// What a calibration view should give: the exact images of the centres (camera pixels), row by row.
struct CalibrationViewTruth {
    BoardPose pose;
    std::vector<cv::Point2f> leds;     ///< each LED centre in the camera
    std::vector<cv::Point2f> circles;  ///< each projected circle's centre (where the projector's ray meets the board)
};

/// The board (board coordinates, mm): the LED grid with the projected grid's area below it and a margin.
cv::Rect2d board_rect(const rig::CalibrationTarget& target);

/// Where calibration_poses() puts the board: distance of the circle area's middle from the camera, and tilt.
struct PoseRange {
    double near_mm = 650;
    double far_mm = 1000;
    double min_tilt_deg = 10;
    double max_tilt_deg = 35;
};

/// `n` poses spread over the working volume (alternately in its near and far half; tilted about an axis in the
/// board that turns from pose to pose, rolled up to 10 degrees), each with every LED and every projected circle
/// inside the camera's image, the circles on the board below the LEDs. Throws std::runtime_error if the rig cannot
/// see the target so.
std::vector<BoardPose> calibration_poses(const rig::CalibrationTarget& target, const rig::Rig& rig, int n,
                                         std::uint64_t seed, const PoseRange& range = {});

/// The exact centres for a pose.
CalibrationViewTruth calibration_truth(const rig::CalibrationTarget& target, const rig::Rig& rig,
                                       const BoardPose& pose);

/// One recording of the target at `pose` (options.duration_s long, events and the projector's trigger edges) in
/// EVT 2.0 at `path`. Returns the truth.
CalibrationViewTruth simulate_calibration_view(const rig::CalibrationTarget& target, const rig::Rig& rig,
                                               const BoardPose& pose, const SimulationOptions& options,
                                               const std::filesystem::path& path);

/// What simulate_calibration_set() wrote.
struct CalibrationSet {
    std::vector<std::filesystem::path> recordings;  ///< view_01.raw, view_02.raw, ...
    std::filesystem::path rig;                      ///< rig.yaml: the true rig
    std::filesystem::path truth;                    ///< truth.yaml: per view the board's pose and the exact centres
    std::vector<CalibrationViewTruth> views;
};

/// A calibration set in `dir`: `poses` views (calibration_poses() from options.seed), each options.duration_s long.
/// `progress` is called with the share done.
CalibrationSet simulate_calibration_set(const rig::CalibrationTarget& target, const rig::Rig& rig, int poses,
                                        const SimulationOptions& options, const std::filesystem::path& dir,
                                        const std::function<void(double)>& progress = {});

}  // namespace ergbd::sim
