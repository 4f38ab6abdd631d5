#include "ergbd/eval/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "ergbd/colour/colorchecker.hpp"
#include "ergbd/colour/srgb.hpp"
#include "ergbd/image/colour_map.hpp"
#include "ergbd/image/depth_image.hpp"
#include "ergbd/io/errors.hpp"

namespace ergbd::eval {

namespace {
cv::Mat read_image(const std::filesystem::path& path, int flags) {
    if (!std::filesystem::exists(path)) throw FileError(fmt::format("{}: no such file", path.string()));
    cv::Mat m = cv::imread(path.string(), flags);
    if (m.empty()) throw InputError(path.string(), std::nullopt, "not an image OpenCV can read");
    return m;
}

cv::Mat1f depth_image(const std::filesystem::path& path) {
    const cv::Mat m = read_image(path, cv::IMREAD_UNCHANGED);
    if (m.channels() != 1 || (m.depth() != CV_16U && m.depth() != CV_32F)) {
        throw InputError(path.string(), std::nullopt,
                         "expected a one-channel depth image in mm (16-bit PNG or float TIFF)");
    }
    cv::Mat1f out;
    m.convertTo(out, CV_32F);
    return out;
}

void same_size(const cv::Mat& a, const cv::Mat& b, const std::filesystem::path& path) {
    if (a.size() != b.size()) {
        throw InputError(path.string(), std::nullopt,
                         fmt::format("is {}x{}, expected {}x{} as the depth image", b.cols, b.rows, a.cols, a.rows));
    }
}
}  // namespace

GroundTruth load_ground_truth(const std::filesystem::path& dir, int scan) {
    GroundTruth gt;
    // A moving scene's scan: its own depth, depth_pattern and visible; the albedo is the folder's.
    const auto file = [&](const std::string& name) {
        return scan < 0 ? dir / name : dir / "scans" / fmt::format("scan_{:05d}_{}", scan, name);
    };
    gt.depth = depth_image(std::filesystem::exists(file("depth.tiff")) ? file("depth.tiff") : file("depth.png"));
    if (std::filesystem::exists(file("depth_pattern.png"))) {
        const cv::Mat m = read_image(file("depth_pattern.png"), cv::IMREAD_UNCHANGED);
        same_size(gt.depth, m, file("depth_pattern.png"));
        gt.lit = m > 0;
    } else {
        gt.lit = gt.depth > 0;  // a real recording's reference: every pixel it has
    }
    gt.lit.setTo(0, gt.depth <= 0);
    if (std::filesystem::exists(dir / "albedo.png")) {
        gt.colour = read_image(dir / "albedo.png", cv::IMREAD_COLOR);
        same_size(gt.depth, gt.colour, dir / "albedo.png");
    } else if (std::filesystem::exists(dir / "colour.png")) {
        gt.colour = read_image(dir / "colour.png", cv::IMREAD_COLOR);
        same_size(gt.depth, gt.colour, dir / "colour.png");
    }
    if (std::filesystem::exists(file("visible.png"))) {
        gt.visible = read_image(file("visible.png"), cv::IMREAD_GRAYSCALE);
        same_size(gt.depth, gt.visible, file("visible.png"));
    } else {
        gt.visible = gt.depth > 0;
    }
    return gt;
}

Estimate load_estimate(const std::filesystem::path& dir) {
    Estimate est;
    est.depth = depth_image(std::filesystem::exists(dir / "depth.tiff") ? dir / "depth.tiff" : dir / "depth.png");
    if (std::filesystem::exists(dir / "colour.png")) {
        est.colour = read_image(dir / "colour.png", cv::IMREAD_COLOR);
        same_size(est.depth, est.colour, dir / "colour.png");
    }
    return est;
}

DepthMetrics compare_depth(const GroundTruth& gt, const cv::Mat1f& estimate) {
    if (estimate.size() != gt.depth.size()) {
        throw std::invalid_argument(fmt::format("estimate is {}x{}, ground truth {}x{}", estimate.cols, estimate.rows,
                                                gt.depth.cols, gt.depth.rows));
    }
    DepthMetrics m;
    double sum_gt = 0;
    for (int y = 0; y < gt.depth.rows; ++y) {
        for (int x = 0; x < gt.depth.cols; ++x) {
            if (gt.lit(y, x)) {
                ++m.lit;
                sum_gt += gt.depth(y, x);
            }
        }
    }
    m.mean_gt_mm = m.lit > 0 ? sum_gt / static_cast<double>(m.lit) : 0;
    const double tolerance = 0.01 * m.mean_gt_mm;
    double sq = 0, ab = 0;
    std::size_t filled = 0, complete = 0;
    std::vector<double> errors;
    for (int y = 0; y < gt.depth.rows; ++y) {
        for (int x = 0; x < gt.depth.cols; ++x) {
            const float e = estimate(y, x);
            if (!(e > 0)) continue;
            ++m.estimated;
            const float t = gt.depth(y, x);
            if (gt.lit(y, x)) {
                ++complete;
                if (std::abs(e - t) <= tolerance) ++filled;
            }
            if (!(t > 0)) continue;
            const double d = static_cast<double>(e) - t;
            sq += d * d;
            ab += std::abs(d);
            errors.push_back(std::abs(d));
            ++m.compared;
        }
    }
    if (m.compared > 0) {
        m.rmse_mm = std::sqrt(sq / static_cast<double>(m.compared));
        m.mae_mm = ab / static_cast<double>(m.compared);
        auto mid = errors.begin() + static_cast<long>(errors.size() / 2);
        std::nth_element(errors.begin(), mid, errors.end());
        m.median_abs_mm = *mid;
    }
    if (m.lit > 0) {
        m.fill_rate = static_cast<double>(filled) / static_cast<double>(m.lit);
        m.completeness = static_cast<double>(complete) / static_cast<double>(m.lit);
    }
    return m;
}

DepthMetrics compare_depth_within(const GroundTruth& gt, const cv::Mat1f& estimate, double min_mm, double max_mm) {
    const auto outside = [&](const cv::Mat1f& depth) -> cv::Mat { return (depth <= min_mm) | (depth >= max_mm); };
    GroundTruth kept = gt;
    kept.depth = gt.depth.clone();
    kept.depth.setTo(0, outside(gt.depth));
    kept.lit = gt.lit.clone();
    kept.lit.setTo(0, kept.depth <= 0);
    cv::Mat1f est = estimate.clone();
    est.setTo(0, outside(estimate) | (kept.depth <= 0));
    return compare_depth(kept, est);
}

cv::Vec3d srgb_to_lab(const cv::Vec3d& rgb255) {
    const auto linear = [](double c) { return colour::srgb_to_linear(c / 255.0); };
    const double r = linear(rgb255[0]), g = linear(rgb255[1]), b = linear(rgb255[2]);
    // sRGB to XYZ (D65), then to L*a*b* with the D65 white.
    const double X = 0.4124564 * r + 0.3575761 * g + 0.1804375 * b;
    const double Y = 0.2126729 * r + 0.7151522 * g + 0.0721750 * b;
    const double Z = 0.0193339 * r + 0.1191920 * g + 0.9503041 * b;
    const auto f = [](double t) {
        constexpr double d = 6.0 / 29.0;
        return t > d * d * d ? std::cbrt(t) : t / (3 * d * d) + 4.0 / 29.0;
    };
    const double fx = f(X / 0.95047), fy = f(Y / 1.0), fz = f(Z / 1.08883);
    return {116 * fy - 16, 500 * (fx - fy), 200 * (fy - fz)};
}

double ciede2000(const cv::Vec3d& lab1, const cv::Vec3d& lab2) {
    using std::atan2, std::cos, std::sin, std::sqrt, std::pow, std::exp, std::abs;
    constexpr double pi = std::numbers::pi;
    const auto deg = [](double r) { return r * 180.0 / pi; };
    const auto rad = [](double d) { return d * pi / 180.0; };
    const double L1 = lab1[0], a1 = lab1[1], b1 = lab1[2];
    const double L2 = lab2[0], a2 = lab2[1], b2 = lab2[2];
    const double C1 = sqrt(a1 * a1 + b1 * b1), C2 = sqrt(a2 * a2 + b2 * b2);
    const double Cbar = 0.5 * (C1 + C2);
    const double G = 0.5 * (1 - sqrt(pow(Cbar, 7) / (pow(Cbar, 7) + pow(25.0, 7))));
    const double a1p = (1 + G) * a1, a2p = (1 + G) * a2;
    const double C1p = sqrt(a1p * a1p + b1 * b1), C2p = sqrt(a2p * a2p + b2 * b2);
    const auto hue = [&](double b, double ap) {
        if (b == 0 && ap == 0) return 0.0;
        double h = deg(atan2(b, ap));
        return h < 0 ? h + 360 : h;
    };
    const double h1p = hue(b1, a1p), h2p = hue(b2, a2p);
    const double dLp = L2 - L1, dCp = C2p - C1p;
    double dhp = 0;
    if (C1p * C2p != 0) {
        dhp = h2p - h1p;
        if (dhp > 180) dhp -= 360;
        if (dhp < -180) dhp += 360;
    }
    const double dHp = 2 * sqrt(C1p * C2p) * sin(rad(dhp / 2));
    const double Lbarp = 0.5 * (L1 + L2), Cbarp = 0.5 * (C1p + C2p);
    double hbarp = h1p + h2p;
    if (C1p * C2p != 0) {
        if (abs(h1p - h2p) <= 180) {
            hbarp = 0.5 * (h1p + h2p);
        } else {
            hbarp = h1p + h2p < 360 ? 0.5 * (h1p + h2p + 360) : 0.5 * (h1p + h2p - 360);
        }
    }
    const double T = 1 - 0.17 * cos(rad(hbarp - 30)) + 0.24 * cos(rad(2 * hbarp)) + 0.32 * cos(rad(3 * hbarp + 6)) -
                     0.20 * cos(rad(4 * hbarp - 63));
    const double dtheta = 30 * exp(-pow((hbarp - 275) / 25, 2));
    const double RC = 2 * sqrt(pow(Cbarp, 7) / (pow(Cbarp, 7) + pow(25.0, 7)));
    const double SL = 1 + 0.015 * pow(Lbarp - 50, 2) / sqrt(20 + pow(Lbarp - 50, 2));
    const double SC = 1 + 0.045 * Cbarp, SH = 1 + 0.015 * Cbarp * T;
    const double RT = -sin(rad(2 * dtheta)) * RC;
    return sqrt(pow(dLp / SL, 2) + pow(dCp / SC, 2) + pow(dHp / SH, 2) + RT * (dCp / SC) * (dHp / SH));
}

std::vector<Patch> find_colour_checker(const cv::Mat3b& albedo) {
    // Regions of exactly one colour (the ground truth's patches are uniform), by flood fill.
    cv::Mat1i label(albedo.size(), -1);
    struct Region {
        cv::Vec3b colour;
        std::vector<cv::Point> pixels;
        cv::Rect box;
    };
    std::vector<Region> regions;
    std::vector<cv::Point> stack;
    for (int y = 0; y < albedo.rows; ++y) {
        for (int x = 0; x < albedo.cols; ++x) {
            if (label(y, x) >= 0) continue;
            Region r{albedo(y, x), {}, {}};
            const int id = static_cast<int>(regions.size());
            stack.assign(1, {x, y});
            label(y, x) = id;
            while (!stack.empty()) {
                const cv::Point p = stack.back();
                stack.pop_back();
                r.pixels.push_back(p);
                for (const cv::Point d : {cv::Point(1, 0), cv::Point(-1, 0), cv::Point(0, 1), cv::Point(0, -1)}) {
                    const cv::Point q = p + d;
                    if (q.x < 0 || q.y < 0 || q.x >= albedo.cols || q.y >= albedo.rows || label(q.y, q.x) >= 0)
                        continue;
                    if (albedo(q.y, q.x) != r.colour) continue;
                    label(q.y, q.x) = id;
                    stack.push_back(q);
                }
            }
            r.box = cv::boundingRect(r.pixels);
            regions.push_back(std::move(r));
        }
    }
    std::vector<const Region*> big;
    for (const auto& r : regions) {
        if (r.pixels.size() >= 50) big.push_back(&r);
    }
    if (big.size() < 24) return {};
    std::vector<std::size_t> areas;
    for (const auto* r : big) areas.push_back(r->pixels.size());
    std::sort(areas.begin(), areas.end());
    // The patches are the most common size: the median of the 24 smallest of the large regions around it.
    std::vector<const Region*> patches;
    for (std::size_t start = 0; start + 24 <= areas.size() && patches.empty(); ++start) {
        const double lo = static_cast<double>(areas[start]), hi = static_cast<double>(areas[start + 23]);
        if (hi > 1.6 * lo) continue;
        for (const auto* r : big) {
            const auto a = static_cast<double>(r->pixels.size());
            // Square-ish regions of the common size; the chart's body and the background are far larger.
            if (a >= lo && a <= hi && r->box.width < 3 * r->box.height && r->box.height < 3 * r->box.width) {
                patches.push_back(r);
            }
        }
        if (patches.size() != 24) patches.clear();
    }
    if (patches.size() != 24) return {};
    // Row by row: sort by centre y, then each six by x.
    std::sort(patches.begin(), patches.end(), [](const Region* a, const Region* b) { return a->box.y < b->box.y; });
    for (int row = 0; row < 4; ++row) {
        std::sort(patches.begin() + row * 6, patches.begin() + row * 6 + 6,
                  [](const Region* a, const Region* b) { return a->box.x < b->box.x; });
    }
    std::vector<Patch> out;
    for (const Region* r : patches) {
        Patch p;
        p.colour = r->colour;
        // Away from the edges: the middle of its box, shrunk by a fifth on each side.
        const cv::Rect inner(r->box.x + r->box.width / 5, r->box.y + r->box.height / 5, r->box.width * 3 / 5,
                             r->box.height * 3 / 5);
        for (const auto& q : r->pixels) {
            if (inner.contains(q)) p.pixels.push_back(q);
        }
        out.push_back(std::move(p));
    }
    return out;
}

ColourMetrics compare_colour(const GroundTruth& gt, const cv::Mat3b& estimate) {
    ColourMetrics m;
    if (gt.colour.empty() || estimate.empty()) return m;
    double sq = 0;
    for (int y = 0; y < estimate.rows; ++y) {
        for (int x = 0; x < estimate.cols; ++x) {
            if (!gt.visible(y, x)) continue;
            ++m.visible;
            const cv::Vec3b e = estimate(y, x);
            if (e == cv::Vec3b(0, 0, 0)) continue;
            const cv::Vec3b t = gt.colour(y, x);
            for (int c = 0; c < 3; ++c) {
                const double d = static_cast<double>(e[c]) - t[c];
                sq += d * d;
            }
            ++m.compared;
        }
    }
    if (m.compared > 0) {
        m.rmse = std::sqrt(sq / (3.0 * static_cast<double>(m.compared)));
        m.psnr_db = m.rmse > 0 ? 20 * std::log10(255.0 / m.rmse) : 99.0;
    }
    const auto patches = find_colour_checker(gt.colour);
    double sum = 0;
    for (const Patch& p : patches) {
        cv::Vec3d mean(0, 0, 0);
        std::size_t n = 0;
        for (const auto& q : p.pixels) {
            const cv::Vec3b e = estimate(q.y, q.x);
            if (e == cv::Vec3b(0, 0, 0)) continue;
            mean += cv::Vec3d(e[2], e[1], e[0]);
            ++n;
        }
        PatchResult r;
        r.pixels = n;
        r.truth_lab = srgb_to_lab(cv::Vec3d(p.colour[2], p.colour[1], p.colour[0]));
        r.estimate_lab = srgb_to_lab(n > 0 ? mean / static_cast<double>(n) : cv::Vec3d(0, 0, 0));
        r.delta_e = ciede2000(r.truth_lab, r.estimate_lab);
        sum += r.delta_e;
        m.patches.push_back(r);
    }
    if (!m.patches.empty()) m.mean_delta_e = sum / static_cast<double>(m.patches.size());
    return m;
}

cv::Mat3b side_by_side(const GroundTruth& gt, const Estimate& est, const DepthMetrics& depth,
                       const std::optional<ColourMetrics>& colour) {
    const auto [lo, hi] = image::depth_display_range(gt.depth);
    const cv::Mat1b gt_valid(gt.depth > 0), est_valid(est.depth > 0);
    cv::Mat1f error(gt.depth.size(), 0.0f);
    cv::Mat1b both(gt.depth.size(), 0);
    for (int y = 0; y < error.rows; ++y) {
        for (int x = 0; x < error.cols; ++x) {
            if (gt_valid(y, x) && est_valid(y, x)) {
                error(y, x) = std::abs(est.depth(y, x) - gt.depth(y, x));
                both(y, x) = 255;
            }
        }
    }
    const double error_scale = std::max(1.0, 0.02 * depth.mean_gt_mm);
    std::vector<cv::Mat3b> top = {image::colour_mapped(gt.depth, gt_valid, lo, hi, "ground truth depth (mm)"),
                                  image::colour_mapped(est.depth, est_valid, lo, hi,
                                                       fmt::format("estimate: RMSE {:.2f} mm, fill {:.1f}%",
                                                                   depth.rmse_mm, 100 * depth.fill_rate)),
                                  image::colour_mapped(error, both, 0, error_scale, "|error| (mm)")};
    cv::Mat3b out;
    cv::hconcat(top, out);
    if (colour && !gt.colour.empty() && !est.colour.empty()) {
        cv::Mat1f cerr(gt.colour.size(), 0.0f);
        cv::Mat1b cboth(gt.colour.size(), 0);
        for (int y = 0; y < cerr.rows; ++y) {
            for (int x = 0; x < cerr.cols; ++x) {
                const cv::Vec3b e = est.colour(y, x);
                if (e == cv::Vec3b(0, 0, 0) || !gt.visible(y, x)) continue;
                const cv::Vec3f d = cv::Vec3f(e) - cv::Vec3f(gt.colour(y, x));
                cerr(y, x) = static_cast<float>(cv::norm(d) / std::sqrt(3.0));
                cboth(y, x) = 255;
            }
        }
        const int pad = top.front().rows - gt.colour.rows;
        const auto padded = [&](const cv::Mat3b& img, const std::string& label) {
            cv::Mat3b p(img.rows + pad, img.cols, cv::Vec3b(255, 255, 255));
            img.copyTo(p(cv::Rect(0, 0, img.cols, img.rows)));
            cv::putText(p, label, cv::Point(4, img.rows + pad - 8), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0),
                        1, cv::LINE_AA);
            return p;
        };
        std::vector<cv::Mat3b> bottom = {
            padded(gt.colour, "ground truth colour (albedo)"),
            padded(est.colour,
                   fmt::format("estimate: PSNR {:.1f} dB{}", colour->psnr_db,
                               colour->patches.empty() ? std::string()
                                                       : fmt::format(", mean CIEDE2000 {:.1f}", colour->mean_delta_e))),
            image::colour_mapped(cerr, cboth, 0, 64, "colour error (RMS of 8-bit R, G, B)")};
        cv::Mat3b row;
        cv::hconcat(bottom, row);
        cv::vconcat(out, row, out);
    }
    return out;
}

}  // namespace ergbd::eval
