#include "ergbd/io/raw/decoder.hpp"

#include <fmt/format.h>

namespace ergbd::raw {

void DecoderBase::fail_outside(std::uint64_t offset, unsigned x, unsigned y) {
    problem_ = DecodeProblem{
        offset,
        geometry_.known()
            ? fmt::format("event at x={}, y={} is outside the {} sensor: expected x < {} and y < {} "
                          "(is the format or geometry in the header right?)",
                          x, y, geometry_.str(), geometry_.width, geometry_.height)
            : fmt::format("event at x={}, y={} is beyond the format's {} columns and rows", x, y, kMaxEvtCoordinate)};
}

}  // namespace ergbd::raw
