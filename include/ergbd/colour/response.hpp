#pragma once
// Colour from a monochrome event camera: how a pixel answers the red, green and blue patterns, and the response
// that turns the answers into linear RGB.

#include <algorithm>
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

namespace ergbd::colour {

/// What one pixel did while one colour channel's pattern was on (events shifted by the latency). Four bytes, so that
/// a scan's state for every pixel stays small.
struct ChannelAnswer {
    std::uint8_t on = 0;
    std::uint8_t off = 0;
    std::uint16_t first_on_us = kNoEvent;  ///< from the pattern's start to the first ON event
    static constexpr std::uint16_t kNoEvent = UINT16_MAX;
};

struct PixelAnswer {
    std::array<ChannelAnswer, 3> channel;
    void add(int c, bool on, float since_onset_us) {
        ChannelAnswer& a = channel[static_cast<std::size_t>(c)];
        if (on) {
            const auto t = static_cast<std::uint16_t>(std::clamp(since_onset_us, 0.0f, 65534.0f));
            a.first_on_us = std::min(a.first_on_us, t);
            if (a.on < UINT8_MAX) ++a.on;
        } else if (a.off < UINT8_MAX) {
            ++a.off;
        }
    }
    [[nodiscard]] bool any() const {
        return channel[0].on + channel[1].on + channel[2].on + channel[0].off + channel[1].off + channel[2].off > 0;
    }
};

/// The answers a fitted response reads: which of the 64 combinations of the three channels' ON counts (0, 1, 2, 3 or
/// more each; index 16 R + 4 G + B) the pixel gave, as one of 64 indicators; then per channel the first ON event's
/// delay on kDelayKnots hat functions, evenly spaced in log delay from kFirstKnotUs doubling each (all 0 without an
/// ON event), and whether there was an OFF event; then a constant.
inline constexpr int kCountCombinations = 64;
inline constexpr int kDelayKnots = 9;
inline constexpr double kFirstKnotUs = 4;
inline constexpr int kFeatures = kCountCombinations + 3 * (kDelayKnots + 1) + 1;
using Features = std::array<double, kFeatures>;
[[nodiscard]] Features features(const PixelAnswer& p);

/// Answers to linear RGB (0..1), in one of two ways.
///
/// Gains (the default): per channel the pixel's ON events to that channel's pattern, times a gain that a white
/// reference sets (a white surface gives 1 in every channel). The default gains are the default simulated sensor's:
/// a white surface at 0.6 m answers a colour pattern with about two ON events.
///
/// Fitted (calib/colour.hpp, from a recording of a colour checker): sRGB = matrix x features(answer), clipped to
/// 0..1, then linearised. Each output channel reads every channel's answers, jointly: the channels' responses and
/// the colour correction in one least-squares fit, in sRGB because that is where colour error is measured. It
/// learns what a count cannot say alone: a log pixel with a refractory reset answers a bright step with one to
/// three events whatever its size (a dimmer surface, with a slower photoreceptor, can give more), the first event
/// comes later the dimmer the light, and with R, G and B back to back a channel darker than the one before gives
/// nothing, so a count means different things beside different counts of the other channels.
struct Response {
    std::array<double, 3> gain{0.5, 0.5, 0.5};
    std::optional<std::array<Features, 3>> matrix;  ///< rows: R, G, B (sRGB 0..1)
    /// The projector's light on the chart it was fitted on (cos(incidence) / r^2, 1/m^2, frames/irradiance.hpp): a
    /// pixel's first answer comes sooner the more light reaches it, so a frame's colour is divided by its pixels'
    /// light relative to this. 0: not known (no division).
    double reference_irradiance = 0;

    /// The strength of one channel's answer, before the gain.
    [[nodiscard]] static double strength(const ChannelAnswer& a) { return static_cast<double>(a.on); }
    [[nodiscard]] std::array<float, 3> rgb(const PixelAnswer& p) const;
    /// Gains from the answers of pixels that see a white surface: each channel's mean strength becomes 1.
    static Response white_reference(const std::vector<PixelAnswer>& white);
};

}  // namespace ergbd::colour
