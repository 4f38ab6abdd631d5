// Writing CSV: "x,y,p,t" per CD event after OpenEB's "%geometry:W,H" line; "p,id,t" per trigger edge in
// "<name>_trigger.csv" beside it, created when the first edge comes.

#include <algorithm>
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
class CsvText {
public:
    static constexpr std::size_t kRowBytes = 3 * 20 + 6 + 4;  // x, y (5 digits), p (2), t (20 with its sign)
    static constexpr std::size_t kChunk = 16384;              // rows per piece

    char* begin() { return scratch_.data(); }

    // Appends v at p, returns the end: its digits counted first, then filled in from the last, two at a time.
    static char* put(char* p, std::uint64_t v) {
        static constexpr char kPairs[] =
            "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
            "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
            "8081828384858687888990919293949596979899";
        int digits = 1;
        for (std::uint64_t bound = 10; digits < 20 && v >= bound; bound *= 10) ++digits;
        char* q = p + digits;
        char* const end = q;
        while (v >= 100) {
            const auto pair = static_cast<std::size_t>(v % 100) * 2;
            v /= 100;
            *--q = kPairs[pair + 1];
            *--q = kPairs[pair];
        }
        if (v >= 10) {
            *--q = kPairs[v * 2 + 1];
            *--q = kPairs[v * 2];
        } else {
            *--q = static_cast<char>('0' + v);
        }
        return end;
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
