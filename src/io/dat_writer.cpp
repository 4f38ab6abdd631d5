// Writing DAT files: "<name>.dat" (or "<name>_cd.dat") for CD events, "<name>_trigger.dat" beside it.

#include <optional>
#include <stdexcept>

#include <fmt/format.h>

#include "ergbd/io/dat.hpp"
#include "ergbd/io/reader.hpp"
#include "output_file.hpp"
#include "raw/encoding.hpp"
#include "writer_impl.hpp"

namespace ergbd::detail {
namespace {

/// One DAT file: header, then 8-byte records with 32-bit timestamps.
class DatFile {
public:
    DatFile(const std::filesystem::path& path, dat::RecordType type, Geometry geometry, const std::string& date)
        : file_(path) {
        std::string h = fmt::format("% Data file containing {} events.\n% Version 2\n% Date {}\n",
                                    type == dat::kEventExtTrigger ? "EventExtTrigger" : "EventCD", header_date(date));
        if (geometry.known()) h += fmt::format("% Width {}\n% Height {}\n", geometry.width, geometry.height);
        h += "% end\n";
        h.push_back(static_cast<char>(type));
        h.push_back(static_cast<char>(dat::kRecordBytes));
        file_.write(h);
    }

    void put(timestamp_us t, std::uint32_t word) {
        // The reader unwraps 32-bit time to the value nearest the previous one, so the first time must fit in 32
        // bits and no step, forward or back, may reach half the range.
        const bool first = last_t_ < 0;
        if (t < 0 || (first && t >= dat::kTimeWrap) ||
            (!first && (t - last_t_ >= dat::kTimeWrap / 2 || last_t_ - t >= dat::kTimeWrap / 2))) {
            throw std::invalid_argument(fmt::format(
                "DAT cannot carry time {} us after {} us: its 32-bit timestamps need a first time below 2^32 us and "
                "steps below 2^31 us",
                t, last_t_));
        }
        last_t_ = t;
        raw::append_word(file_.buffer(), static_cast<std::uint32_t>(t & 0xFFFFFFFF));
        raw::append_word(file_.buffer(), word);
        file_.flush_if_full();
    }
    void close() { file_.close(); }
    [[nodiscard]] const std::filesystem::path& path() const { return file_.path(); }

private:
    OutputFile file_;
    timestamp_us last_t_ = -1;
};

class DatWriter final : public EventWriter {
public:
    DatWriter(const std::filesystem::path& path, const WriterOptions& options)
        : cd_(path, dat::kEventCd, options.geometry, options.date),
          trigger_path_(trigger_output_path(path, options)),
          date_(options.date),
          geometry_(options.geometry) {}

    void write(std::span<const EventCD> cd, std::span<const EventExtTrigger> triggers) override {
        check_inside(cd, geometry_, "DAT");
        for (const EventCD& e : cd) {
            if (e.x > dat::kCoordMask || e.y > dat::kCoordMask || (e.p != 0 && e.p != 1)) {
                throw std::invalid_argument(
                    fmt::format("DAT cannot carry CD event (x={}, y={}, p={}): expected x and y below 16384, p 0 or 1",
                                e.x, e.y, e.p));
            }
            cd_.put(e.t, std::uint32_t{e.x} | (std::uint32_t{e.y} << dat::kYShift) |
                             (static_cast<std::uint32_t>(e.p) << dat::kPolarityShift));
        }
        if (triggers.empty()) return;
        if (trigger_path_.empty()) {
            not_written_ += triggers.size();
            return;
        }
        if (!triggers_) triggers_.emplace(trigger_path_, dat::kEventExtTrigger, Geometry{}, date_);
        for (const EventExtTrigger& e : triggers) {
            if ((e.p != 0 && e.p != 1) || e.id < 0 || e.id > static_cast<int>(dat::kTriggerIdMask)) {
                throw std::invalid_argument(
                    fmt::format("DAT cannot carry trigger (p={}, id={}): expected p 0 or 1, id 0-63", e.p, e.id));
            }
            triggers_->put(
                e.t, static_cast<std::uint32_t>(e.p) | (static_cast<std::uint32_t>(e.id) << dat::kTriggerIdShift));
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
    DatFile cd_;
    std::filesystem::path trigger_path_;
    std::string date_;
    std::optional<DatFile> triggers_;
    Geometry geometry_;
    std::uint64_t not_written_ = 0;
};

}  // namespace

std::unique_ptr<EventWriter> make_dat_writer(const std::filesystem::path& path, const WriterOptions& options) {
    return std::make_unique<DatWriter>(path, options);
}

}  // namespace ergbd::detail
