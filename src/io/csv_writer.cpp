// Writing CSV: "x,y,p,t" per CD event after OpenEB's "%geometry:W,H" line; "p,id,t" per trigger edge in
// "<name>_trigger.csv" beside it, created when the first edge comes.

#include <algorithm>
#include <array>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <vector>

#include <fmt/format.h>

#include "ergbd/io/reader.hpp"
#include "output_file.hpp"
#include "writer_impl.hpp"

namespace ergbd::detail {
namespace {

// Rows formatted by hand into a scratch buffer, a chunk of events at a time, and written in one piece: no locale,
// no format string, no per-row allocation (about 8 times faster than fmt per event, 50+ Mev/s with the decoding).
// "0000" .. "9999", and room for a 4-byte read past the last.
struct FourDigits {
    std::array<char, 4 * 10000 + 4> digits{};
    constexpr FourDigits() {
        for (int v = 0; v < 10000; ++v) {
            for (int k = 0, x = v; k < 4; ++k, x /= 10) {
                digits[static_cast<std::size_t>(4 * v + 3 - k)] = static_cast<char>('0' + x % 10);
            }
        }
    }
};
constexpr FourDigits kFour{};

class CsvText {
public:
    static constexpr std::size_t kRowBytes = 3 * 20 + 6 + 8;  // x, y, p, t (20 with its sign), slack for put()
    static constexpr std::size_t kChunk = 16384;              // rows per piece

    char* begin() { return scratch_.data(); }

    // Appends v at p, returns the end; may write up to 3 bytes beyond it (the scratch buffer has room). Four digits
    // at a time from a table of 0000 to 9999: pixel coordinates are one look-up, timestamps two or three.
    static char* put(char* p, std::uint64_t v) {
        if (v < 10000) {
            const auto n = static_cast<std::size_t>(v < 10 ? 1 : v < 100 ? 2 : v < 1000 ? 3 : 4);
            std::memcpy(p, kFour.digits.data() + 4 * v + 4 - n, 4);
            return p + n;
        }
        p = put(p, v / 10000);
        std::memcpy(p, kFour.digits.data() + 4 * (v % 10000), 4);
        return p + 4;
    }
    static char* put_signed(char* p, std::int64_t v) {
        if (v < 0) {
            *p++ = '-';
            return put(p, static_cast<std::uint64_t>(-(v + 1)) + 1);
        }
        return put(p, static_cast<std::uint64_t>(v));
    }

private:
    std::vector<char> scratch_ = std::vector<char>(kChunk * kRowBytes);
};

class CsvWriter final : public EventWriter {
public:
    CsvWriter(const std::filesystem::path& path, const WriterOptions& options)
        : cd_(path), trigger_path_(trigger_output_path(path, options)), geometry_(options.geometry) {
        if (geometry_.known()) cd_.write(fmt::format("%geometry:{},{}\n", geometry_.width, geometry_.height));
    }

    void write(std::span<const EventCD> cd, std::span<const EventExtTrigger> triggers) override {
        // What the CSV reader refuses is refused here, before anything is written.
        check_inside(cd, geometry_, "CSV");
        for (const EventCD& e : cd) {
            if ((e.p != 0 && e.p != 1) || e.t < -kMaxTime || e.t > kMaxTime) {
                throw std::invalid_argument(
                    fmt::format("CSV: CD event (x={}, y={}, p={}, t={}): expected p 0 or 1 and |t| <= 2^62 us", e.x,
                                e.y, e.p, e.t));
            }
        }
        for (const EventExtTrigger& e : triggers) {
            if ((e.p != 0 && e.p != 1) || e.id < 0 || e.t < -kMaxTime || e.t > kMaxTime) {
                throw std::invalid_argument(fmt::format(
                    "CSV: trigger (p={}, id={}, t={}): expected p 0 or 1, id >= 0 and |t| <= 2^62 us", e.p, e.id, e.t));
            }
        }
        for (std::size_t i = 0; i < cd.size(); i += CsvText::kChunk) {
            char* const start = text_.begin();
            char* p = start;
            for (const EventCD& e : cd.subspan(i, std::min(CsvText::kChunk, cd.size() - i))) {
                p = CsvText::put(p, e.x);
                *p++ = ',';
                p = CsvText::put(p, e.y);
                *p++ = ',';
                *p++ = static_cast<char>('0' + e.p);  // 0 or 1, checked above
                *p++ = ',';
                p = CsvText::put_signed(p, e.t);
                *p++ = '\n';
            }
            cd_.write(std::string_view(start, static_cast<std::size_t>(p - start)));
        }
        if (triggers.empty()) return;
        if (trigger_path_.empty()) {
            not_written_ += triggers.size();
            return;
        }
        if (!triggers_) triggers_.emplace(trigger_path_);
        for (const EventExtTrigger& e : triggers) {
            char* const start = text_.begin();
            char* p = start;
            *p++ = static_cast<char>('0' + e.p);
            *p++ = ',';
            p = CsvText::put(p, static_cast<std::uint64_t>(e.id));
            *p++ = ',';
            p = CsvText::put_signed(p, e.t);
            *p++ = '\n';
            triggers_->write(std::string_view(start, static_cast<std::size_t>(p - start)));
        }
    }
    void close() override {
        cd_.close();
        if (triggers_) triggers_->close();
    }
    [[nodiscard]] std::vector<std::filesystem::path> paths() const override {
        if (!triggers_) return {cd_.path()};
        return {cd_.path(), triggers_->path()};
    }
    [[nodiscard]] std::uint64_t triggers_not_written() const override { return not_written_; }

private:
    static constexpr std::int64_t kMaxTime = std::int64_t{1} << 62;  // as the CSV reader

    OutputFile cd_;
    CsvText text_;
    std::filesystem::path trigger_path_;
    std::optional<OutputFile> triggers_;
    Geometry geometry_;
    std::uint64_t not_written_ = 0;
};

}  // namespace

std::unique_ptr<EventWriter> make_csv_writer(const std::filesystem::path& path, const WriterOptions& options) {
    return std::make_unique<CsvWriter>(path, options);
}

}  // namespace ergbd::detail
