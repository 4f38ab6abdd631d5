#pragma once
// Colour from a monochrome event camera: how a pixel answers the red, green and blue patterns, and the response
// that turns the answers into linear RGB.

#include <algorithm>
#include <array>
#include <cstdint>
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

/// Answers to linear RGB (0..1): per channel the pixel's ON events to that channel's pattern, times a gain that a
/// white reference sets (a white surface gives 1 in every channel). The default gains are the default simulated
/// sensor's: a white surface at 0.6 m answers a colour pattern with about two ON events.
///
/// What this can and cannot do: a log pixel with a refractory reset answers a bright step with one to three events
/// whatever its size, and its first event's delay carries the intensity only where the light is dim (tens of
/// microseconds against a jitter of ~50 us). So one scan gives a coarse colour; averaging scans refines it; a
/// response fitted on a colour checker (the calibration issue) replaces this one.
struct Response {
    std::array<double, 3> gain{0.5, 0.5, 0.5};
    /// The strength of one channel's answer, before the gain.
    [[nodiscard]] static double strength(const ChannelAnswer& a) { return static_cast<double>(a.on); }
    [[nodiscard]] std::array<float, 3> rgb(const PixelAnswer& p) const {
        std::array<float, 3> out{};
        for (std::size_t c = 0; c < 3; ++c) {
            out[c] = static_cast<float>(std::min(1.0, gain[c] * strength(p.channel[c])));
        }
        return out;
    }
    /// Gains from the answers of pixels that see a white surface: each channel's mean strength becomes 1.
    static Response white_reference(const std::vector<PixelAnswer>& white);
};

}  // namespace ergbd::colour
