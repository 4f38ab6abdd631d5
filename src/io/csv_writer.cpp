// Writing CSV: "x,y,p,t" per CD event after OpenEB's "%geometry:W,H" line; "p,id,t" per trigger edge in
// "<name>_trigger.csv" beside it.

#include <fmt/format.h>

#include "ergbd/io/reader.hpp"
#include "output_file.hpp"
#include "writer_impl.hpp"

namespace ergbd::detail {
namespace {

class CsvWriter final : public EventWriter {
public:
    CsvWriter(const std::filesystem::path& path, Geometry geometry) : cd_(path), triggers_(trigger_sibling_path(path)) {
        if (geometry.known()) cd_.write(fmt::format("%geometry:{},{}\n", geometry.width, geometry.height));
    }
    ~CsvWriter() override {
        try {
            close();
        } catch (...) {  // a destructor must not throw; call close() to see the error
        }
    }

    void write(std::span<const EventCD> cd, std::span<const EventExtTrigger> triggers) override {
        for (const EventCD& e : cd) {
            fmt::format_to(std::back_inserter(cd_text_), "{},{},{},{}\n", e.x, e.y, e.p, e.t);
            if (cd_text_.size() >= kFlushBytes) flush(cd_, cd_text_);
        }
        for (const EventExtTrigger& e : triggers) {
            fmt::format_to(std::back_inserter(trigger_text_), "{},{},{}\n", e.p, e.id, e.t);
        }
        flush(triggers_, trigger_text_);
    }
    void close() override {
        flush(cd_, cd_text_);
        cd_.close();
        triggers_.close();
    }
    [[nodiscard]] std::vector<std::filesystem::path> paths() const override { return {cd_.path(), triggers_.path()}; }

private:
    static void flush(OutputFile& file, std::string& text) {
        file.write(text);
        text.clear();
    }

    OutputFile cd_;
    OutputFile triggers_;
    std::string cd_text_;
    std::string trigger_text_;
};

}  // namespace

std::unique_ptr<EventWriter> make_csv_writer(const std::filesystem::path& path, const WriterOptions& options) {
    return std::make_unique<CsvWriter>(path, options.geometry);
}

}  // namespace ergbd::detail
