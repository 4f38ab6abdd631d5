#include "ergbd/colour/response.hpp"

#include "ergbd/colour/srgb.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace ergbd::colour {

namespace {

// The features are one of the 64 count indicators and ten more: the combination's index, and those ten.
constexpr std::size_t kTail = kFeatures - kCountCombinations;
std::size_t sparse_features(const PixelAnswer& p, std::array<double, kTail>& tail) {
    tail = {};
    std::size_t combination = 0;
    for (std::size_t c = 0; c < 3; ++c) {
        const ChannelAnswer& a = p.channel[c];
        combination = 4 * combination + std::min<std::size_t>(a.on, 3);
        double* const out = tail.data() + (kDelayKnots + 1) * c;
        if (a.on > 0) {
            // The delay's place among the knots (log2 of delay / first knot), shared by the two around it.
            const double at = std::clamp(std::log2(std::max(1.0, static_cast<double>(a.first_on_us)) / kFirstKnotUs),
                                         0.0, static_cast<double>(kDelayKnots - 1));
            const auto k = std::min(static_cast<int>(at), kDelayKnots - 2);
            const double w = at - k;
            out[k] = 1 - w;
            out[k + 1] = w;
        }
        out[kDelayKnots] = a.off > 0 ? 1 : 0;
    }
    tail[kTail - 1] = 1;
    return combination;
}

// srgb_to_linear on 0..1 from a table, linear between its 4,096 steps (within 1e-7 of the formula): a fitted
// response linearises three values a pixel, and pow() would cost more than the rest of its colour.
double srgb_to_linear_tabled(double v) {
    constexpr int kSteps = 4096;
    static const std::array<float, kSteps + 2> table = [] {
        std::array<float, kSteps + 2> t{};
        for (std::size_t i = 0; i < t.size(); ++i) {
            t[i] = static_cast<float>(srgb_to_linear(static_cast<double>(i) / kSteps));
        }
        return t;
    }();
    const double at = std::clamp(v, 0.0, 1.0) * kSteps;
    const auto i = static_cast<std::size_t>(at);
    return table[i] + (at - static_cast<double>(i)) * (table[i + 1] - table[i]);
}

}  // namespace

Features features(const PixelAnswer& p) {
    std::array<double, kTail> tail;
    Features f{};
    f[sparse_features(p, tail)] = 1;
    std::copy(tail.begin(), tail.end(), f.begin() + kCountCombinations);
    return f;
}

std::array<float, 3> Response::rgb(const PixelAnswer& p) const {
    std::array<float, 3> out{};
    if (matrix) {
        // matrix x features(p), reading only the one count indicator that is set.
        std::array<double, kTail> tail;
        const std::size_t combination = sparse_features(p, tail);
        for (std::size_t c = 0; c < 3; ++c) {
            const Features& row = (*matrix)[c];
            double s = row[combination];
            for (std::size_t j = 0; j < kTail; ++j) s += row[kCountCombinations + j] * tail[j];
            out[c] = static_cast<float>(srgb_to_linear_tabled(s));
        }
        return out;
    }
    for (std::size_t c = 0; c < 3; ++c) {
        out[c] = static_cast<float>(std::min(1.0, gain[c] * strength(p.channel[c])));
    }
    return out;
}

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
