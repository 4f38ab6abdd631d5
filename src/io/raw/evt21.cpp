#include "ergbd/io/raw/evt21.hpp"

#include <bit>

namespace ergbd::raw::evt21 {
const WordTypeNames kWordTypeNames{"EVT_NEG", "EVT_POS", nullptr,         nullptr,    nullptr,       nullptr,
                                   nullptr,   nullptr,   "EVT_TIME_HIGH", nullptr,    "EXT_TRIGGER", nullptr,
                                   nullptr,   nullptr,   "OTHERS",        "CONTINUED"};

std::size_t Decoder::decode(std::span<const std::uint8_t> bytes, DecodeTarget& out) {
    if (problem_) return 0;
    const std::uint8_t* const begin = bytes.data();
    const std::uint8_t* const end = begin + bytes.size() / kWordBytes * kWordBytes;
    const std::uint8_t* p = begin;
    auto& by_type = counts_.by_type;
    const bool legacy = legacy_order_;
    auto load = [legacy](const std::uint8_t* q) {
        const auto w = load_le<std::uint64_t>(q);
        return legacy ? std::rotl(w, 32) : w;
    };

    p = skip_to_time_base<kWordBytes>(
        p, end, kTimeHigh, load, [](std::uint64_t w) { return static_cast<unsigned>(w >> kTypeShift); },
        [](std::uint64_t w) {
            return static_cast<std::int64_t>((w >> kTimeHighShift) & kTimeHighMask) << kTimeLowBits;
        });

    EventCD* cd = out.cd + out.cd_count;
    EventCD* const cd_end = out.cd + out.cd_capacity;
    std::int64_t base = time_base_;
    const unsigned width = limits_.width;
    const unsigned height = limits_.height;
    for (; p < end && static_cast<std::size_t>(cd_end - cd) >= kMaxEventsPerWord; p += kWordBytes) {
        const std::uint64_t w = load(p);
        const auto type = static_cast<unsigned>(w >> kTypeShift);
        ++by_type[type];
        switch (type) {
            case kEvtNeg:
            case kEvtPos: {
                auto valid = static_cast<std::uint32_t>(w);
                if (valid == 0) break;
                const auto x0 = static_cast<unsigned>((w >> kXShift) & kCoordMask);
                const auto y = static_cast<unsigned>((w >> kYShift) & kCoordMask);
                const unsigned x_last = x0 + 31u - static_cast<unsigned>(std::countl_zero(valid));
                if (x_last >= width || y >= height) [[unlikely]] {
                    fail_outside(consumed_ + static_cast<std::uint64_t>(p - begin), x_last, y);
                    goto stop;
                }
                const std::int64_t t = base + static_cast<std::int64_t>((w >> kTimeLowShift) & kTimeLowMask);
                do {
                    const auto i = static_cast<unsigned>(std::countr_zero(valid));
                    *cd++ = EventCD{static_cast<std::uint16_t>(x0 + i), static_cast<std::uint16_t>(y),
                                    static_cast<std::int16_t>(type), t};
                    valid &= valid - 1;
                } while (valid != 0);
                break;
            }
            case kTimeHigh:
                base = next_time_base<kTimeHighBits, kTimeLowBits>(
                    base, static_cast<std::int64_t>((w >> kTimeHighShift) & kTimeHighMask));
                break;
            case kExtTrigger:
                out.triggers->push_back(
                    EventExtTrigger{static_cast<std::int16_t>((w >> kTriggerEdgeShift) & 1),
                                    base + static_cast<std::int64_t>((w >> kTimeLowShift) & kTimeLowMask),
                                    static_cast<std::int16_t>((w >> kTriggerIdShift) & kTriggerIdMask)});
                break;
            default:
                break;
        }
    }
stop:
    time_base_ = base;
    out.cd_count = static_cast<std::size_t>(cd - out.cd);
    const auto used = static_cast<std::size_t>(p - begin);
    consumed_ += used;
    return used;
}

}  // namespace ergbd::raw::evt21
