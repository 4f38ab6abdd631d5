#include "depth_filters.hpp"

namespace ergbd::frames {

std::uint64_t filter_depth(Frame& frame, Support support, const PixelList& candidates, FilterScratch& scratch) {
    std::uint64_t dropped = drop_unsupported(frame, support, candidates, scratch);
    dropped += drop_flying_pixels(frame, candidates, scratch);
    if (support.wide > 0) dropped += drop_lone_dots(frame, support, candidates, scratch);
    return dropped;
}

}  // namespace ergbd::frames
