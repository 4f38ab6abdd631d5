#include "ergbd/frames/smooth_colour.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "ergbd/colour/srgb.hpp"

namespace ergbd::frames {
namespace {

// sRGB and back by tables (4096 steps, interpolated: within 1e-4 of the curve), as a scan's every pixel goes through
// both.
constexpr int kSteps = 4096;
struct Curve {
    std::array<float, kSteps + 1> value{};
    [[nodiscard]] float operator()(float x) const {
        const float at = std::clamp(x, 0.0f, 1.0f) * kSteps;
        const int i = std::min(static_cast<int>(at), kSteps - 1);
        return value[static_cast<std::size_t>(i)] +
               (at - static_cast<float>(i)) *
                   (value[static_cast<std::size_t>(i) + 1] - value[static_cast<std::size_t>(i)]);
    }
};
template <double (*F)(double)>
const Curve& curve() {
    static const Curve c = [] {
        Curve t;
        for (int i = 0; i <= kSteps; ++i)
            t.value[static_cast<std::size_t>(i)] = static_cast<float>(F(static_cast<double>(i) / kSteps));
        return t;
    }();
    return c;
}

}  // namespace

void smooth_colour(cv::Mat& colour, int radius_px) {
    if (radius_px <= 0 || colour.empty()) return;
    CV_Assert(colour.type() == CV_32FC3);
    // A normalised box filter over the pixels with a colour: sum of colours over count of colours, window by window,
    // in sRGB, where the colour response is fitted and colour error measured (a mean in linear light reads lighter).
    // The count rides as a fourth channel, so that one filter does both.
    const Curve& to_srgb = curve<colour::linear_to_srgb>();
    const Curve& to_linear = curve<colour::srgb_to_linear>();
    // Kept per thread from scan to scan: fresh memory costs a page fault per 4 KiB, as much as the filter itself.
    // (A lambda run on another thread would see that thread's own: the workers get references.)
    thread_local cv::Mat4f known_kept, sum_kept;
    cv::Mat4f& known = known_kept;
    cv::Mat4f& sum = sum_kept;
    known.create(colour.size());
    cv::parallel_for_(cv::Range(0, colour.rows), [&](const cv::Range& rows) {
        for (int y = rows.start; y < rows.end; ++y) {
            const auto* c = colour.ptr<cv::Vec3f>(y);
            auto* k = known.ptr<cv::Vec4f>(y);
            for (int x = 0; x < colour.cols; ++x) {
                k[x] = c[x][0] >= 0 ? cv::Vec4f(to_srgb(c[x][0]), to_srgb(c[x][1]), to_srgb(c[x][2]), 1.0f)
                                    : cv::Vec4f(0, 0, 0, 0);
            }
        }
    });
    const cv::Size window(2 * radius_px + 1, 2 * radius_px + 1);
    cv::boxFilter(known, sum, CV_32F, window, {-1, -1}, false, cv::BORDER_CONSTANT);
    cv::parallel_for_(cv::Range(0, colour.rows), [&](const cv::Range& rows) {
        for (int y = rows.start; y < rows.end; ++y) {
            auto* c = colour.ptr<cv::Vec3f>(y);
            const auto* s = sum.ptr<cv::Vec4f>(y);
            for (int x = 0; x < colour.cols; ++x) {
                if (c[x][0] < 0) continue;
                const float n = s[x][3];
                c[x] = {to_linear(s[x][0] / n), to_linear(s[x][1] / n), to_linear(s[x][2] / n)};
            }
        }
    });
}

}  // namespace ergbd::frames
