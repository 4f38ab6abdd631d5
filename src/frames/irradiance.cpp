#include "ergbd/frames/irradiance.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace ergbd::frames {

IrradianceMap::IrradianceMap(const rig::Rig& rig, int spread_px)
    : rays_(rig.camera.height, rig.camera.width),
      projector_(static_cast<float>(rig.projector_center().x()), static_cast<float>(rig.projector_center().y()),
                 static_cast<float>(rig.projector_center().z())),
      spread_px_(spread_px | 1) {
    for (int y = 0; y < rays_.rows; ++y) {
        for (int x = 0; x < rays_.cols; ++x) {
            const Eigen::Vector3d r = rig.camera.ray(x, y);
            rays_(y, x) = cv::Vec3f(static_cast<float>(r.x()), static_cast<float>(r.y()), 1.0f);
        }
    }
}

namespace {

constexpr float kNear = 0.03f;  // within this share of the box's mean: the same surface

// Every pixel the depth of the nearest pixel with depth in its row (a surface's own up to half the lines' spacing,
// so that an edge stays an edge), rows without any taking the nearest row's.
cv::Mat1f nearest_depth(const cv::Mat1f& depth) {
    cv::Mat1f out(depth.size(), 0.0f);
    std::vector<int> filled;  // rows with depth
    std::vector<int> left(static_cast<std::size_t>(depth.cols));
    for (int y = 0; y < depth.rows; ++y) {
        const float* d = depth.ptr<float>(y);
        float* o = out.ptr<float>(y);
        int last = -1;
        for (int x = 0; x < depth.cols; ++x) {
            if (d[x] > 0) last = x;
            left[static_cast<std::size_t>(x)] = last;
        }
        if (last < 0) continue;
        filled.push_back(y);
        int next = -1;
        for (int x = depth.cols - 1; x >= 0; --x) {
            if (d[x] > 0) next = x;
            const int l = left[static_cast<std::size_t>(x)];
            o[x] = d[(l < 0 || (next >= 0 && next - x < x - l)) ? next : l];
        }
    }
    if (filled.empty()) return out;
    for (int y = 0, k = 0; y < depth.rows; ++y) {
        while (k + 1 < static_cast<int>(filled.size()) && std::abs(filled[static_cast<std::size_t>(k) + 1] - y) <=
                                                              std::abs(filled[static_cast<std::size_t>(k)] - y)) {
            ++k;
        }
        const int from = filled[static_cast<std::size_t>(k)];
        if (from != y) out.row(from).copyTo(out.row(y));
    }
    return out;
}

}  // namespace

cv::Mat1f IrradianceMap::operator()(const cv::Mat& depth_mm) const {
    CV_Assert(depth_mm.type() == CV_32F && depth_mm.size() == rays_.size());
    // The distance from each pixel's nearest depth; the slant from that depth smoothed over `spread_px`.
    const cv::Mat1f z = nearest_depth(depth_mm);
    const cv::Size box(spread_px_, spread_px_);
    cv::Mat1f mean;
    cv::boxFilter(z, mean, CV_32F, box);
    // The mean again, over only the pixels whose depth is near their own square's mean: a few pixels across a depth
    // edge (the wall behind a chart) would tilt a surface's smoothed depth, and so its normal, long before they moved
    // the mean at the pixel itself enough to count as an edge there.
    cv::Mat1f near_mean(z.size()), weight(z.size());
    for (int y = 0; y < z.rows; ++y) {
        for (int x = 0; x < z.cols; ++x) {
            const bool near = z(y, x) > 0 && std::abs(z(y, x) - mean(y, x)) <= kNear * mean(y, x);
            weight(y, x) = near ? 1.0f : 0.0f;
            near_mean(y, x) = near ? z(y, x) : 0.0f;
        }
    }
    cv::boxFilter(near_mean, near_mean, CV_32F, box, {-1, -1}, false);
    cv::boxFilter(weight, weight, CV_32F, box, {-1, -1}, false);
    cv::Mat1f smooth(z.size());
    for (int y = 0; y < z.rows; ++y) {
        for (int x = 0; x < z.cols; ++x) {
            smooth(y, x) = weight(y, x) > 0 ? near_mean(y, x) / weight(y, x) : mean(y, x);
        }
    }
    cv::Mat1f out(depth_mm.size(), 0.0f);
    constexpr int kStep = 2;        // the normal from points this many pixels apart
    constexpr float kEdge = 0.02f;  // a smoothed depth this far from the pixel's: an edge within the box
    const auto point = [&](int y, int x) { return rays_(y, x) * smooth(y, x); };
    for (int y = 0; y < z.rows; ++y) {
        for (int x = 0; x < z.cols; ++x) {
            if (z(y, x) <= 0) continue;
            const int x0 = std::max(0, x - kStep), x1 = std::min(z.cols - 1, x + kStep);
            const int y0 = std::max(0, y - kStep), y1 = std::min(z.rows - 1, y + kStep);
            const cv::Vec3f p = rays_(y, x) * z(y, x);
            // Near a depth edge the smoothed surface is neither side's: the pixel's surface is taken to face the
            // camera there.
            const bool edge = std::abs(smooth(y, x) - z(y, x)) > kEdge * z(y, x);
            const cv::Vec3f n = edge ? -p : (point(y, x1) - point(y, x0)).cross(point(y1, x) - point(y0, x));
            const cv::Vec3f to = projector_ - p;
            const double n_norm = cv::norm(n), r = cv::norm(to);
            if (n_norm <= 0 || r <= 0) continue;
            const double cos_incidence = std::abs(n.dot(to)) / (n_norm * r);
            const double r_m = r * 1e-3;
            out(y, x) = static_cast<float>(cos_incidence / (r_m * r_m));
        }
    }
    return out;
}

void divide_irradiance(cv::Mat& colour, const cv::Mat1f& irradiance, double reference) {
    CV_Assert(colour.type() == CV_32FC3 && colour.size() == irradiance.size());
    if (reference <= 0) return;
    for (int y = 0; y < colour.rows; ++y) {
        auto* c = colour.ptr<cv::Vec3f>(y);
        const float* e = irradiance.ptr<float>(y);
        for (int x = 0; x < colour.cols; ++x) {
            if (e[x] <= 0 || c[x][0] < 0) continue;
            const auto k = static_cast<float>(std::clamp(reference / e[x], 0.25, 4.0));
            c[x] *= k;
        }
    }
}

}  // namespace ergbd::frames
