// libFuzzer target: the sequencer on arbitrary trigger streams (edges missing, extra, of any width, on any channel,
// several in one microsecond). Whatever comes, its patterns are in time order, none ends before it starts, each is
// a pattern of a candidate, and nothing before resolved_until() is revised.
#include <cstdint>
#include <cstdio>
#include <limits>

#include "ergbd/pattern/sequence.hpp"
#include "ergbd/trigger/sequencer.hpp"

namespace {

// Candidates that share an ID (M3L23, M3L45, M3D45 by its code) and ones with gaps and other modes.
std::vector<ergbd::pattern::Sequence> candidates() {
    std::vector<ergbd::pattern::Sequence> out;
    for (const char* name : {"M1", "M2L1", "M3L23", "M3L45", "M3D45", "M4L23-gap"}) {
        out.push_back(ergbd::pattern::make_sequence(ergbd::pattern::parse_sequence_name(name)));
    }
    return out;
}

}  // namespace

// Three bytes an edge: the time since the previous edge (16 bits, little-endian), then the polarity (bit 0) and
// the channel (bits 1-2).
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace ergbd;
    static const std::vector<pattern::Sequence> sequences = candidates();
    trigger::Sequencer sequencer(sequences);
    timestamp_us t = 1000;
    timestamp_us resolved = std::numeric_limits<timestamp_us>::min();
    timestamp_us last_start = std::numeric_limits<timestamp_us>::min();
    const auto broken = [](const char* what, timestamp_us a, timestamp_us b) {
        std::fprintf(stderr, "broken: %s (%lld, %lld)\n", what, static_cast<long long>(a), static_cast<long long>(b));
        __builtin_trap();
    };
    const auto check = [&] {
        const timestamp_us resolved_before = resolved;
        const timestamp_us r = sequencer.resolved_until();
        if (r < resolved) broken("resolved_until went back", resolved, r);
        resolved = r;
        for (const trigger::PatternSlot& s : sequencer.slots()) {
            if (s.start < last_start) broken("a slot starts before the one before it", last_start, s.start);
            if (s.end <= s.start) broken("a slot ends before it starts", s.start, s.end);
            if (s.start < resolved_before) broken("a slot starts before what was resolved", resolved_before, s.start);
            if (s.sequence < 0 || static_cast<std::size_t>(s.sequence) >= sequences.size()) __builtin_trap();
            const auto& seq = sequences[static_cast<std::size_t>(s.sequence)];
            if (s.pattern < 0 || static_cast<std::size_t>(s.pattern) >= seq.patterns.size()) __builtin_trap();
            last_start = s.start;
        }
        sequencer.slots().clear();
    };
    for (std::size_t i = 0; i + 3 <= size; i += 3) {
        t += data[i] | (data[i + 1] << 8);
        const auto flags = data[i + 2];
        sequencer.push(
            EventExtTrigger{static_cast<std::int16_t>(flags & 1), t, static_cast<std::int16_t>((flags >> 1) & 3)});
        if (flags & 8) sequencer.advance(t);
        check();
    }
    sequencer.finish();
    check();
    return 0;
}
