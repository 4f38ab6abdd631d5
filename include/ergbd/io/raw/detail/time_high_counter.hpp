#pragma once
// Keeping an EVT decoder's time counter in step while encoding: shared by the EVT 2.0 and 3.0 encoders.

#include <cstdint>
#include <stdexcept>
#include <string_view>

#include <fmt/format.h>

namespace ergbd::raw {

/// The TIME_HIGH words that bring a decoder's time counter (kHighBits of TIME_HIGH above kLowBits carried by other
/// words) to a new time. The counter starts at zero, so that the decoder counts the wraps up to the first event and
/// absolute times survive; each wrap is written as the sensor writes it, the counter's last value then zero, which
/// OpenEB's rule reads as a wrap.
template <unsigned kHighBits, unsigned kLowBits, std::int64_t kMaxWrapsPerGap>
class TimeHighCounter {
public:
    static constexpr std::int64_t kMask = (std::int64_t{1} << kHighBits) - 1;
    static constexpr std::int64_t kWrapThresholdSteps = 10;  // OpenEB: a fall of the range less 10 steps is a wrap

    /// Brings the counter to `t`, calling put(field) for each TIME_HIGH word. Returns true if it wrote any. Throws
    /// std::invalid_argument if `t` is more than kMaxWrapsPerGap wraps ahead, or back across a wrap.
    template <class Put>
    bool advance(std::int64_t t, std::string_view format, Put put) {
        const std::int64_t th = t >> kLowBits;
        if (th == high_) return false;
        if (high_ < 0) {
            put(0);
            high_ = 0;
        }
        const std::int64_t wraps_now = high_ >> kHighBits;
        const std::int64_t wraps_new = th >> kHighBits;
        if (th > high_) {
            if (wraps_new - wraps_now > kMaxWrapsPerGap) {
                throw std::invalid_argument(
                    fmt::format("{}: time {} us is {} counter periods (2^{} us) after the previous event; shift the "
                                "times first",
                                format, t, wraps_new - wraps_now, kHighBits + kLowBits));
            }
            for (std::int64_t wrap = wraps_now; wrap < wraps_new; ++wrap) {
                if ((high_ & kMask) != kMask) put(kMask);
                put(0);
                high_ = (wrap + 1) << kHighBits;
            }
        } else if (wraps_new != wraps_now || high_ - th >= kMask - kWrapThresholdSteps) {
            throw std::invalid_argument(
                fmt::format("{}: time {} us runs back across a counter wrap; events must be in time order", format, t));
        }
        if (th != high_) put(th & kMask);
        high_ = th;
        return true;
    }

private:
    std::int64_t high_ = -1;  // absolute t >> kLowBits of the last TIME_HIGH; -1 before the first
};

}  // namespace ergbd::raw
