// Reading DAT files: one RecordFile per file, paired by PairedReader.

#include <fmt/format.h>

#include "ergbd/io/dat.hpp"
#include "ergbd/io/raw/decoder.hpp"
#include "paired_reader.hpp"
#include "percent_header.hpp"

namespace ergbd::detail {
namespace {

struct DatHeader {
    PercentHeader text;
    dat::RecordType type = dat::kEvent2d;
    std::uint64_t data_offset = 0;
    Geometry geometry;
};

std::optional<int> header_int(const PercentHeader& h, std::string_view key) {
    const std::string* v = h.find(key);
    return v != nullptr ? parse_int(*v) : std::nullopt;
}

DatHeader parse_dat_header(std::span<const std::uint8_t> prefix, const std::string& name, bool headerless_ok) {
    DatHeader h;
    h.text = parse_percent_header(prefix);
    if (h.text.fields.empty() && !h.text.ended_by_marker) {
        if (prefix.empty()) throw InputError(name, 0, "empty file: expected a DAT header ('% Version 2' ...)");
        if (!headerless_ok) {
            throw InputError(name, 0,
                             "no DAT header: expected text lines starting with '% ' (pass --input-format dat for a "
                             "headerless file of 8-byte CD records)");
        }
        return h;  // the oldest files: CD records from byte 0
    }
    if (!h.text.complete) {
        throw InputError(name, h.text.data_offset, "the file ends inside the header: expected a line ending '\\n'");
    }
    const std::uint64_t at = h.text.data_offset;
    if (prefix.size() < at + 2) {
        throw InputError(name, at, "the file ends after the header: expected the event type and size bytes");
    }
    const std::uint8_t type = prefix[at];
    const std::uint8_t size = prefix[at + 1];
    if (type != dat::kEvent2d && type != dat::kEventCd && type != dat::kEventExtTrigger) {
        throw InputError(name, at,
                         fmt::format("event type byte is {}: expected 0 (Event2D), 12 (EventCD) or 14 "
                                     "(EventExtTrigger)",
                                     type));
    }
    if (size != dat::kRecordBytes) {
        throw InputError(name, at + 1, fmt::format("event size byte is {}: expected 8", size));
    }
    h.type = static_cast<dat::RecordType>(type);
    h.data_offset = at + 2;
    const auto width = header_int(h.text, "Width");
    const auto height = header_int(h.text, "Height");
    if (width && height) {
        if (*width <= 0 || *height <= 0 || *width > 16384 || *height > 16384) {
            throw InputError(
                name, std::nullopt,
                fmt::format("header says Width {} and Height {}: expected sizes from 1 to 16384", *width, *height));
        }
        h.geometry = {*width, *height};
    }
    return h;
}

/// Reads one DAT file's records, unwrapping the 32-bit timestamps.
template <class Event>
class DatRecordFile final : public RecordFile<Event> {
public:
    DatRecordFile(std::unique_ptr<ByteSource> source, std::uint64_t data_offset, Geometry geometry)
        : source_(std::move(source)), data_offset_(data_offset), geometry_(geometry) {
        source_->seek(data_offset);
    }

    std::size_t read(BatchVector<Event>& out, std::size_t max) override {
        if (done_) {
            if (error_.pending()) error_.raise();
            return 0;
        }
        std::size_t n = 0;
        while (n < max && !done_) {
            if (chunk_.empty()) {
                chunk_ = source_->next(kChunkBytes);
                if (chunk_.empty()) {
                    done_ = true;
                    break;
                }
            }
            if (chunk_.size() < dat::kRecordBytes) {  // chunks hold whole records: this is the end of the file
                truncated_ = chunk_.size();
                fail(fmt::format("the file is truncated: it ends with {} byte(s) of an 8-byte record", chunk_.size()));
                break;
            }
            const std::uint8_t* p = chunk_.data();
            const auto t_raw = raw::load_le<std::uint32_t>(p);
            const auto word = raw::load_le<std::uint32_t>(p + 4);
            const timestamp_us t = unwrap(t_raw);
            if (!decode(word, t, out)) break;
            last_t_ = t;
            chunk_ = chunk_.subspan(dat::kRecordBytes);
            ++records_;
            ++n;
        }
        if (n == 0 && error_.pending()) error_.raise();
        return n;
    }

    [[nodiscard]] std::uint64_t bytes_consumed() const override { return data_offset_ + records_ * dat::kRecordBytes; }
    [[nodiscard]] ReaderStats stats() const override {
        ReaderStats s;
        s.records = records_;
        s.time_wraps = static_cast<std::uint64_t>(wraps_);
        s.truncated_tail_bytes = truncated_;
        return s;
    }

private:
    bool decode(std::uint32_t word, timestamp_us t, EventCDBuffer& out) {
        const unsigned x = word & dat::kCoordMask;
        const unsigned y = (word >> dat::kYShift) & dat::kCoordMask;
        const unsigned p = word >> dat::kPolarityShift;
        if (p > 1) return fail(fmt::format("CD record with polarity field {}: expected 0 or 1", p));
        if (geometry_.known() && !geometry_.contains(static_cast<int>(x), static_cast<int>(y))) {
            return fail(
                fmt::format("event at x={}, y={} is outside the {} sensor the header states", x, y, geometry_.str()));
        }
        out.push_back(
            EventCD{static_cast<std::uint16_t>(x), static_cast<std::uint16_t>(y), static_cast<std::int16_t>(p), t});
        return true;
    }
    bool decode(std::uint32_t word, timestamp_us t, std::vector<EventExtTrigger>& out) {
        const unsigned p = word & dat::kTriggerPolarityMask;
        if (p > 1) return fail(fmt::format("trigger record with polarity field {}: expected 0 or 1", p));
        out.push_back(EventExtTrigger{static_cast<std::int16_t>(p), t,
                                      static_cast<std::int16_t>((word >> dat::kTriggerIdShift) & dat::kTriggerIdMask)});
        return true;
    }
    // The 32-bit time as the full time nearest the previous event's: forward across a wrap, or a few microseconds
    // back across one, both come out right as long as steps stay below 2^31 us (the writer guarantees it).
    timestamp_us unwrap(std::uint32_t t_raw) {
        if (last_t_ < 0) return t_raw;
        const timestamp_us epoch = last_t_ & ~(dat::kTimeWrap - 1);
        timestamp_us t = epoch + t_raw;
        if (t - last_t_ > dat::kTimeWrap / 2 && epoch > 0) t -= dat::kTimeWrap;
        if (last_t_ - t > dat::kTimeWrap / 2) t += dat::kTimeWrap;
        if ((t >> 32) > (last_t_ >> 32)) ++wraps_;
        return t;
    }
    bool fail(std::string message) {
        error_.set(InputError(source_->name(), bytes_consumed(), std::move(message)));
        done_ = true;
        return false;
    }

    std::unique_ptr<ByteSource> source_;
    std::uint64_t data_offset_;
    Geometry geometry_;
    std::span<const std::uint8_t> chunk_;
    std::uint64_t records_ = 0;
    timestamp_us last_t_ = -1;
    std::int64_t wraps_ = 0;
    std::uint64_t truncated_ = 0;
    bool done_ = false;
    DeferredError error_;
};

}  // namespace

std::unique_ptr<EventReader> make_dat_reader(std::unique_ptr<ByteSource> source,
                                             std::unique_ptr<ByteSource> trigger_source,
                                             std::span<const std::uint8_t> prefix, const ReaderOptions& options) {
    RecordingInfo info;
    info.path = source->name();
    info.size_bytes = source->size();
    info.format = EventFormat::Dat;
    info.format_source = "DAT header";
    const DatHeader h = parse_dat_header(prefix, info.path, options.format == EventFormat::Dat);
    info.header = h.text.fields;
    info.data_offset = h.data_offset;
    info.geometry = h.geometry;
    info.geometry_source = h.geometry.known() ? "'% Width' and '% Height'" : "unknown";
    if (options.geometry) {
        info.geometry = *options.geometry;
        info.geometry_source = "--geometry";
    }

    if (h.type == dat::kEventExtTrigger) {
        auto triggers = std::make_unique<DatRecordFile<EventExtTrigger>>(std::move(source), h.data_offset, Geometry{});
        return std::make_unique<PairedReader>(std::move(info), nullptr, std::move(triggers));
    }
    auto cd = std::make_unique<DatRecordFile<EventCD>>(std::move(source), h.data_offset, info.geometry);
    std::unique_ptr<RecordFile<EventExtTrigger>> triggers;
    if (trigger_source) {
        info.trigger_path = trigger_source->name();
        const std::vector<std::uint8_t> trigger_prefix = read_prefix(*trigger_source, std::size_t{1} << 16);
        const DatHeader th = parse_dat_header(trigger_prefix, info.trigger_path, false);
        if (th.type != dat::kEventExtTrigger) {
            throw InputError(info.trigger_path, th.data_offset - 2,
                             fmt::format("event type byte is {}: a trigger file must hold type 14 (EventExtTrigger)",
                                         static_cast<int>(th.type)));
        }
        triggers =
            std::make_unique<DatRecordFile<EventExtTrigger>>(std::move(trigger_source), th.data_offset, Geometry{});
    }
    return std::make_unique<PairedReader>(std::move(info), std::move(cd), std::move(triggers));
}

}  // namespace ergbd::detail
