#pragma once
// Small helpers for the tool's human-readable reports.

#include <cstdint>
#include <string>

#include <fmt/format.h>

namespace ergbd::cli {

/// 1234567 -> "1,234,567".
inline std::string with_commas(std::uint64_t n) {
    std::string digits = std::to_string(n);
    std::string out;
    const std::size_t lead = digits.size() % 3;
    for (std::size_t i = 0; i < digits.size(); ++i) {
        if (i != 0 && (i - lead) % 3 == 0 && i >= lead) out.push_back(',');
        out.push_back(digits[i]);
    }
    return out;
}

/// A duration in microseconds, in the unit a person reads best.
inline std::string human_duration_us(std::int64_t us) {
    if (us < 1'000) return fmt::format("{} us", us);
    if (us < 1'000'000) return fmt::format("{:.3f} ms", static_cast<double>(us) / 1e3);
    return fmt::format("{:.3f} s", static_cast<double>(us) / 1e6);
}

/// Events per second as "12.3 Mev/s" or "456 kev/s".
inline std::string human_rate(double ev_per_s) {
    if (ev_per_s >= 1e6) return fmt::format("{:.2f} Mev/s", ev_per_s / 1e6);
    if (ev_per_s >= 1e3) return fmt::format("{:.1f} kev/s", ev_per_s / 1e3);
    return fmt::format("{:.0f} ev/s", ev_per_s);
}

}  // namespace ergbd::cli
