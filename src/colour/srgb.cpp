#include "ergbd/colour/srgb.hpp"

#include <algorithm>
#include <cmath>

namespace ergbd::colour {

double srgb_to_linear(double v) {
    return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}

double linear_to_srgb(double v) {
    v = std::clamp(v, 0.0, 1.0);
    return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1 / 2.4) - 0.055;
}

Eigen::Vector3f srgb_to_linear(const std::array<int, 3>& srgb) {
    Eigen::Vector3f out;
    for (int c = 0; c < 3; ++c) {
        out[c] = static_cast<float>(srgb_to_linear(srgb[static_cast<std::size_t>(c)] / 255.0));
    }
    return out;
}

std::array<int, 3> linear_to_srgb(const Eigen::Vector3f& linear) {
    std::array<int, 3> out{};
    for (int c = 0; c < 3; ++c) {
        const double s = linear_to_srgb(static_cast<double>(linear[c]));
        out[static_cast<std::size_t>(c)] = static_cast<int>(std::lround(255 * s));
    }
    return out;
}

cv::Mat3b to_srgb8(const cv::Mat3f& linear, float scale) {
    cv::Mat3b out(linear.size(), cv::Vec3b(0, 0, 0));
    for (int y = 0; y < linear.rows; ++y) {
        for (int x = 0; x < linear.cols; ++x) {
            const cv::Vec3f& c = linear(y, x);
            if (c[0] < 0) continue;
            const auto s = linear_to_srgb(Eigen::Vector3f(c[0], c[1], c[2]) * scale);
            out(y, x) = cv::Vec3b(static_cast<uchar>(s[2]), static_cast<uchar>(s[1]), static_cast<uchar>(s[0]));
        }
    }
    return out;
}

}  // namespace ergbd::colour
