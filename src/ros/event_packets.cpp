#include "ergbd/ros/event_packets.hpp"

#include <algorithm>

namespace ergbd::ros {

void EventPacketer::open(timestamp_us t) {
    packet_ = {};
    packet_.first_t = t;
    packet_.last_t = t;
    encoder_.restart();
    open_ = true;
}

void EventPacketer::flush(const Emit& emit) {
    if (open_ && packet_.events > 0) emit(std::move(packet_));
    open_ = false;
}

void EventPacketer::add(const EventBatch& batch, const Emit& emit) {
    const auto& cd = batch.cd;
    const auto& tr = batch.triggers;
    // Small pieces, so that a packet closes near its byte limit; each piece's triggers are those before its last CD
    // event's microsecond (the encoder puts a microsecond's triggers before its CD events).
    constexpr std::size_t kPiece = 4096;
    std::size_t i = 0, k = 0;
    while (i < cd.size() || k < tr.size()) {
        const timestamp_us next = i < cd.size() && (k >= tr.size() || cd[i].t <= tr[k].t) ? cd[i].t : tr[k].t;
        if (open_ && next >= packet_.first_t + limits_.span_us) flush(emit);
        if (!open_) open(next);
        const timestamp_us end_t = packet_.first_t + limits_.span_us;  // the packet's events are before this
        std::size_t i_end = std::lower_bound(cd.begin() + static_cast<std::ptrdiff_t>(i), cd.end(), end_t,
                                             [](const EventCD& e, timestamp_us t) { return e.t < t; }) -
                            cd.begin();
        i_end = std::min(i_end, i + kPiece);
        // Triggers up to the piece's end: all before end_t if the piece reaches it, else before the next CD event.
        const timestamp_us trigger_end = i_end < cd.size() && cd[i_end].t < end_t ? cd[i_end].t : end_t;
        const std::size_t k_end = std::lower_bound(tr.begin() + static_cast<std::ptrdiff_t>(k), tr.end(), trigger_end,
                                                   [](const EventExtTrigger& e, timestamp_us t) { return e.t < t; }) -
                                  tr.begin();
        const std::span<const EventCD> cd_piece(cd.data() + i, i_end - i);
        const std::span<const EventExtTrigger> tr_piece(tr.data() + k, k_end - k);
        encoder_.encode(cd_piece, tr_piece, packet_.words);
        packet_.events += cd_piece.size() + tr_piece.size();
        if (!cd_piece.empty()) packet_.last_t = std::max(packet_.last_t, cd_piece.back().t);
        if (!tr_piece.empty()) packet_.last_t = std::max(packet_.last_t, tr_piece.back().t);
        i = i_end;
        k = k_end;
        if (packet_.words.size() >= limits_.bytes) flush(emit);
    }
}

}  // namespace ergbd::ros
