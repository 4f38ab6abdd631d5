// Reading AEDAT 4.0 files: the IOHeader, then two cursors over the packets, one taking the events stream's and one
// the triggers stream's, paired by PairedReader. The recorder writes each stream's packets as they come, so a
// trigger packet may follow event packets later than its edges; reading the two streams apart gives batches whose
// triggers fall in the time span of their CD events, as a DAT pair's do, in the memory of a packet per stream.

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstring>
#include <map>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include <fmt/format.h>

#include "../paired_reader.hpp"
#include "ergbd/io/raw/decoder.hpp"
#include "info_node.hpp"
#include "packets.hpp"

namespace ergbd::detail {
namespace {

using namespace aedat4;

/// What the IOHeader says.
struct Layout {
    Compression compression = Compression::None;
    std::uint64_t first_packet = 0;
    std::int64_t data_table = -1;  ///< the FileDataTable's offset, where the packets end; -1 if none
    std::vector<StreamInfo> streams;
    std::vector<int> ids;
};

Layout read_layout(ByteSource& source) {
    const std::string& name = source.name();
    source.seek(0);
    const std::span<const std::uint8_t> version = source.next(kVersionLine.size());
    if (version.size() != kVersionLine.size() || std::memcmp(version.data(), kVersionLine.data(), version.size())) {
        throw InputError(name, 0, "expected the AEDAT 4.0 version line '#!AER-DAT4.0\\r\\n'");
    }
    const std::span<const std::uint8_t> size_bytes = source.next(4);
    if (size_bytes.size() != 4) throw InputError(name, kHeaderSizeOffset, "the file ends before the IOHeader");
    const std::uint32_t size = raw::load_le<std::uint32_t>(size_bytes.data());
    Layout l;
    l.first_packet = kHeaderSizeOffset + 4 + std::uint64_t{size};
    if (size > kMaxPacketBytes || l.first_packet > source.size()) {
        throw InputError(
            name, kHeaderSizeOffset,
            fmt::format("the IOHeader's size is {} bytes, {} follow it", size, source.size() - kHeaderSizeOffset - 4));
    }
    // The size prefix and the flatbuffer, in a buffer of their own (aligned for the flatbuffer's reads).
    source.seek(kHeaderSizeOffset);
    const std::span<const std::uint8_t> header = source.next(4 + std::size_t{size});
    const std::vector<std::uint8_t> fb(header.begin(), header.end());
    flatbuffers::Verifier verifier(fb.data(), fb.size());
    if (!verifier.VerifySizePrefixedBuffer<IoHeaderTable>(kIoHeaderId.data())) {
        throw InputError(name, kHeaderSizeOffset + 4,
                         "the IOHeader does not verify as a flatbuffer with identifier 'IOHE' and the fields "
                         "compression, dataTablePosition and infoNode");
    }
    const IoHeaderTable& t = *flatbuffers::GetSizePrefixedRoot<IoHeaderTable>(fb.data());
    if (t.compression() < 0 || t.compression() >= static_cast<std::int32_t>(kCompressionNames.size())) {
        throw InputError(
            name, kHeaderSizeOffset + 4,
            fmt::format("the IOHeader's compression is {}: expected 0 (NONE) to 4 (ZSTD_HIGH)", t.compression()));
    }
    l.compression = static_cast<Compression>(t.compression());
    l.data_table = t.data_table_position();
    if (l.data_table != -1 && (l.data_table < 0 || static_cast<std::uint64_t>(l.data_table) < l.first_packet)) {
        throw InputError(name, kHeaderSizeOffset + 4,
                         fmt::format("the IOHeader places the FileDataTable at byte {}: expected -1 (none) or a byte "
                                     "from {}, after the header",
                                     l.data_table, l.first_packet));
    }
    if (t.info_node() == nullptr) {
        throw InputError(name, kHeaderSizeOffset + 4, "the IOHeader has no infoNode: the streams are not named");
    }
    try {
        l.streams = parse_info_node(t.info_node()->string_view());
    } catch (const std::invalid_argument& e) {
        throw InputError(name, kHeaderSizeOffset + 4, fmt::format("the IOHeader's infoNode: {}", e.what()));
    }
    for (const StreamInfo& s : l.streams) l.ids.push_back(s.id);
    return l;
}

const StreamInfo* first_of_type(const Layout& l, std::string_view type) {
    const auto it =
        std::find_if(l.streams.begin(), l.streams.end(), [&](const StreamInfo& s) { return s.type == type; });
    return it == l.streams.end() ? nullptr : &*it;
}

/// The elements of one stream's packets, read in file order; the other streams' packets are stepped over (and
/// counted, by the cursor told to count them).
template <class Event>
class StreamFile : public RecordFile<Event> {
public:
    StreamFile(std::unique_ptr<ByteSource> source, const Layout& layout, std::optional<int> stream, bool counts)
        : walker_(std::move(source), layout.first_packet, layout.data_table, layout.compression, layout.ids),
          stream_(stream),
          counts_(counts),
          streams_(layout.streams) {}

    std::size_t read(BatchVector<Event>& out, std::size_t max) final {
        if (done_) {
            if (error_.pending()) error_.raise();
            return 0;
        }
        const std::size_t before = out.size();
        try {
            while (out.size() - before < max) {
                if (!has_elements() && !next_packet()) {
                    done_ = true;
                    break;
                }
                decode(out, before + max);
            }
        } catch (const InputError& e) {
            error_.set(e);
            done_ = true;
        }
        const std::size_t n = out.size() - before;
        if (n == 0 && error_.pending()) error_.raise();
        return n;
    }

    [[nodiscard]] std::uint64_t bytes_consumed() const final { return walker_.position(); }

    [[nodiscard]] ReaderStats stats() const final {
        ReaderStats s;
        s.records = records_;
        for (const StreamInfo& info : streams_) {
            if (!counts_) break;
            const auto it = packets_.find(info.id);
            if (it == packets_.end()) continue;
            s.words_by_type.emplace_back(
                fmt::format("{} packets (stream {}{})", info.type, info.id, stream_ == info.id ? "" : ", skipped"),
                it->second);
        }
        if (counts_) s.truncated_tail_bytes = walker_.truncated_bytes();
        add_stats(s);
        return s;
    }

protected:
    virtual void load(PacketWalker& walker) = 0;
    [[nodiscard]] virtual bool has_elements() const = 0;
    /// Appends elements of the loaded packet until `out` holds `limit` or the packet is used up. Throws InputError
    /// at an element it refuses, after appending those before it.
    virtual void decode(BatchVector<Event>& out, std::size_t limit) = 0;
    virtual void add_stats(ReaderStats&) const {}

    PacketWalker walker_;
    std::uint64_t records_ = 0;
    std::uint64_t packet_body_ = 0;  // the loaded packet's offset in the file, for messages

private:
    bool next_packet() {
        while (const std::optional<PacketHeader> h = walker_.next()) {
            if (counts_) ++packets_[h->stream];
            if (h->stream == stream_) {
                packet_body_ = h->offset + kPacketHeaderBytes;
                load(walker_);
                return true;
            }
        }
        return false;
    }

    std::optional<int> stream_;
    bool counts_;  // this cursor counts every stream's packets and reports a truncated tail (the other does not)
    std::vector<StreamInfo> streams_;
    std::map<int, std::uint64_t> packets_;
    bool done_ = false;
    DeferredError error_;
};

class EventsFile final : public StreamFile<EventCD> {
public:
    EventsFile(std::unique_ptr<ByteSource> source, const Layout& layout, std::optional<int> stream, Geometry geometry)
        : StreamFile(std::move(source), layout, stream, true),
          geometry_(geometry),
          // Without a geometry, negative coordinates (32768 and more as uint16) are still refused.
          width_(geometry.known() ? static_cast<unsigned>(geometry.width) : 32768u),
          height_(geometry.known() ? static_cast<unsigned>(geometry.height) : 32768u) {}

private:
    void load(PacketWalker& walker) override {
        const std::uint8_t* v = walker.load<EventPacketTable>(kEventsId).elements();
        count_ = v != nullptr ? raw::load_le<std::uint32_t>(v) : 0;
        data_ = v != nullptr ? v + 4 : nullptr;
        next_ = 0;
    }
    [[nodiscard]] bool has_elements() const override { return next_ < count_; }

    void decode(EventCDBuffer& out, std::size_t limit) override {
        const std::size_t k = std::min<std::size_t>(limit - out.size(), count_ - next_);
        const std::size_t old = out.size();
        out.resize(old + k);
        EventCD* dst = out.data() + old;
        if (convert(data_ + next_ * sizeof(Event), dst, k)) {
            // A refused event: the run is walked again to find it, and the events before it are kept.
            std::size_t i = 0;
            while (dst[i].x < width_ && dst[i].y < height_ && dst[i].p <= 1) ++i;
            out.resize(old + i);
            next_ += i;
            records_ += i;
            refuse(dst[i]);
        }
        next_ += k;
        records_ += k;
    }

    // Converts `n` events, with no branch per event: the checks are folded into one flag, true if any failed.
    [[nodiscard]] bool convert(const std::uint8_t* src, EventCD* dst, std::size_t n) const {
        static_assert(offsetof(EventCD, x) == 0 && offsetof(EventCD, y) == 2 && offsetof(EventCD, p) == 4 &&
                      offsetof(EventCD, t) == 8 && sizeof(EventCD) == sizeof(Event));
#if defined(__SSE2__)
        // An AEDAT event's halves swapped is an EventCD: x, y, polarity and 3 bytes of padding, then the time. The
        // padding is cleared to make p an int16; x - (width - 1), y - (height - 1) and p - 1, saturating, are not
        // zero for an event out of bounds (negative coordinates are 32768 and more).
        const __m128i keep = _mm_set_epi16(-1, -1, -1, -1, 0, 0x00FF, -1, -1);
        const __m128i most = _mm_set_epi16(-1, -1, -1, -1, -1, 1, static_cast<std::int16_t>(height_ - 1),
                                           static_cast<std::int16_t>(width_ - 1));
        __m128i over = _mm_setzero_si128();
        for (std::size_t i = 0; i < n; ++i) {
            const __m128i e = _mm_loadu_si128(reinterpret_cast<const __m128i*>(src + i * sizeof(Event)));
            const __m128i cd = _mm_and_si128(_mm_shuffle_epi32(e, _MM_SHUFFLE(1, 0, 3, 2)), keep);
            over = _mm_or_si128(over, _mm_subs_epu16(cd, most));
            _mm_storeu_si128(reinterpret_cast<__m128i*>(dst + i), cd);
        }
        return _mm_movemask_epi8(_mm_cmpeq_epi8(over, _mm_setzero_si128())) != 0xFFFF;
#else
        bool bad = false;
        for (std::size_t i = 0; i < n; ++i) {
            Event e;
            std::memcpy(&e, src + i * sizeof(Event), sizeof e);
            const auto x = static_cast<std::uint16_t>(e.x);
            const auto y = static_cast<std::uint16_t>(e.y);
            bad |= (x >= width_) | (y >= height_) | (e.polarity > 1);
            dst[i] = EventCD{x, y, static_cast<std::int16_t>(e.polarity), e.timestamp};
        }
        return bad;
#endif
    }

    [[noreturn]] void refuse(const EventCD& e) const {
        const std::string where = fmt::format("event {} (from 0) of the {} in this packet", next_, count_);
        if (e.p > 1) {
            throw InputError(name(), packet_body_, fmt::format("{} has polarity byte {}: expected 0 or 1", where, e.p));
        }
        if (geometry_.known()) {
            throw InputError(
                name(), packet_body_,
                fmt::format("{} at x={}, y={} is outside the {} sensor", where, e.x, e.y, geometry_.str()));
        }
        throw InputError(name(), packet_body_,
                         fmt::format("{} at x={}, y={}: expected coordinates from 0 to 32767", where,
                                     static_cast<std::int16_t>(e.x), static_cast<std::int16_t>(e.y)));
    }
    [[nodiscard]] const std::string& name() const {
        return walker_.name();
    }

    Geometry geometry_;
    unsigned width_;
    unsigned height_;
    const std::uint8_t* data_ = nullptr;
    std::size_t count_ = 0;
    std::size_t next_ = 0;
};

class TriggersFile final : public StreamFile<EventExtTrigger> {
public:
    TriggersFile(std::unique_ptr<ByteSource> source, const Layout& layout, int stream)
        : StreamFile(std::move(source), layout, stream, false) {}

private:
    void load(PacketWalker& walker) override {
        elements_ = walker.load<TriggerPacketTable>(kTriggersId).elements();
        count_ = elements_ != nullptr ? elements_->size() : 0;
        next_ = 0;
    }
    [[nodiscard]] bool has_elements() const override { return next_ < count_; }

    // The external input's edges become trigger edges on channel 0; every other type is counted. A pulse is one
    // timestamp without a width, and the sequencer reads patterns from pulse widths: no edges are made up for it.
    void decode(std::vector<EventExtTrigger>& out, std::size_t limit) override {
        for (; out.size() < limit && next_ < count_; ++next_) {
            const TriggerTable& t = *elements_->Get(static_cast<flatbuffers::uoffset_t>(next_));
            ++records_;
            const int type = t.type();
            if (type < 0 || static_cast<std::size_t>(type) >= kTriggerTypeNames.size()) {
                ++unknown_;
                continue;
            }
            ++by_type_[static_cast<std::size_t>(type)];
            if (type == kExternalSignalRisingEdge || type == kExternalSignalFallingEdge) {
                out.push_back({static_cast<std::int16_t>(type == kExternalSignalRisingEdge), t.timestamp(), 0});
            }
        }
    }

    void add_stats(ReaderStats& s) const override {
        for (std::size_t type = 0; type < by_type_.size(); ++type) {
            if (by_type_[type] == 0) continue;
            const bool edge = type == kExternalSignalRisingEdge || type == kExternalSignalFallingEdge;
            s.words_by_type.emplace_back(
                fmt::format("{} triggers{}", kTriggerTypeNames[type], edge ? "" : " (counted)"), by_type_[type]);
        }
        if (unknown_ > 0) s.words_by_type.emplace_back("triggers of unknown type", unknown_);
        s.unknown_words += unknown_;
    }

    const TriggerPacketTable::Elements* elements_ = nullptr;
    std::size_t count_ = 0;
    std::size_t next_ = 0;
    std::array<std::uint64_t, kTriggerTypeNames.size()> by_type_{};
    std::uint64_t unknown_ = 0;
};

std::string stream_summary(const StreamInfo& s) {
    std::string text = s.type;
    if (!s.name.empty()) text += fmt::format(" ({})", s.name);
    if (s.geometry.known()) text += fmt::format(" {}", s.geometry.str());
    return text;
}

}  // namespace

std::unique_ptr<EventReader> make_aedat4_reader(std::unique_ptr<ByteSource> source, const ReaderOptions& options) {
    std::unique_ptr<ByteSource> second = source->open_again();
    if (!second) {
        throw InputError(source->name(), std::nullopt,
                         "an AEDAT 4 recording is read from a file or from memory, not followed as it grows or from "
                         "a pipe: its events' and triggers' packets are read apart");
    }
    const Layout layout = read_layout(*source);
    RecordingInfo info;
    info.path = source->name();
    info.size_bytes = source->size();
    info.format = EventFormat::Aedat4;
    info.format_source = "version line '#!AER-DAT4.0'";
    info.data_offset = layout.first_packet;
    info.header.push_back(
        {"compression", std::string(kCompressionNames[static_cast<std::size_t>(layout.compression)])});
    info.header.push_back({"dataTablePosition", std::to_string(layout.data_table)});
    for (const StreamInfo& s : layout.streams)
        info.header.push_back({fmt::format("stream {}", s.id), stream_summary(s)});

    const StreamInfo* events = first_of_type(layout, kEventsId);
    const StreamInfo* triggers = first_of_type(layout, kTriggersId);
    if (events != nullptr) {
        if (!events->source.empty()) info.header.push_back({"source", events->source});
        info.geometry = events->geometry;
    }
    info.geometry_source =
        info.geometry.known() ? fmt::format("infoNode: stream {} sizeX, sizeY", events->id) : "unknown";
    if (options.geometry) {
        info.geometry = *options.geometry;
        info.geometry_source = "--geometry";
    }

    std::unique_ptr<RecordFile<EventExtTrigger>> trigger_file;
    if (triggers != nullptr) trigger_file = std::make_unique<TriggersFile>(std::move(second), layout, triggers->id);
    // The events' cursor always walks the whole file (whether or not there is an events stream): it counts every
    // stream's packets and finds the problems in their headers.
    auto cd = std::make_unique<EventsFile>(std::move(source), layout,
                                           events ? std::optional<int>(events->id) : std::nullopt, info.geometry);
    return std::make_unique<PairedReader>(std::move(info), std::move(cd), std::move(trigger_file));
}

}  // namespace ergbd::detail
