// Writing CSV: "x,y,p,t" per CD event after OpenEB's "%geometry:W,H" line; "p,id,t" per trigger edge in
// "<name>_trigger.csv" beside it.

#include <stdexcept>

#include <fmt/format.h>

#include "ergbd/io/reader.hpp"
#include "output_file.hpp"
#include "writer_impl.hpp"

namespace ergbd::detail {
namespace {

class CsvWriter final : public EventWriter {
public:
    CsvWriter(const std::filesystem::path& path, Geometry geometry)
        : cd_(path), triggers_(trigger_sibling_path(path)), geometry_(geometry) {
        if (geometry.known()) cd_.write(fmt::format("%geometry:{},{}\n", geometry.width, geometry.height));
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
        fmt::memory_buffer text;
        for (const EventCD& e : cd) {
            fmt::format_to(std::back_inserter(text), "{},{},{},{}\n", e.x, e.y, e.p, e.t);
            if (text.size() >= OutputFile::kFlushBytes) flush(cd_, text);
        }
        flush(cd_, text);
        for (const EventExtTrigger& e : triggers)
            fmt::format_to(std::back_inserter(text), "{},{},{}\n", e.p, e.id, e.t);
        flush(triggers_, text);
    }
    void close() override {
        cd_.close();
        triggers_.close();
    }
    [[nodiscard]] std::vector<std::filesystem::path> paths() const override { return {cd_.path(), triggers_.path()}; }

private:
    static constexpr std::int64_t kMaxTime = std::int64_t{1} << 62;  // as the CSV reader

    static void flush(OutputFile& file, fmt::memory_buffer& text) {
        file.write(std::string_view(text.data(), text.size()));
        text.clear();
    }

    OutputFile cd_;
    OutputFile triggers_;
    Geometry geometry_;
};

}  // namespace

std::unique_ptr<EventWriter> make_csv_writer(const std::filesystem::path& path, const WriterOptions& options) {
    return std::make_unique<CsvWriter>(path, options.geometry);
}

}  // namespace ergbd::detail
