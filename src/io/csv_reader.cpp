// Reading CSV recordings: "x,y,p,t" per CD event, "p,id,t" per trigger edge in the file beside.

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <optional>
#include <string>

#include <fmt/format.h>

#include "paired_reader.hpp"

namespace ergbd::detail {
namespace {

/// Splits a source into lines, across chunk boundaries, keeping each line's byte offset and number.
class LineSplitter {
public:
    explicit LineSplitter(std::unique_ptr<ByteSource> source) : source_(std::move(source)) { source_->seek(0); }

    /// The next line without its '\n' (and '\r'), or false at the end.
    bool next(std::string_view& line) {
        while (true) {
            const auto newline = std::find(chunk_.begin(), chunk_.end(), std::uint8_t{'\n'});
            if (newline != chunk_.end()) {
                const auto n = static_cast<std::size_t>(newline - chunk_.begin());
                const std::size_t carried = carry_.size();  // the start of the line, from the previous chunk
                if (carried == 0) {
                    line = std::string_view(reinterpret_cast<const char*>(chunk_.data()), n);
                } else {
                    carry_.append(reinterpret_cast<const char*>(chunk_.data()), n);
                    line_buffer_.swap(carry_);
                    carry_.clear();
                    line = line_buffer_;
                }
                chunk_ = chunk_.subspan(n + 1);
                return finish(line, carried + n + 1);
            }
            if (carry_.size() + chunk_.size() > kMaxLineBytes) {
                throw InputError(source_->name(), next_offset_,
                                 fmt::format("line {} is longer than {} bytes: not a CSV event file", line_number_ + 1,
                                             kMaxLineBytes));
            }
            carry_.append(reinterpret_cast<const char*>(chunk_.data()), chunk_.size());
            chunk_ = source_->next(kChunkBytes);
            if (chunk_.empty()) {
                if (carry_.empty()) return false;
                line_buffer_.swap(carry_);
                carry_.clear();
                line = line_buffer_;
                return finish(line, line.size());
            }
        }
    }

    [[nodiscard]] std::uint64_t line_offset() const { return line_offset_; }
    [[nodiscard]] std::uint64_t line_number() const { return line_number_; }
    [[nodiscard]] std::uint64_t bytes_consumed() const { return next_offset_; }
    [[nodiscard]] const std::string& name() const { return source_->name(); }

private:
    static constexpr std::size_t kMaxLineBytes = 4096;

    bool finish(std::string_view& line, std::size_t consumed) {
        line_offset_ = next_offset_;
        next_offset_ += consumed;
        ++line_number_;
        if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
        return true;
    }

    std::unique_ptr<ByteSource> source_;
    std::span<const std::uint8_t> chunk_;
    std::string carry_;
    std::string line_buffer_;
    std::uint64_t line_offset_ = 0;
    std::uint64_t next_offset_ = 0;
    std::uint64_t line_number_ = 0;
};

/// Parses exactly N comma-separated integers; false if the line is anything else.
template <std::size_t N>
bool parse_fields(std::string_view line, std::array<std::int64_t, N>& out) {
    const char* p = line.data();
    const char* const end = p + line.size();
    for (std::size_t i = 0; i < N; ++i) {
        while (p < end && *p == ' ') ++p;
        const auto [next, ec] = std::from_chars(p, end, out[i]);
        if (ec != std::errc{}) return false;
        p = next;
        while (p < end && *p == ' ') ++p;
        if (i + 1 < N) {
            if (p == end || *p != ',') return false;
            ++p;
        }
    }
    return p == end;
}

// Times beyond this (146,000 years) are refused, so that differences of times cannot overflow downstream.
constexpr std::int64_t kMaxTime = std::int64_t{1} << 62;

bool is_comment_or_blank(std::string_view line) {
    return line.empty() || line.front() == '%' || line.front() == '#';
}

bool starts_like_number(std::string_view line) {
    return !line.empty() && (std::isdigit(static_cast<unsigned char>(line.front())) || line.front() == '-');
}

template <class Event>
class CsvRecordFile final : public RecordFile<Event> {
public:
    CsvRecordFile(std::unique_ptr<ByteSource> source, Geometry geometry)
        : lines_(std::move(source)), geometry_(geometry) {}

    std::size_t read(BatchVector<Event>& out, std::size_t max) override {
        if (done_) {
            if (error_.pending()) error_.raise();
            return 0;
        }
        std::size_t n = 0;
        std::string_view line;
        while (n < max) {
            try {
                if (!lines_.next(line)) {
                    done_ = true;
                    break;
                }
            } catch (const InputError& e) {
                error_.set(e);
                done_ = true;
                break;
            }
            if (is_comment_or_blank(line)) continue;
            if (!seen_data_ && !starts_like_number(line)) {  // a column header such as "x,y,p,t"
                seen_data_ = true;
                continue;
            }
            seen_data_ = true;
            if (!parse(line, out)) {
                done_ = true;
                break;
            }
            ++n;
            ++records_;
        }
        if (n == 0 && error_.pending()) error_.raise();
        return n;
    }

    [[nodiscard]] std::uint64_t bytes_consumed() const override { return lines_.bytes_consumed(); }
    [[nodiscard]] ReaderStats stats() const override {
        ReaderStats s;
        s.records = records_;
        return s;
    }

private:
    bool parse(std::string_view line, EventCDBuffer& out) {
        std::array<std::int64_t, 4> f{};
        if (!parse_fields(line, f)) return fail(line, "expected four integers x,y,p,t");
        const auto [x, y, p, t] = f;
        if (x < 0 || y < 0 || x > 65535 || y > 65535 || (geometry_.known() && !geometry_.contains(int(x), int(y)))) {
            return fail(line, geometry_.known() ? fmt::format("x,y outside the {} sensor", geometry_.str())
                                                : "x,y outside 0-65535");
        }
        if (p != 0 && p != 1) return fail(line, "expected polarity 0 or 1");
        if (t < -kMaxTime || t > kMaxTime) return fail(line, "expected a time within +-2^62 us");
        out.push_back(
            EventCD{static_cast<std::uint16_t>(x), static_cast<std::uint16_t>(y), static_cast<std::int16_t>(p), t});
        return true;
    }
    bool parse(std::string_view line, std::vector<EventExtTrigger>& out) {
        std::array<std::int64_t, 3> f{};
        if (!parse_fields(line, f)) return fail(line, "expected three integers p,id,t");
        const auto [p, id, t] = f;
        if (p != 0 && p != 1) return fail(line, "expected polarity 0 or 1");
        if (id < 0 || id > 32767) return fail(line, "expected a channel id from 0 to 32767");
        if (t < -kMaxTime || t > kMaxTime) return fail(line, "expected a time within +-2^62 us");
        out.push_back(EventExtTrigger{static_cast<std::int16_t>(p), t, static_cast<std::int16_t>(id)});
        return true;
    }
    bool fail(std::string_view line, std::string_view expected) {
        const std::string shown = line.size() > 60 ? std::string(line.substr(0, 60)) + "..." : std::string(line);
        error_.set(InputError(lines_.name(), lines_.line_offset(),
                              fmt::format("line {} '{}': {}", lines_.line_number(), shown, expected)));
        return false;
    }

    LineSplitter lines_;
    Geometry geometry_;
    bool seen_data_ = false;
    bool done_ = false;
    std::uint64_t records_ = 0;
    DeferredError error_;
};

struct CsvLayout {
    Geometry geometry;             ///< from OpenEB's "%geometry:W,H" first line
    std::optional<bool> triggers;  ///< the first event line has three fields (p,id,t), not four; unset if none
};

CsvLayout csv_layout(ByteSource& source) {
    CsvLayout layout;
    const std::vector<std::uint8_t> prefix = read_prefix(source, 4096);
    std::string_view text(reinterpret_cast<const char*>(prefix.data()), prefix.size());
    for (bool first = true; !text.empty(); first = false) {
        const std::size_t end = std::min(text.find('\n'), text.size());
        std::string_view line = text.substr(0, end);
        text.remove_prefix(std::min(end + 1, text.size()));
        if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
        constexpr std::string_view kKey = "%geometry:";
        if (first && line.starts_with(kKey)) {
            std::array<std::int64_t, 2> wh{};
            const std::string_view value = line.substr(kKey.size());
            if (!parse_fields(value, wh) || wh[0] <= 0 || wh[1] <= 0 || wh[0] > 65535 || wh[1] > 65535) {
                throw InputError(source.name(), 0, fmt::format("'{}': expected %geometry:WIDTH,HEIGHT", line));
            }
            layout.geometry = {static_cast<int>(wh[0]), static_cast<int>(wh[1])};
            continue;
        }
        if (is_comment_or_blank(line) || !starts_like_number(line)) continue;
        layout.triggers = std::count(line.begin(), line.end(), ',') == 2;
        break;
    }
    return layout;
}

}  // namespace

std::unique_ptr<EventReader> make_csv_reader(std::unique_ptr<ByteSource> source,
                                             std::unique_ptr<ByteSource> trigger_source, bool named_as_triggers,
                                             const ReaderOptions& options) {
    RecordingInfo info;
    info.path = source->name();
    info.size_bytes = source->size();
    info.format = EventFormat::Csv;
    info.format_source = "CSV lines";
    const CsvLayout layout = csv_layout(*source);
    info.geometry = layout.geometry;
    info.geometry_source = info.geometry.known() ? "'%geometry:' line" : "unknown";
    if (options.geometry) {
        info.geometry = *options.geometry;
        info.geometry_source = "--geometry";
    }
    if (layout.triggers.value_or(named_as_triggers)) {
        auto triggers = std::make_unique<CsvRecordFile<EventExtTrigger>>(std::move(source), Geometry{});
        return std::make_unique<PairedReader>(std::move(info), nullptr, std::move(triggers));
    }
    auto cd = std::make_unique<CsvRecordFile<EventCD>>(std::move(source), info.geometry);
    std::unique_ptr<RecordFile<EventExtTrigger>> triggers;
    if (trigger_source) {
        info.trigger_path = trigger_source->name();
        triggers = std::make_unique<CsvRecordFile<EventExtTrigger>>(std::move(trigger_source), Geometry{});
    }
    return std::make_unique<PairedReader>(std::move(info), std::move(cd), std::move(triggers));
}

}  // namespace ergbd::detail
