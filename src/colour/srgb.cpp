#include "ergbd/colour/srgb.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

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

namespace {

// lround(255 * linear_to_srgb(v)) without a pow(): the code steps up from k to k + 1 where v reaches
// srgb_to_linear((k + 0.5) / 255). A table over 4096 bins of v gives each bin's first code; the curve is never
// steeper than 0.8 codes a bin (12.92 * 255 / 4096 at black), so a step or two from there finds v's.
struct Srgb8Table {
    static constexpr int kBins = 4096;
    std::array<double, 256> steps{};  // steps[255]: past 1, never reached
    std::array<std::uint8_t, kBins> first{};
    Srgb8Table() {
        for (std::size_t k = 0; k < 255; ++k) steps[k] = srgb_to_linear((static_cast<double>(k) + 0.5) / 255.0);
        steps[255] = 2;
        int code = 0;
        for (int b = 0; b < kBins; ++b) {
            const double v = static_cast<double>(b) / kBins;
            while (v >= steps[static_cast<std::size_t>(code)]) ++code;
            first[static_cast<std::size_t>(b)] = static_cast<std::uint8_t>(code);
        }
    }
};

int srgb8(double v) {
    static const Srgb8Table table;
    if (!(v > 0)) return 0;  // NaN too
    if (v >= 1) return 255;
    auto code = static_cast<std::size_t>(table.first[static_cast<std::size_t>(v * Srgb8Table::kBins)]);
    while (v >= table.steps[code]) ++code;
    return static_cast<int>(code);
}

}  // namespace

std::array<int, 3> linear_to_srgb(const Eigen::Vector3f& linear) {
    return {srgb8(linear[0]), srgb8(linear[1]), srgb8(linear[2])};
}

cv::Mat3b to_srgb8(const cv::Mat3f& linear, float scale) {
    cv::Mat3b out(linear.size(), cv::Vec3b(0, 0, 0));
    for (int y = 0; y < linear.rows; ++y) {
        for (int x = 0; x < linear.cols; ++x) {
            const cv::Vec3f& c = linear(y, x);
            if (c[0] < 0) continue;
            out(y, x) = cv::Vec3b(static_cast<uchar>(srgb8(c[2] * scale)), static_cast<uchar>(srgb8(c[1] * scale)),
                                  static_cast<uchar>(srgb8(c[0] * scale)));
        }
    }
    return out;
}

}  // namespace ergbd::colour
