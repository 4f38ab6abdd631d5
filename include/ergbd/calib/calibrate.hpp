#pragma once
// Calibrating the rig from events alone (the paper's procedure, section 5): recordings of the target of
// rig/calibration_target.hpp in several poses in; the camera's and the projector's intrinsics and distortion and the
// pose between them out, with the reprojection errors, per view too.
//
//     std::vector<ergbd::calib::View> views;
//     for (const auto& file : recordings) views.push_back(ergbd::calib::detect_view(file, target));
//     const ergbd::calib::Calibration c = ergbd::calib::calibrate(views, target);
//     ergbd::calib::save_calibration(c, "rig.yaml");
//
// 1. Blink frames: per pixel, the share of blink cycles in which it fired an ON event in the LEDs' phase and in the
//    circles' phase (the phase from the projector's trigger). Static texture fires nothing and noise fires in few
//    cycles, so both drop out.
// 2. Centres: OpenCV's findCirclesGrid on each frame (bright blobs), then each centre refined to the centroid of
//    the blob's activity; rows ordered from the image's top left.
// 3. Camera: calibrateCamera on the LEDs (k1, k2; no tangential terms or k3). Projector: each view's board plane
//    from the LEDs, camera rays through the circle centres meet it, and the projector, an inverse camera, is
//    calibrated on those board points against the circles' known projector coordinates; then stereoCalibrate with
//    both intrinsics fixed gives R and T (X_p = R X_c + T). A view whose errors stand far above the others' is set
//    aside (with the reason) and the rest fitted again.

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "ergbd/io/events.hpp"
#include "ergbd/rig/calibration_target.hpp"
#include "ergbd/rig/rig.hpp"

namespace ergbd::calib {

/// Per-pixel blink activity, built from events batch by batch: memory is two images, whatever the recording.
class BlinkFrames {
public:
    BlinkFrames(const rig::CalibrationTarget& target, int width, int height);
    /// Events and trigger edges in time order, as a reader gives them.
    void add(const EventBatch& batch);
    /// Share of cycles (0-1) in which each pixel fired an ON event while the LEDs were lit.
    [[nodiscard]] cv::Mat1f leds() const { return share(led_count_); }
    /// The same while the projector's circles were lit.
    [[nodiscard]] cv::Mat1f circles() const { return share(circle_count_); }
    [[nodiscard]] int cycles() const { return cycles_; }
    /// Median time between rising trigger edges (over the first 10,000), us; 0 with fewer than two.
    [[nodiscard]] double median_cycle_us() const;

private:
    void count(std::vector<int>& last, cv::Mat1w& counter, int index);
    [[nodiscard]] cv::Mat1f share(const cv::Mat1w& counter) const;

    rig::CalibrationTarget target_;
    int width_, height_;
    cv::Mat1w led_count_, circle_count_;
    std::vector<int> led_last_, circle_last_;  // per pixel, the last cycle counted
    timestamp_us last_rise_ = -1;
    int cycles_ = 0;
    std::vector<timestamp_us> periods_;
};

/// A symmetric grid of bright blobs in an activity image (0-1): `rows` x `cols` centres, sub-pixel, row by row from
/// the image's top left. Empty if the grid is not found.
std::vector<cv::Point2f> find_blob_grid(const cv::Mat1f& activity, int rows, int cols);

/// What one recording gave.
struct View {
    std::string name;                  ///< the recording's file name
    cv::Size image_size;               ///< the camera's
    std::vector<cv::Point2f> leds;     ///< empty if the LED grid was not found
    std::vector<cv::Point2f> circles;  ///< empty if the circle grid was not found
    std::string rejected;              ///< why the view is not used (empty if it is)
    cv::Mat1f led_activity, circle_activity;
    // After calibration: RMS reprojection errors of this view, px.
    double camera_rms = 0;     ///< LEDs in the camera
    double projector_rms = 0;  ///< circles in the projector (the stereo fit)
};

/// Reads a recording (streaming) and finds both grids. A view without them comes back with `rejected` saying why;
/// a file that cannot be read throws as open_reader() does.
View detect_view(const std::filesystem::path& recording, const rig::CalibrationTarget& target);

/// The calibration cannot be made (too few views, degenerate poses): the message says what to change.
class CalibrationError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

struct CalibrationOptions {
    int min_views = 4;  ///< views with both grids found
    /// A view counts as tilted when the board's image scale changes by at least this share across the LED grid
    /// (about 5 degrees at 1 m); calibration needs two such views, or the focal length is not determined.
    double min_perspective = 0.03;
    /// A view is set aside when its RMS error (camera or projector) exceeds this many times the views' median and
    /// this many pixels.
    double outlier_factor = 4;
    double outlier_floor_px = 0.5;
};

struct Calibration {
    rig::Rig rig;
    double camera_rms = 0;     ///< px, LEDs
    double projector_rms = 0;  ///< projector px (orthogonal units), the projector's own fit
    double stereo_rms = 0;     ///< both devices' circles, the pose fit
    std::vector<View> views;
    // Residuals (measured minus reprojected), for plots: camera (LEDs) and projector (circles).
    std::vector<cv::Point2f> camera_residuals, projector_residuals;
};

/// Calibrates from the views (rejected ones are kept in the result, unused). Throws CalibrationError.
Calibration calibrate(std::vector<View> views, const rig::CalibrationTarget& target,
                      const CalibrationOptions& options = {});

/// The rig (rig::save_rig's keys) and a `calibration` block: the RMS errors, and per view its name, whether it was
/// used (or why not) and its errors.
void save_calibration(const Calibration& calibration, const std::filesystem::path& path);

/// One view's blink frames with the detected centres and their order (LEDs green, circles magenta), 2x.
cv::Mat3b detection_picture(const View& view, const rig::CalibrationTarget& target);
/// The residuals of every used view as scatter plots (camera, projector), with circles at 0.1 px steps.
cv::Mat3b residual_picture(const Calibration& calibration);

}  // namespace ergbd::calib
