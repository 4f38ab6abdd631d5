#pragma once
// What the camera sees of a static scene, rendered once with Embree: for each pixel, S x S sub-pixel rays, where
// each lands, where the projector sees that point (or that it is in the projector's shadow), and how strongly the
// projector lights it. Any pattern's irradiance on the sensor then follows by looking the sub-samples up in the
// pattern's image: the diamond layout and sub-pixel coverage at pattern edges come for free.

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "ergbd/pattern/sequence.hpp"
#include "ergbd/rig/rig.hpp"
#include "ergbd/sim/scene.hpp"

namespace ergbd::sim {

/// One sub-pixel ray.
struct Sample {
    std::int32_t mirror = -1;  ///< row * 912 + column of the DMD mirror that lights the point; -1 if none does
    float shade = 0;           ///< cos(incidence) * (600 mm / distance to the projector)^2
    std::array<float, 3> albedo{};
};

struct CameraView {
    int width = 0;
    int height = 0;
    int samples_per_side = 1;
    std::vector<Sample> samples;  ///< pixel-major: (y * width + x) * S^2 + s
    // Ground truth from each pixel's centre ray.
    cv::Mat1f depth;        ///< camera Z of the surface, mm; 0 where the ray hits nothing
    cv::Mat3f albedo;       ///< linear RGB of the surface
    cv::Mat1f projector_x;  ///< orthogonal projector coordinates of the point; NaN if the projector cannot light it
    cv::Mat1f projector_y;

    [[nodiscard]] int samples_per_pixel() const { return samples_per_side * samples_per_side; }
};

/// Renders the view (Embree: camera rays, then a shadow ray from each hit to the projector).
CameraView render_view(const Scene& scene, const rig::Rig& rig, int samples_per_side = 3);

/// The view of a scene whose objects move, time after time: the rays and the still objects are set up once, and
/// each call re-traces only the pixels a moving object can change (its bounding sphere as the camera sees it, or as
/// it shades the still surfaces from the projector, now or at the call before). Each view is render_view() of
/// Scene::at(t) but where Embree's refitted trees split a tie otherwise.
class MovingView {
public:
    MovingView(const Scene& scene, const rig::Rig& rig, int samples_per_side);
    ~MovingView();
    MovingView(const MovingView&) = delete;
    MovingView& operator=(const MovingView&) = delete;
    /// The view at time t (seconds); `changed` gets the pixels (row-major, ascending) re-traced since the call
    /// before: every pixel on the first call.
    const CameraView& at(double t_s, std::vector<std::uint32_t>& changed);
    [[nodiscard]] const CameraView& view() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// Each LED's light relative to the rig's (pattern::Sequence::led_scale(): its current against the power-up one).
using LedScale = std::array<double, 3>;

/// The irradiance on each camera pixel (row-major) while a pattern shows `native` with `led`, plus the ambient light:
/// in units of the projector's full white on a white surface 600 mm away, as the monochrome sensor weighs the LEDs.
std::vector<float> pattern_irradiance(const CameraView& view, const rig::Rig& rig, const Scene& scene,
                                      const cv::Mat1b& native, pattern::Led led, const LedScale& scale = {1, 1, 1});

/// Every state's irradiance on a pixel at once (a state being a pattern and its LED), pixel by pixel: the values
/// pattern_irradiance() gives for each, bit for bit, without an image of floats per pattern. Each mirror keeps the
/// set of states it is on in, so a pixel costs a look-up per sub-pixel sample.
class PatternLights {
public:
    PatternLights(const CameraView& view, const rig::Rig& rig, const Scene& scene, int states);
    /// State s shows `native` with `led`.
    void set_state(int s, const cv::Mat1b& native, pattern::Led led, const LedScale& scale = {1, 1, 1});
    [[nodiscard]] int states() const { return states_; }
    /// The irradiance of every state on `pixel` (row-major index), into out[0 .. states()).
    void pixel(std::size_t pixel, float* out) const;

private:
    const CameraView& view_;
    const rig::Rig& rig_;
    const Scene& scene_;
    int states_;
    std::size_t words_;                             // 64-bit words of state bits per mirror
    std::vector<std::uint64_t> on_;                 // per mirror, the states it is on in
    std::vector<std::array<float, 3>> led_weight_;  // per state
    std::array<float, 3> ambient_weight_{};
};

}  // namespace ergbd::sim
