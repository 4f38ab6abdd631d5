#include "ergbd/calib/calibrate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>
#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "ergbd/io/reader.hpp"
#include "ergbd/pattern/dmd.hpp"

namespace ergbd::calib {
namespace {

// A pixel belongs to a blob when it fired in at least this share of the cycles. Not in every cycle: a pixel that
// follows the light down in the dark phase is blind for its refractory period after each (unsent) OFF crossing,
// and an LED switched on then gives it no ON event at all, so blob pixels fire in a third to all of the cycles;
// noise fires in a few, a hot pixel in about a tenth.
constexpr float kFiring = 0.2f;
constexpr std::size_t kPeriodsKept = 10'000;

cv::Ptr<cv::SimpleBlobDetector> bright_blobs() {
    // On the binary blob mask; the default detector looks for dark blobs (reference/sensing-models.md).
    cv::SimpleBlobDetector::Params p;
    p.blobColor = 255;
    p.minThreshold = 100;
    p.maxThreshold = 200;
    p.thresholdStep = 50;
    p.minRepeatability = 2;
    p.minDistBetweenBlobs = 2;
    p.filterByArea = true;
    p.minArea = 3;
    p.maxArea = 5000;
    p.filterByCircularity = false;
    p.filterByInertia = true;
    p.minInertiaRatio = 0.2f;
    p.filterByConvexity = true;
    p.minConvexity = 0.7f;
    return cv::SimpleBlobDetector::create(p);
}

// The firing pixels, with the holes of pixels that fired in too few cycles (short recordings) closed.
cv::Mat1b blob_mask(const cv::Mat1f& activity) {
    cv::Mat1b mask(activity >= kFiring);
    cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_ELLIPSE, {3, 3}));
    return mask;
}

cv::Mat1b to_8bit(const cv::Mat1f& activity) {
    cv::Mat1b out;
    activity.convertTo(out, CV_8U, 255.0);
    return out;
}

// Rows from the image's top, each from the left (findCirclesGrid may return a symmetric grid turned by 180 degrees
// or mirrored).
void order_from_top_left(std::vector<cv::Point2f>& c, int rows, int cols) {
    const auto at = [&](int r, int k) -> cv::Point2f& { return c[static_cast<std::size_t>(r * cols + k)]; };
    if (at(0, cols - 1).x < at(0, 0).x) {
        for (int r = 0; r < rows; ++r) std::reverse(&at(r, 0), &at(r, 0) + cols);
    }
    if (at(rows - 1, 0).y < at(0, 0).y) {
        for (int r = 0; r < rows / 2; ++r) std::swap_ranges(&at(r, 0), &at(r, 0) + cols, &at(rows - 1 - r, 0));
    }
}

// Each centre moved to the centroid of its blob (the firing pixels within 0.4 of the grid's spacing), twice.
void refine_centres(const cv::Mat1b& mask, std::vector<cv::Point2f>& c, int rows, int cols) {
    for (int r = 0; r < rows; ++r) {
        for (int k = 0; k < cols; ++k) {
            cv::Point2f& p = c[static_cast<std::size_t>(r * cols + k)];
            const cv::Point2f& q = c[static_cast<std::size_t>(r * cols + (k > 0 ? k - 1 : k + 1))];
            const double radius = 0.4 * std::hypot(p.x - q.x, p.y - q.y);
            for (int pass = 0; pass < 2; ++pass) {
                double sw = 0, sx = 0, sy = 0;
                const int x0 = std::max(0, static_cast<int>(std::floor(p.x - radius)));
                const int x1 = std::min(mask.cols - 1, static_cast<int>(std::ceil(p.x + radius)));
                const int y0 = std::max(0, static_cast<int>(std::floor(p.y - radius)));
                const int y1 = std::min(mask.rows - 1, static_cast<int>(std::ceil(p.y + radius)));
                for (int y = y0; y <= y1; ++y) {
                    for (int x = x0; x <= x1; ++x) {
                        if (mask(y, x) == 0 ||
                            std::hypot(x - static_cast<double>(p.x), y - static_cast<double>(p.y)) > radius)
                            continue;
                        sw += 1;
                        sx += x;
                        sy += y;
                    }
                }
                if (sw > 0) p = {static_cast<float>(sx / sw), static_cast<float>(sy / sw)};
            }
        }
    }
}

std::size_t count_blobs(const cv::Mat1f& activity) {
    std::vector<cv::KeyPoint> blobs;
    bright_blobs()->detect(blob_mask(activity), blobs);
    return blobs.size();
}

double rms(const std::vector<cv::Point2f>& residuals, std::size_t from, std::size_t to) {
    double s = 0;
    for (std::size_t i = from; i < to; ++i) s += residuals[i].dot(residuals[i]);
    return to > from ? std::sqrt(s / static_cast<double>(to - from)) : 0.0;
}

rig::Intrinsics intrinsics(const cv::Mat& K, const cv::Mat& D, cv::Size size) {
    rig::Intrinsics k;
    k.width = size.width;
    k.height = size.height;
    k.fx = K.at<double>(0, 0);
    k.fy = K.at<double>(1, 1);
    k.cx = K.at<double>(0, 2);
    k.cy = K.at<double>(1, 2);
    for (int i = 0; i < std::min(5, static_cast<int>(D.total())); ++i)
        k.dist[static_cast<std::size_t>(i)] = D.at<double>(i);
    return k;
}

cv::Point2f to_cv(const Eigen::Vector2d& p) {
    return {static_cast<float>(p.x()), static_cast<float>(p.y())};
}

// One fit of the rig to the views' centres.
struct RigFit {
    rig::Rig rig;
    std::vector<Eigen::Isometry3d> board_to_camera;           // per view, from the LEDs
    std::vector<std::vector<Eigen::Vector3d>> circle_camera;  // per view, the circles' points on the board
    double camera_rms = 0, projector_rms = 0, stereo_rms = 0;
};

RigFit fit_rig(const std::vector<std::vector<cv::Point2f>>& leds, const std::vector<std::vector<cv::Point2f>>& circles,
               const rig::CalibrationTarget& target, cv::Size image_size) {
    RigFit fit;
    const std::size_t views = leds.size();
    const int flags = cv::CALIB_ZERO_TANGENT_DIST | cv::CALIB_FIX_K3;
    const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-12);

    // The camera, from the LEDs.
    const std::vector<std::vector<cv::Point3f>> led_objects(views, target.led_points());
    cv::Mat Kc, Dc;
    std::vector<cv::Mat> rvecs, tvecs;
    fit.camera_rms = cv::calibrateCamera(led_objects, leds, image_size, Kc, Dc, rvecs, tvecs, flags, criteria);
    fit.rig.camera = intrinsics(Kc, Dc, image_size);

    // The circles on the board: camera rays through their centres meet each view's board plane.
    std::vector<std::vector<cv::Point3f>> circle_board(views);
    fit.circle_camera.resize(views);
    for (std::size_t u = 0; u < views; ++u) {
        cv::Mat R;
        cv::Rodrigues(rvecs[u], R);
        Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
        for (int r = 0; r < 3; ++r) {
            for (int c = 0; c < 3; ++c) pose.linear()(r, c) = R.at<double>(r, c);
            pose.translation()(r) = tvecs[u].at<double>(r);
        }
        fit.board_to_camera.push_back(pose);
        const Eigen::Vector3d n = pose.linear().col(2);
        const Eigen::Vector3d t = pose.translation();
        for (const cv::Point2f& q : circles[u]) {
            const Eigen::Vector3d ray = fit.rig.camera.ray(q.x, q.y);
            const Eigen::Vector3d X = ray * (n.dot(t) / n.dot(ray));
            const Eigen::Vector3d b = pose.inverse() * X;
            fit.circle_camera[u].push_back(X);
            circle_board[u].emplace_back(static_cast<float>(b.x()), static_cast<float>(b.y()), 0.0f);
        }
    }

    // The projector, an inverse camera, on those board points; then the pose between the two.
    const cv::Size projector_size(pattern::Dmd::kOrthoWidth, pattern::Dmd::kOrthoHeight);
    const std::vector<std::vector<cv::Point2f>> projector_points(views, target.circle_points());
    cv::Mat Kp, Dp;
    std::vector<cv::Mat> prvecs, ptvecs;
    fit.projector_rms =
        cv::calibrateCamera(circle_board, projector_points, projector_size, Kp, Dp, prvecs, ptvecs, flags, criteria);
    fit.rig.projector = intrinsics(Kp, Dp, projector_size);
    cv::Mat R, T, E, F;
    fit.stereo_rms = cv::stereoCalibrate(circle_board, circles, projector_points, Kc, Dc, Kp, Dp, image_size, R, T, E,
                                         F, cv::CALIB_FIX_INTRINSIC, criteria);
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) fit.rig.R(r, c) = R.at<double>(r, c);
        fit.rig.T(r) = T.at<double>(r);
    }
    return fit;
}

}  // namespace

BlinkFrames::BlinkFrames(const rig::CalibrationTarget& target, int width, int height)
    : target_(target),
      width_(width),
      height_(height),
      led_count_(height, width, static_cast<std::uint16_t>(0)),
      circle_count_(height, width, static_cast<std::uint16_t>(0)),
      led_last_(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), -1),
      circle_last_(led_last_) {}

void BlinkFrames::count(std::vector<int>& last, cv::Mat1w& counter, int index) {
    auto& seen = last[static_cast<std::size_t>(index)];
    const int cycle = cycles_;
    if (seen == cycle) return;
    seen = cycle;
    std::uint16_t& n = counter(index);
    if (n < UINT16_MAX) ++n;
}

void BlinkFrames::add(const EventBatch& batch) {
    std::size_t k = 0;
    const auto edges_until = [&](timestamp_us t) {
        for (; k < batch.triggers.size() && batch.triggers[k].t <= t; ++k) {
            const EventExtTrigger& e = batch.triggers[k];
            if (e.p != 1) continue;
            // The period's median from the first cycles: memory stays bounded however long the recording.
            if (last_rise_ >= 0 && periods_.size() < kPeriodsKept) periods_.push_back(e.t - last_rise_);
            last_rise_ = e.t;
            ++cycles_;
        }
    };
    for (const EventCD& e : batch.cd) {
        edges_until(e.t);
        if (last_rise_ < 0 || e.p != 1 || e.x >= width_ || e.y >= height_) continue;
        // The phase within the cycle; a cycle whose edge was missed counts with the one before.
        const timestamp_us phase = (e.t - last_rise_) % target_.cycle_us;
        const int index = e.y * width_ + e.x;
        if (phase < target_.led_start_us) {
            count(circle_last_, circle_count_, index);
        } else {
            count(led_last_, led_count_, index);
        }
    }
    edges_until(std::numeric_limits<timestamp_us>::max());
}

cv::Mat1f BlinkFrames::share(const cv::Mat1w& counter) const {
    cv::Mat1f out;
    counter.convertTo(out, CV_32F, cycles_ > 0 ? 1.0 / cycles_ : 0.0);
    return out;
}

double BlinkFrames::median_cycle_us() const {
    if (periods_.empty()) return 0;
    std::vector<timestamp_us> p = periods_;
    std::nth_element(p.begin(), p.begin() + static_cast<std::ptrdiff_t>(p.size() / 2), p.end());
    return static_cast<double>(p[p.size() / 2]);
}

std::vector<cv::Point2f> find_blob_grid(const cv::Mat1f& activity, int rows, int cols) {
    std::vector<cv::Point2f> centres;
    const cv::Mat1b image = blob_mask(activity);
    const auto detector = bright_blobs();
    bool found = cv::findCirclesGrid(image, cv::Size(cols, rows), centres, cv::CALIB_CB_SYMMETRIC_GRID, detector);
    if (!found) {
        found = cv::findCirclesGrid(image, cv::Size(cols, rows), centres,
                                    cv::CALIB_CB_SYMMETRIC_GRID | cv::CALIB_CB_CLUSTERING, detector);
    }
    if (!found || centres.size() != static_cast<std::size_t>(rows * cols)) return {};
    order_from_top_left(centres, rows, cols);
    refine_centres(image, centres, rows, cols);
    return centres;
}

View detect_view(const std::filesystem::path& recording, const rig::CalibrationTarget& target) {
    View view;
    view.name = recording.filename().string();
    const auto reader = open_reader(recording);
    const Geometry g = reader->info().geometry;
    if (!g.known()) {
        view.rejected = "the recording does not state the sensor's size";
        return view;
    }
    view.image_size = {g.width, g.height};
    BlinkFrames frames(target, g.width, g.height);
    EventBatch batch;
    while (reader->read(batch)) frames.add(batch);
    view.led_activity = frames.leds();
    view.circle_activity = frames.circles();
    if (frames.cycles() < 3) {
        view.rejected = fmt::format(
            "{} blink cycles (rising trigger edges), at least 3 needed: the phases come from the projector's trigger "
            "(TRIG_OUT_1 to the camera's trigger input)",
            frames.cycles());
        return view;
    }
    const double period = frames.median_cycle_us();
    if (std::abs(period - target.cycle_us) > 0.02 * target.cycle_us) {
        view.rejected = fmt::format("the trigger's period is {} us, the target's cycle {} us", period, target.cycle_us);
        return view;
    }
    view.leds = find_blob_grid(view.led_activity, target.led_rows, target.led_cols);
    if (view.leds.empty()) {
        view.rejected = fmt::format("LED grid {}x{} not found ({} bright blobs in the LEDs' phase)", target.led_rows,
                                    target.led_cols, count_blobs(view.led_activity));
        return view;
    }
    view.circles = find_blob_grid(view.circle_activity, target.circle_rows, target.circle_cols);
    if (view.circles.empty()) {
        view.rejected = fmt::format("circle grid {}x{} not found ({} bright blobs in the projector's phase)",
                                    target.circle_rows, target.circle_cols, count_blobs(view.circle_activity));
    }
    return view;
}

Calibration calibrate(std::vector<View> views, const rig::CalibrationTarget& target,
                      const CalibrationOptions& options) {
    Calibration result;
    std::vector<std::size_t> used;
    std::string reasons;
    for (std::size_t i = 0; i < views.size(); ++i) {
        View& v = views[i];
        if (v.rejected.empty() && !used.empty() && v.image_size != views[used.front()].image_size) {
            v.rejected =
                fmt::format("image size {}x{}, the first view's {}x{}", v.image_size.width, v.image_size.height,
                            views[used.front()].image_size.width, views[used.front()].image_size.height);
        }
        if (v.rejected.empty()) {
            used.push_back(i);
        } else {
            reasons += fmt::format("\n  {}: {}", v.name, v.rejected);
        }
    }
    if (static_cast<int>(used.size()) < options.min_views) {
        throw CalibrationError(
            fmt::format("{} of {} views have both grids ({}x{} LEDs, {}x{} circles); at least {} "
                        "are needed{}",
                        used.size(), views.size(), target.led_rows, target.led_cols, target.circle_rows,
                        target.circle_cols, options.min_views, reasons));
    }
    const cv::Size image_size = views[used.front()].image_size;
    const std::vector<cv::Point3f> led_board = target.led_points();

    // Fronto-parallel views do not fix the focal length: the board's image scale must change across it.
    int tilted = 0;
    for (const std::size_t i : used) {
        std::vector<cv::Point2f> board_xy;
        for (const cv::Point3f& p : led_board) board_xy.emplace_back(p.x, p.y);
        cv::Mat H = cv::findHomography(board_xy, views[i].leds);
        if (H.empty()) continue;
        H /= H.at<double>(2, 2);
        const double change = std::abs(H.at<double>(2, 0)) * (target.led_cols - 1) * target.led_pitch_mm +
                              std::abs(H.at<double>(2, 1)) * (target.led_rows - 1) * target.led_pitch_mm;
        if (change >= options.min_perspective) ++tilted;
    }
    if (tilted < 2) {
        throw CalibrationError(fmt::format(
            "degenerate poses: {} of {} views show the board tilted (its image scale changing by at least {:.0f}% "
            "across the LEDs); at least 2 are needed, or the focal length is not determined: tilt the board by 15 to "
            "40 degrees in some views",
            tilted, used.size(), 100 * options.min_perspective));
    }

    // Fit; a view whose errors are far above the others' (a detection gone wrong) is set aside and the rest fitted
    // again.
    const std::vector<cv::Point2f> projector_points = target.circle_points();
    for (;;) {
        std::vector<std::vector<cv::Point2f>> leds, circles;
        for (const std::size_t i : used) {
            leds.push_back(views[i].leds);
            circles.push_back(views[i].circles);
        }
        const RigFit fit = fit_rig(leds, circles, target, image_size);
        result.rig = fit.rig;
        result.camera_rms = fit.camera_rms;
        result.projector_rms = fit.projector_rms;
        result.stereo_rms = fit.stereo_rms;
        // Residuals and per-view errors: the LEDs in the camera, the circles' board points in the projector.
        result.camera_residuals.clear();
        result.projector_residuals.clear();
        std::vector<double> camera_errors, projector_errors;
        for (std::size_t u = 0; u < used.size(); ++u) {
            View& v = views[used[u]];
            const std::size_t first = result.camera_residuals.size();
            for (std::size_t k = 0; k < leds[u].size(); ++k) {
                const Eigen::Vector3d X = fit.board_to_camera[u] * Eigen::Vector3d(led_board[k].x, led_board[k].y, 0);
                result.camera_residuals.push_back(leds[u][k] - to_cv(fit.rig.camera.project(X)));
            }
            v.camera_rms = rms(result.camera_residuals, first, result.camera_residuals.size());
            const std::size_t pfirst = result.projector_residuals.size();
            for (std::size_t k = 0; k < circles[u].size(); ++k) {
                const Eigen::Vector3d X = fit.circle_camera[u][k];
                result.projector_residuals.push_back(projector_points[k] -
                                                     to_cv(fit.rig.projector.project(fit.rig.R * X + fit.rig.T)));
            }
            v.projector_rms = rms(result.projector_residuals, pfirst, result.projector_residuals.size());
            camera_errors.push_back(v.camera_rms);
            projector_errors.push_back(v.projector_rms);
        }
        const auto median = [](std::vector<double> e) {
            std::nth_element(e.begin(), e.begin() + static_cast<std::ptrdiff_t>(e.size() / 2), e.end());
            return e[e.size() / 2];
        };
        const double camera_limit = std::max(options.outlier_floor_px, options.outlier_factor * median(camera_errors));
        const double projector_limit =
            std::max(options.outlier_floor_px, options.outlier_factor * median(projector_errors));
        std::vector<std::size_t> kept;
        for (const std::size_t i : used) {
            View& v = views[i];
            if (v.camera_rms > camera_limit || v.projector_rms > projector_limit) {
                v.rejected = fmt::format(
                    "reprojection error {:.2f} px (camera) and {:.2f} px (projector), more than {:.0f} times the "
                    "views' median: a detection gone wrong",
                    v.camera_rms, v.projector_rms, options.outlier_factor);
                reasons += fmt::format("\n  {}: {}", v.name, v.rejected);
            } else {
                kept.push_back(i);
            }
        }
        if (kept.size() == used.size()) break;
        if (static_cast<int>(kept.size()) < options.min_views) {
            throw CalibrationError(
                fmt::format("{} of {} views left after setting aside those with outlying errors; "
                            "at least {} are needed{}",
                            kept.size(), views.size(), options.min_views, reasons));
        }
        used = kept;
    }
    result.views = std::move(views);
    return result;
}

void save_calibration(const Calibration& c, const std::filesystem::path& path) {
    rig::save_rig(c.rig, path);
    cv::FileStorage fs(path.string(), cv::FileStorage::APPEND);
    fs << "calibration"
       << "{"
       << "camera_rms_px" << c.camera_rms << "projector_rms_px" << c.projector_rms << "stereo_rms_px" << c.stereo_rms
       << "views"
       << "[";
    for (const View& v : c.views) {
        fs << "{"
           << "name" << v.name << "used" << static_cast<int>(v.rejected.empty());
        if (v.rejected.empty()) {
            fs << "camera_rms_px" << v.camera_rms << "projector_rms_px" << v.projector_rms;
        } else {
            fs << "rejected" << v.rejected;
        }
        fs << "}";
    }
    fs << "]"
       << "}";
}

cv::Mat3b detection_picture(const View& view, const rig::CalibrationTarget& target) {
    const cv::Mat1b leds = view.led_activity.empty() ? cv::Mat1b() : to_8bit(view.led_activity);
    const cv::Mat1b circles = view.circle_activity.empty() ? cv::Mat1b(leds.size(), 0) : to_8bit(view.circle_activity);
    cv::Mat3b picture;
    if (leds.empty()) return picture;
    cv::merge(std::vector<cv::Mat>{circles, leds, circles}, picture);
    cv::resize(picture, picture, {}, 2, 2, cv::INTER_NEAREST);
    const auto draw = [&](const std::vector<cv::Point2f>& points, int rows, int cols) {
        if (points.empty()) return;
        std::vector<cv::Point2f> scaled;
        for (const cv::Point2f& p : points) scaled.emplace_back(2 * p.x + 0.5f, 2 * p.y + 0.5f);
        cv::drawChessboardCorners(picture, cv::Size(cols, rows), scaled, true);
    };
    draw(view.leds, target.led_rows, target.led_cols);
    draw(view.circles, target.circle_rows, target.circle_cols);
    cv::putText(picture, view.name + ": LEDs (green), projected circles (magenta)", {10, 24}, cv::FONT_HERSHEY_SIMPLEX,
                0.6, {255, 255, 255}, 1, cv::LINE_AA);
    return picture;
}

cv::Mat3b residual_picture(const Calibration& c) {
    constexpr int kPanel = 360;
    // From the centre to the panel's edge: 0.5 px, or more to hold three times the larger RMS.
    const double worst = std::max(rms(c.camera_residuals, 0, c.camera_residuals.size()),
                                  rms(c.projector_residuals, 0, c.projector_residuals.size()));
    const double half_range = std::max(0.5, std::ceil(3 * worst / 0.25) * 0.25);
    cv::Mat3b picture(kPanel + 52, 2 * kPanel + 30, cv::Vec3b(255, 255, 255));
    const auto panel = [&](int x0, const std::vector<cv::Point2f>& residuals, const std::string& title, double rms) {
        cv::Mat3b area = picture(cv::Rect(x0, 30, kPanel, kPanel));  // drawing stops at the panel's edge
        const cv::Point centre(kPanel / 2, kPanel / 2);
        const double scale = (kPanel / 2) / half_range;
        for (int k = 1; k <= static_cast<int>(std::lround(half_range / 0.1)); ++k) {
            cv::circle(area, centre, static_cast<int>(std::lround(0.1 * k * scale)), {200, 200, 200}, 1, cv::LINE_AA);
        }
        cv::line(area, {0, centre.y}, {kPanel - 1, centre.y}, {200, 200, 200});
        cv::line(area, {centre.x, 0}, {centre.x, kPanel - 1}, {200, 200, 200});
        for (const cv::Point2f& r : residuals) {
            const cv::Point p(centre.x + static_cast<int>(std::lround(r.x * scale)),
                              centre.y + static_cast<int>(std::lround(r.y * scale)));
            cv::circle(area, p, 1, {180, 60, 20}, cv::FILLED);
        }
        cv::rectangle(area, {0, 0}, {kPanel - 1, kPanel - 1}, {0, 0, 0});
        cv::putText(picture, fmt::format("{}: RMS {:.3f} px", title, rms), {x0, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                    {0, 0, 0}, 1, cv::LINE_AA);
    };
    panel(10, c.camera_residuals, "camera (LEDs)", rms(c.camera_residuals, 0, c.camera_residuals.size()));
    panel(kPanel + 20, c.projector_residuals, "projector (circles, via R and T)",
          rms(c.projector_residuals, 0, c.projector_residuals.size()));
    cv::putText(picture, "residuals, measured minus reprojected; rings every 0.1 px", {10, kPanel + 46},
                cv::FONT_HERSHEY_SIMPLEX, 0.4, {90, 90, 90}, 1, cv::LINE_AA);
    return picture;
}

}  // namespace ergbd::calib
