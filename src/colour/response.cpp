#include "ergbd/colour/response.hpp"

#include <stdexcept>

namespace ergbd::colour {

Response Response::white_reference(const std::vector<PixelAnswer>& white) {
    Response r;
    for (std::size_t c = 0; c < 3; ++c) {
        double sum = 0;
        for (const auto& p : white) sum += strength(p.channel[c]);
        if (!(sum > 0)) throw std::invalid_argument("white reference: no pixel answered one of the colour channels");
        r.gain[c] = static_cast<double>(white.size()) / sum;
    }
    return r;
}

}  // namespace ergbd::colour
