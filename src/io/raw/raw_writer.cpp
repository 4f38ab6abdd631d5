// Writing Prophesee RAW files: an OpenEB-compatible header, then the encoder's words.

#include "../output_file.hpp"
#include "../writer_impl.hpp"
#include "ergbd/io/raw/evt2.hpp"
#include "ergbd/io/raw/evt3.hpp"
#include "header.hpp"

namespace ergbd::detail {
namespace {

template <class Encoder>
class RawWriter final : public EventWriter {
public:
    RawWriter(const std::filesystem::path& path, EventFormat format, const WriterOptions& options)
        : file_(path), format_(format), geometry_(options.geometry) {
        file_.write(raw::make_raw_header(format, options.geometry, options.date));
    }

    void write(std::span<const EventCD> cd, std::span<const EventExtTrigger> triggers) override {
        check_inside(cd, geometry_, format_description(format_));
        encoder_.encode(cd, triggers, file_.buffer());
        file_.flush_if_full();
    }
    void close() override { file_.close(); }
    [[nodiscard]] std::vector<std::filesystem::path> paths() const override { return {file_.path()}; }

private:
    OutputFile file_;
    EventFormat format_;
    Geometry geometry_;
    Encoder encoder_;
};

}  // namespace

std::unique_ptr<EventWriter> make_raw_writer(const std::filesystem::path& path, EventFormat format,
                                             const WriterOptions& options) {
    if (format == EventFormat::Evt2) {
        return std::make_unique<RawWriter<raw::evt2::Encoder>>(path, format, options);
    }
    return std::make_unique<RawWriter<raw::evt3::Encoder>>(path, EventFormat::Evt3, options);
}

}  // namespace ergbd::detail
