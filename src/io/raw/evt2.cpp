#include "ergbd/io/raw/evt2.hpp"

#include <stdexcept>

#include <fmt/format.h>

#include "encoding.hpp"

namespace ergbd::raw::evt2 {
const WordTypeNames kWordTypeNames{"CD_OFF", "CD_ON", nullptr,         nullptr,    nullptr,       nullptr,
                                   nullptr,  nullptr, "EVT_TIME_HIGH", nullptr,    "EXT_TRIGGER", nullptr,
                                   nullptr,  nullptr, "OTHERS",        "CONTINUED"};

std::size_t Decoder::decode(std::span<const std::uint8_t> bytes, DecodeTarget& out) {
    if (problem_) return 0;
    const std::uint8_t* const begin = bytes.data();
    const std::uint8_t* const end = begin + bytes.size() / kWordBytes * kWordBytes;
    const std::uint8_t* p = begin;
    auto& by_type = counts_.by_type;

    p = skip_to_time_base<kWordBytes>(
        p, end, kTimeHigh, load_le<std::uint32_t>, [](std::uint32_t w) { return w >> kTypeShift; },
        [](std::uint32_t w) { return std::int64_t{w & kTimeHighMask} << kTimeLowBits; });

    EventCD* cd = out.cd + out.cd_count;
    EventCD* const cd_end = out.cd + out.cd_capacity;
    std::int64_t base = time_base_;
    const unsigned width = limits_.width;
    const unsigned height = limits_.height;
    for (; p < end && cd < cd_end; p += kWordBytes) {
        const auto w = load_le<std::uint32_t>(p);
        const unsigned type = w >> kTypeShift;
        ++by_type[type];
        switch (type) {
            case kCdOff:
            case kCdOn: {
                const unsigned x = (w >> kXShift) & kCoordMask;
                const unsigned y = w & kCoordMask;
                if (x >= width || y >= height) [[unlikely]] {
                    fail_outside(consumed_ + static_cast<std::uint64_t>(p - begin), x, y);
                    goto stop;
                }
                *cd++ = EventCD{static_cast<std::uint16_t>(x), static_cast<std::uint16_t>(y),
                                static_cast<std::int16_t>(type), base + ((w >> kTimeLowShift) & kTimeLowMask)};
                break;
            }
            case kTimeHigh:
                base = next_time_base<kTimeHighBits, kTimeLowBits>(base, w & kTimeHighMask);
                break;
            case kExtTrigger:
                out.triggers->push_back(
                    EventExtTrigger{static_cast<std::int16_t>(w & 1), base + ((w >> kTimeLowShift) & kTimeLowMask),
                                    static_cast<std::int16_t>((w >> kTriggerIdShift) & kTriggerIdMask)});
                break;
            default:  // OTHERS, CONTINUED and unknown types carry no CD or trigger event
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

void Encoder::encode(std::span<const EventCD> cd, std::span<const EventExtTrigger> triggers,
                     std::vector<std::uint8_t>& out) {
    out.reserve(out.size() + (cd.size() + triggers.size()) * Decoder::kWordBytes + 64);
    auto set_time = [&](std::int64_t t) {
        counter_.advance(t, "EVT2", [&out](std::int64_t field) {
            append_word(out, static_cast<std::uint32_t>((kTimeHigh << kTypeShift) | field));
        });
    };
    auto time_low = [](std::int64_t t) { return (static_cast<std::uint32_t>(t) & kTimeLowMask) << kTimeLowShift; };
    merge_by_time(
        cd, triggers,
        [&](const EventExtTrigger& e) {
            check_evt_trigger(e, static_cast<int>(kTriggerIdMask), "EVT2");
            set_time(e.t);
            append_word(out, (kExtTrigger << kTypeShift) | time_low(e.t) |
                                 (static_cast<std::uint32_t>(e.id) << kTriggerIdShift) |
                                 static_cast<std::uint32_t>(e.p));
        },
        [&](std::size_t i) {
            const EventCD& e = cd[i];
            check_evt_cd(e, "EVT2");
            set_time(e.t);
            append_word(out, (static_cast<std::uint32_t>(e.p) << kTypeShift) | time_low(e.t) |
                                 (std::uint32_t{e.x} << kXShift) | e.y);
            return i + 1;
        });
}

}  // namespace ergbd::raw::evt2
