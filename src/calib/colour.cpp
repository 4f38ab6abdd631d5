#include "ergbd/calib/colour.hpp"

#include <cmath>
#include <optional>
#include <stdexcept>

#include <fmt/format.h>
#include <Eigen/Cholesky>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "ergbd/calib/calibrate.hpp"
#include "ergbd/colour/colorchecker.hpp"
#include "ergbd/colour/srgb.hpp"
#include "ergbd/frames/irradiance.hpp"
#include "ergbd/io/reader.hpp"

namespace ergbd::calib {
namespace {

constexpr std::array<std::string_view, 24> kNames{
    "dark skin", "light skin",    "blue sky",     "foliage",   "blue flower",  "bluish green",
    "orange",    "purplish blue", "moderate red", "purple",    "yellow green", "orange yellow",
    "blue",      "green",         "red",          "yellow",    "magenta",      "cyan",
    "white 9.5", "neutral 8",     "neutral 6.5",  "neutral 5", "neutral 3.5",  "black 2"};

cv::Vec3b reference_bgr(std::size_t i) {
    const auto& c = colour::colorchecker_srgb()[i];
    return {static_cast<std::uint8_t>(c[2]), static_cast<std::uint8_t>(c[1]), static_cast<std::uint8_t>(c[0])};
}

// Each chart pixel's patch (-1 none), over the camera image.
std::vector<std::int8_t> patch_index(const std::vector<eval::Patch>& chart, const rig::Rig& rig) {
    if (chart.size() != 24) {
        throw std::invalid_argument(fmt::format("colour chart: {} patches, expected 24", chart.size()));
    }
    std::vector<std::int8_t> index(
        static_cast<std::size_t>(rig.camera.width) * static_cast<std::size_t>(rig.camera.height), -1);
    for (std::size_t p = 0; p < chart.size(); ++p) {
        for (const cv::Point& q : chart[p].pixels) {
            if (q.x < 0 || q.y < 0 || q.x >= rig.camera.width || q.y >= rig.camera.height) {
                throw std::invalid_argument(
                    fmt::format("colour chart: patch {} ({}) has pixel ({}, {}) outside the "
                                "{} x {} camera image",
                                p + 1, kNames[p], q.x, q.y, rig.camera.width, rig.camera.height));
            }
            index[static_cast<std::size_t>(q.y) * static_cast<std::size_t>(rig.camera.width) +
                  static_cast<std::size_t>(q.x)] = static_cast<std::int8_t>(p);
        }
    }
    return index;
}

// Runs the reconstruction over the recording and hands every closed scan's chart answers (pixels that answered
// a colour pattern) to `take(patch, answer)`. Returns the scans. With `chart_irradiance`, also the projector's mean
// light on the chart's pixels (frames/irradiance.hpp) from the frames' depth.
template <typename Take>
std::uint64_t for_each_chart_answer(const std::filesystem::path& recording, const rig::Rig& rig,
                                    std::vector<pattern::Sequence> candidates, const std::vector<eval::Patch>& chart,
                                    reconstruct::ReconstructOptions options, Take take,
                                    double* chart_irradiance = nullptr) {
    const std::vector<std::int8_t> index = patch_index(chart, rig);
    std::uint64_t scans = 0;
    options.frames.depth = chart_irradiance != nullptr;  // else the answers are all it reads: no frames
    options.rate_hz = 0;
    options.frames.on_scan_answers = [&](std::int32_t, const std::vector<colour::PixelAnswer>& answers) {
        ++scans;
        for (std::size_t i = 0; i < answers.size(); ++i) {
            if (index[i] >= 0 && answers[i].any()) take(static_cast<std::size_t>(index[i]), answers[i]);
        }
    };
    reconstruct::Reconstructor rec(rig, std::move(candidates), options);
    std::optional<frames::IrradianceMap> light;
    if (chart_irradiance) light.emplace(rig);
    double light_sum = 0;
    std::uint64_t lit = 0;
    const auto take_frames = [&] {
        if (!light) return;  // no frames made
        for (const frames::Frame& f : rec.take_frames()) {
            const cv::Mat1f e = (*light)(f.depth);
            for (std::size_t i = 0; i < index.size(); ++i) {
                const float v = e(static_cast<int>(i));
                if (index[i] >= 0 && v > 0) light_sum += v, ++lit;
            }
        }
    };
    const auto reader = open_reader(recording);
    EventBatch batch;
    while (reader->read(batch)) {
        rec.push(batch);
        take_frames();
    }
    rec.finish();
    take_frames();
    if (chart_irradiance) *chart_irradiance = lit > 0 ? light_sum / static_cast<double>(lit) : 0.0;
    return scans;
}

}  // namespace

std::string_view colorchecker_name(std::size_t patch) {
    return patch < kNames.size() ? kNames[patch] : "?";
}

std::vector<eval::Patch> chart_from_ground_truth(const std::filesystem::path& dir) {
    const eval::GroundTruth gt = eval::load_ground_truth(dir);
    std::vector<eval::Patch> chart = eval::find_colour_checker(gt.colour);
    if (chart.size() != 24) {
        throw std::invalid_argument(fmt::format("{}: albedo.png shows no 24-patch colour checker", dir.string()));
    }
    for (std::size_t p = 0; p < chart.size(); ++p) {
        // The simulator's albedo is X-Rite's values through linear light and back: equal to within rounding.
        const cv::Vec3b ref = reference_bgr(p);
        if (cv::norm(cv::Vec3d(chart[p].colour) - cv::Vec3d(ref), cv::NORM_INF) > 2) {
            throw std::invalid_argument(fmt::format(
                "{}: the chart's patch {} is ({}, {}, {}), not {} ({}, {}, {}): is the chart upright in view?",
                dir.string(), p + 1, chart[p].colour[2], chart[p].colour[1], chart[p].colour[0], kNames[p], ref[2],
                ref[1], ref[0]));
        }
        chart[p].colour = ref;
    }
    return chart;
}

std::vector<eval::Patch> chart_from_corners(const std::array<cv::Point2d, 4>& corners, cv::Size image, int side) {
    if (side < 1) throw std::invalid_argument(fmt::format("colour chart: patch side {} px: expected at least 1", side));
    // Clockwise in the image (y down): every turn has the same sign, and the area is not tiny.
    double area = 0;
    for (std::size_t i = 0; i < 4; ++i) {
        const cv::Point2d a = corners[i], b = corners[(i + 1) % 4], c = corners[(i + 2) % 4];
        const double turn = (b - a).cross(c - b);
        if (!(turn > 0)) {
            throw std::invalid_argument(
                "colour chart: the corners must be the centres of dark skin, bluish green, black and white, in that "
                "order (clockwise from the top left), making a convex quadrilateral");
        }
        area += a.cross(b) / 2;
    }
    if (area < 24.0 * side * side) {
        throw std::invalid_argument(
            fmt::format("colour chart: the corners span {:.0f} px^2, too little for 24 patches of {} px", area, side));
    }
    // Patch centres in chart units (column 0..5, row 0..3) to the image.
    const std::vector<cv::Point2f> from{{0, 0}, {5, 0}, {5, 3}, {0, 3}};
    std::vector<cv::Point2f> to;
    for (const auto& c : corners) to.emplace_back(static_cast<float>(c.x), static_cast<float>(c.y));
    const cv::Mat H = cv::getPerspectiveTransform(from, to);
    std::vector<cv::Point2f> grid, centres;
    for (int row = 0; row < 4; ++row) {
        for (int col = 0; col < 6; ++col) grid.emplace_back(static_cast<float>(col), static_cast<float>(row));
    }
    cv::perspectiveTransform(grid, centres, H);
    std::vector<eval::Patch> chart(24);
    for (std::size_t p = 0; p < 24; ++p) {
        chart[p].colour = reference_bgr(p);
        const int x0 = static_cast<int>(std::lround(centres[p].x - side / 2.0));
        const int y0 = static_cast<int>(std::lround(centres[p].y - side / 2.0));
        if (x0 < 0 || y0 < 0 || x0 + side > image.width || y0 + side > image.height) {
            throw std::invalid_argument(
                fmt::format("colour chart: patch {} ({}) at ({:.1f}, {:.1f}) leaves the {} x {} "
                            "image",
                            p + 1, kNames[p], centres[p].x, centres[p].y, image.width, image.height));
        }
        for (int y = y0; y < y0 + side; ++y) {
            for (int x = x0; x < x0 + side; ++x) chart[p].pixels.emplace_back(x, y);
        }
    }
    return chart;
}

ColourCalibration calibrate_colour(const std::filesystem::path& recording, const rig::Rig& rig,
                                   std::vector<pattern::Sequence> candidates, const std::vector<eval::Patch>& chart,
                                   const ColourCalibrationOptions& options) {
    constexpr int n = colour::kFeatures;
    Eigen::Matrix<double, n, n> xtx = Eigen::Matrix<double, n, n>::Zero();
    Eigen::Matrix<double, n, 3> xty = Eigen::Matrix<double, n, 3>::Zero();
    std::vector<std::uint64_t> per_patch(chart.size(), 0);
    ColourCalibration out;
    double chart_light = 0;
    out.scans = for_each_chart_answer(
        recording, rig, std::move(candidates), chart, options.reconstruct,
        [&](std::size_t p, const colour::PixelAnswer& a) {
            const colour::Features f = colour::features(a);
            const Eigen::Map<const Eigen::Matrix<double, n, 1>> x(f.data());
            const cv::Vec3b ref = chart[p].colour;  // BGR
            const Eigen::RowVector3d y(ref[2] / 255.0, ref[1] / 255.0, ref[0] / 255.0);
            xtx.selfadjointView<Eigen::Lower>().rankUpdate(x);
            xty += x * y;
            ++per_patch[p];
            ++out.samples;
        },
        &chart_light);
    for (std::size_t p = 0; p < chart.size(); ++p) {
        if (per_patch[p] < options.min_samples_per_patch) {
            throw CalibrationError(fmt::format(
                "patch {} ({}) answered the colour patterns {} times over {} scans, fewer than {}: is the whole chart "
                "in view and lit by the projector, and is the sequence one with colour (modes 1, 3, 4)?",
                p + 1, kNames[p], per_patch[p], out.scans, options.min_samples_per_patch));
        }
    }
    xtx = xtx.selfadjointView<Eigen::Lower>();
    // Ridge on every weight but the constant: an answer the chart seldom gives keeps a small weight.
    const double ridge = options.ridge * static_cast<double>(out.samples);
    for (int j = 0; j < n - 1; ++j) xtx(j, j) += ridge;
    const Eigen::Matrix<double, n, 3> w = xtx.ldlt().solve(xty);
    std::array<colour::Features, 3> matrix{};
    for (std::size_t c = 0; c < 3; ++c) {
        for (std::size_t j = 0; j < static_cast<std::size_t>(n); ++j) {
            matrix[c][j] = w(static_cast<int>(j), static_cast<int>(c));
        }
    }
    out.response = rig.colour;
    out.response.matrix = matrix;
    out.response.reference_irradiance = chart_light;
    return out;
}

ColourCheck check_colour(const std::filesystem::path& recording, const rig::Rig& rig,
                         std::vector<pattern::Sequence> candidates, const std::vector<eval::Patch>& chart,
                         const reconstruct::ReconstructOptions& options) {
    std::vector<cv::Vec3d> sums(chart.size(), cv::Vec3d(0, 0, 0));
    std::vector<std::uint64_t> counts(chart.size(), 0);
    double squared = 0;
    ColourCheck out;
    const colour::Response& response = options.frames.colour ? *options.frames.colour : rig.colour;
    out.scans = for_each_chart_answer(
        recording, rig, std::move(candidates), chart, options, [&](std::size_t p, const colour::PixelAnswer& a) {
            // As colour.png holds it: 8-bit sRGB.
            const auto rgb = response.rgb(a);
            const cv::Vec3b ref = chart[p].colour;
            for (int c = 0; c < 3; ++c) {
                const double s = std::round(255 * colour::linear_to_srgb(rgb[static_cast<std::size_t>(c)]));
                sums[p][c] += s;
                const double d = s - ref[2 - c];
                squared += d * d;
            }
            ++counts[p];
            ++out.samples;
        });
    for (std::size_t p = 0; p < chart.size(); ++p) {
        eval::PatchResult r;
        r.pixels = counts[p];
        const cv::Vec3b ref = chart[p].colour;
        r.truth_lab = eval::srgb_to_lab(cv::Vec3d(ref[2], ref[1], ref[0]));
        r.estimate_lab = eval::srgb_to_lab(counts[p] > 0 ? sums[p] / static_cast<double>(counts[p]) : cv::Vec3d());
        r.delta_e = eval::ciede2000(r.truth_lab, r.estimate_lab);
        out.mean_delta_e += r.delta_e / static_cast<double>(chart.size());
        out.patches.push_back(r);
    }
    if (out.samples > 0) {
        const double rmse = std::sqrt(squared / (3.0 * static_cast<double>(out.samples)));
        out.psnr_db = rmse > 0 ? 20 * std::log10(255.0 / rmse) : 99.0;
    }
    return out;
}

cv::Mat3b colour_chart_picture(const std::vector<eval::Patch>& chart, const std::vector<const ColourCheck*>& checks,
                               const std::vector<std::string>& names) {
    constexpr int cell = 90, margin = 10, inset = 20, caption = 30;
    cv::Mat3b out(4 * cell + 5 * margin + caption, 6 * cell + 7 * margin, cv::Vec3b(40, 40, 40));
    std::string text = "outside: the chart's reference";
    for (std::size_t i = 0; i < names.size(); ++i)
        text += fmt::format("{} inside {}: {}", i == 0 ? ";" : ",",
                            names.size() == 2 ? (i == 0 ? "left" : "right") : fmt::format("{}", i + 1), names[i]);
    cv::putText(out, text, {margin, out.rows - 10}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(230, 230, 230), 1,
                cv::LINE_AA);
    const auto lab_to_bgr = [](const cv::Vec3d& lab) {
        cv::Mat3f m(1, 1,
                    cv::Vec3f(static_cast<float>(lab[0]), static_cast<float>(lab[1]), static_cast<float>(lab[2])));
        cv::Mat3f bgr;
        cv::cvtColor(m, bgr, cv::COLOR_Lab2BGR);  // float Lab -> linear-free BGR 0..1 (sRGB encoded)
        const cv::Vec3f v = bgr(0, 0);
        return cv::Vec3b(cv::saturate_cast<std::uint8_t>(255 * v[0]), cv::saturate_cast<std::uint8_t>(255 * v[1]),
                         cv::saturate_cast<std::uint8_t>(255 * v[2]));
    };
    for (std::size_t p = 0; p < chart.size() && p < 24; ++p) {
        const int x = margin + static_cast<int>(p % 6) * (cell + margin);
        const int y = margin + static_cast<int>(p / 6) * (cell + margin);
        out(cv::Rect(x, y, cell, cell)).setTo(chart[p].colour);
        const int k = static_cast<int>(checks.size());
        if (k == 0) continue;
        const int w = (cell - 2 * inset) / k;
        for (int i = 0; i < k; ++i) {
            const ColourCheck& check = *checks[static_cast<std::size_t>(i)];
            if (p >= check.patches.size() || check.patches[p].pixels == 0) continue;
            out(cv::Rect(x + inset + i * w, y + inset, w, cell - 2 * inset))
                .setTo(lab_to_bgr(check.patches[p].estimate_lab));
        }
    }
    return out;
}

}  // namespace ergbd::calib
