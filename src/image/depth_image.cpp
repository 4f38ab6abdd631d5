#include "ergbd/image/depth_image.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace ergbd::image {

cv::Mat1w depth_mm16(const cv::Mat1f& depth) {
    cv::Mat1w out(depth.size());
    for (int y = 0; y < depth.rows; ++y) {
        for (int x = 0; x < depth.cols; ++x) {
            const float z = depth(y, x);
            out(y, x) = z > 0 ? static_cast<std::uint16_t>(std::clamp(std::lround(z), 1L, 65535L)) : 0;
        }
    }
    return out;
}

std::pair<double, double> depth_display_range(const cv::Mat1f& depth) {
    std::vector<float> v;
    for (auto it = depth.begin(); it != depth.end(); ++it) {
        if (*it > 0) v.push_back(*it);
    }
    if (v.empty()) return {0, 1};
    std::sort(v.begin(), v.end());
    const auto at = [&](double q) { return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))]; };
    double lo = at(0.01), hi = at(0.99);
    const double middle = at(0.5);
    if (hi - lo < 0.04 * middle) {  // a flat scene: show +-2% around it rather than rounding noise
        lo = std::min(lo, 0.98 * middle);
        hi = std::max(hi, 1.02 * middle);
    }
    if (hi <= lo) hi = lo + 1;
    return {lo, hi};
}

}  // namespace ergbd::image
