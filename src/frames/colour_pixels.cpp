#include "scan_passes.hpp"

namespace ergbd::frames {

void colour_pixels(std::span<const PixelScan> pixels, std::span<const std::uint32_t> touched,
                   const colour::Response& response, cv::Mat& colour) {
    auto* const out = colour.ptr<cv::Vec3f>();
    for (const std::uint32_t i : touched) {
        const PixelScan& px = pixels[i];
        if (!px.answer.any()) continue;
        const auto rgb = response.rgb(px.answer);
        out[i] = {rgb[0], rgb[1], rgb[2]};
    }
}

}  // namespace ergbd::frames
