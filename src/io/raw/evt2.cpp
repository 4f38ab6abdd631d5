#include "ergbd/io/raw/evt2.hpp"

#include <stdexcept>

#include <fmt/format.h>

#include "word_writer.hpp"

namespace ergbd::raw::evt2 {
namespace {

// OpenEB declares a wrap when TIME_HIGH falls by at least the counter's range less 10 steps; a smaller fall is a
// step back in time, not a wrap.
constexpr std::int64_t kLoopThresholdSteps = 10;
constexpr std::int64_t kMaxTimeBase = std::int64_t{kTimeHighMask} << kTimeLowBits;
constexpr std::int64_t kLoopThreshold = kMaxTimeBase - (kLoopThresholdSteps << kTimeLowBits);
// A gap longer than this many counter periods is refused rather than written as thousands of TIME_HIGH words.
constexpr std::int64_t kMaxLoopsPerGap = 1024;

}  // namespace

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
                base = next_time_base<kTimeLoop, kLoopThreshold>(base, std::int64_t{w & kTimeHighMask} << kTimeLowBits);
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

void Encoder::set_time(std::int64_t t, std::vector<std::uint8_t>& out) {
    const std::int64_t th = t >> kTimeLowBits;
    if (th == time_high_) return;
    auto put_time_high = [&out](std::int64_t field) {
        append_word(out, static_cast<std::uint32_t>((kTimeHigh << kTypeShift) | (field & kTimeHighMask)));
    };
    if (time_high_ < 0) {
        // Start the counter at zero so that the decoder counts the wraps up to the first event: absolute times
        // survive the round trip.
        put_time_high(0);
        time_high_ = 0;
    }
    const std::int64_t loops_now = time_high_ >> kTimeHighBits;
    const std::int64_t loops_new = th >> kTimeHighBits;
    if (th > time_high_) {
        if (loops_new - loops_now > kMaxLoopsPerGap) {
            throw std::invalid_argument(fmt::format(
                "EVT2: time {} us is {} counter periods (2^34 us) after the previous event; shift the times first", t,
                loops_new - loops_now));
        }
        // Cross each wrap as the sensor does: the counter's last value, then zero.
        for (std::int64_t loop = loops_now; loop < loops_new; ++loop) {
            if ((time_high_ & kTimeHighMask) != kTimeHighMask) put_time_high(kTimeHighMask);
            put_time_high(0);
            time_high_ = (loop + 1) << kTimeHighBits;
        }
    } else if (loops_new != loops_now || time_high_ - th >= kTimeHighMask - kLoopThresholdSteps) {
        throw std::invalid_argument(
            fmt::format("EVT2: time {} us runs back across a counter wrap; events must be in time order", t));
    }
    if (th != time_high_) put_time_high(th);
    time_high_ = th;
}

void Encoder::encode(std::span<const EventCD> cd, std::span<const EventExtTrigger> triggers,
                     std::vector<std::uint8_t>& out) {
    out.reserve(out.size() + (cd.size() + triggers.size()) * Decoder::kWordBytes + 64);
    std::size_t i = 0;
    std::size_t j = 0;
    while (i < cd.size() || j < triggers.size()) {
        if (j < triggers.size() && (i == cd.size() || triggers[j].t <= cd[i].t)) {
            const EventExtTrigger& e = triggers[j++];
            if (e.t < 0 || (e.p != 0 && e.p != 1) || e.id < 0 || e.id > static_cast<int>(kTriggerIdMask)) {
                throw std::invalid_argument(
                    fmt::format("EVT2 cannot carry trigger (p={}, id={}, t={}): expected p 0 or 1, id 0-31, t >= 0",
                                e.p, e.id, e.t));
            }
            set_time(e.t, out);
            append_word(out,
                        static_cast<std::uint32_t>((kExtTrigger << kTypeShift) |
                                                   ((static_cast<std::uint32_t>(e.t) & kTimeLowMask) << kTimeLowShift) |
                                                   (static_cast<std::uint32_t>(e.id) << kTriggerIdShift) |
                                                   static_cast<std::uint32_t>(e.p)));
        } else {
            const EventCD& e = cd[i++];
            if (e.t < 0 || (e.p != 0 && e.p != 1) || e.x > kCoordMask || e.y > kCoordMask) {
                throw std::invalid_argument(
                    fmt::format("EVT2 cannot carry CD event (x={}, y={}, p={}, t={}): expected x and y below 2048, "
                                "p 0 or 1, t >= 0",
                                e.x, e.y, e.p, e.t));
            }
            set_time(e.t, out);
            append_word(out,
                        static_cast<std::uint32_t>((static_cast<std::uint32_t>(e.p) << kTypeShift) |
                                                   ((static_cast<std::uint32_t>(e.t) & kTimeLowMask) << kTimeLowShift) |
                                                   (std::uint32_t{e.x} << kXShift) | e.y));
        }
    }
}

}  // namespace ergbd::raw::evt2
