#include <limits>

#include <opencv2/imgproc.hpp>

#include "depth_filters.hpp"

namespace ergbd::frames {

// Beside a surface 10% nearer (within three pixels), a pixel may see both, the far one through the silhouette's
// edge (a "flying pixel"). The nearest depth around each pixel is an erosion with the empty pixels counted as
// infinitely far (over the whole image: OpenCV's is vectorised).
std::uint64_t drop_flying_pixels(Frame& frame, const PixelList& candidates, FilterScratch& scratch) {
    frame.depth.copyTo(scratch.far);
    scratch.far.setTo(std::numeric_limits<float>::max(), frame.depth <= 0);
    cv::erode(scratch.far, scratch.nearest, cv::getStructuringElement(cv::MORPH_RECT, {7, 7}));
    const float* const depth = frame.depth.ptr<float>();
    const float* const nearest = scratch.nearest.ptr<float>();
    return drop_where(frame, candidates, scratch,
                      [&](std::uint32_t i, int, int) { return nearest[i] < 0.9f * depth[i]; });
}

}  // namespace ergbd::frames
