#include "ergbd/io/reader.hpp"

#include <cctype>

#include <fmt/format.h>

#include "ergbd/io/errors.hpp"
#include "percent_header.hpp"
#include "reader_impl.hpp"

namespace ergbd {

InputError::InputError(std::string file, std::optional<std::uint64_t> byte_offset, std::string problem)
    : std::runtime_error(byte_offset ? fmt::format("{}: byte {}: {}", file, *byte_offset, problem)
                                     : fmt::format("{}: {}", file, problem)),
      file_(std::move(file)),
      byte_offset_(byte_offset),
      problem_(std::move(problem)) {}

std::string Geometry::str() const {
    return known() ? fmt::format("{}x{}", width, height) : "unknown";
}

Geometry parse_geometry(const std::string& text) {
    const std::size_t sep = text.find_first_of("x,X");
    auto parse = [&](std::string_view s) {
        const std::optional<int> v = parse_int(s);
        if (!v || *v <= 0 || *v > 65535) {
            throw std::invalid_argument(
                fmt::format("'{}' is not a geometry: expected WIDTHxHEIGHT such as 640x480", text));
        }
        return *v;
    };
    if (sep == std::string::npos) {
        throw std::invalid_argument(fmt::format("'{}' is not a geometry: expected WIDTHxHEIGHT such as 640x480", text));
    }
    const std::string_view s(text);
    return {parse(s.substr(0, sep)), parse(s.substr(sep + 1))};
}

std::filesystem::path trigger_sibling_path(const std::filesystem::path& path) {
    std::string stem = path.stem().string();
    if (stem.ends_with("_cd")) stem.resize(stem.size() - 3);
    return path.parent_path() / (stem + "_trigger" + path.extension().string());
}

namespace detail {

std::vector<std::uint8_t> read_prefix(ByteSource& source, std::size_t max_bytes) {
    source.seek(0);
    const auto view = source.next(max_bytes);
    return {view.begin(), view.end()};
}

}  // namespace detail

namespace {

enum class Container { Raw, Dat, Csv, Aedat4 };

bool has_any_key(const PercentHeader& h, std::initializer_list<std::string_view> keys) {
    for (const auto key : keys) {
        if (h.find(key) != nullptr) return true;
    }
    return false;
}

// What the bytes say, then the extension (`hint`) where the bytes do not tell.
Container detect_container(std::span<const std::uint8_t> prefix, std::optional<EventFormat> hint,
                           const std::string& name) {
    if (prefix.empty()) {
        throw InputError(name, 0, "empty file: expected an event recording (RAW, DAT, CSV or AEDAT 4)");
    }
    const std::string_view text(reinterpret_cast<const char*>(prefix.data()), prefix.size());
    if (text.starts_with("#!AER-DAT4.0")) return Container::Aedat4;
    if (text.starts_with("#!AER-DAT")) {
        throw InputError(name, 0,
                         fmt::format("this is an iniVation {} recording: ergbd reads AEDAT 4.0 only; convert it with "
                                     "DV (or to CSV x,y,p,t) first",
                                     text.substr(2, std::min<std::size_t>(text.find('\r'), 12) - 2)));
    }
    if (text.starts_with("% ")) {
        const PercentHeader h = parse_percent_header(prefix);
        if (has_any_key(h, {"evt", "format", "plugin_name", "system_ID", "geometry"})) return Container::Raw;
        if (has_any_key(h, {"Version", "Width", "Height", "Data"})) return Container::Dat;
    }
    if (text.starts_with("%geometry:") || text.starts_with("x,y,p,t") ||
        std::isdigit(static_cast<unsigned char>(text.front()))) {
        if (!hint || hint == EventFormat::Csv) return Container::Csv;
    }
    if (hint == EventFormat::Dat) return Container::Dat;
    if (hint == EventFormat::Csv) return Container::Csv;
    if (hint == EventFormat::Aedat4) return Container::Aedat4;  // the reader says what its first bytes lack
    if (hint) return Container::Raw;
    throw InputError(name, 0,
                     "not an event recording: expected a Prophesee RAW header ('% evt 3.0' ...), a DAT header "
                     "('% Version 2' ...), CSV lines 'x,y,p,t' or the AEDAT 4.0 version line; name the format with "
                     "--input-format if it has no header");
}

}  // namespace

namespace detail {
std::unique_ptr<EventReader> open_detected(std::unique_ptr<ByteSource> source,
                                           const std::optional<std::filesystem::path>& path,
                                           const ReaderOptions& options) {
    // 64 KiB hold any header seen in practice; a longer one gets up to 1 MiB. The rest of the file is streamed.
    std::vector<std::uint8_t> prefix = detail::read_prefix(*source, std::size_t{1} << 16);
    if (const PercentHeader h = parse_percent_header(prefix);
        prefix.size() == std::size_t{1} << 16 && (!h.complete || h.data_offset == prefix.size())) {
        prefix = detail::read_prefix(*source, std::size_t{1} << 20);
    }
    std::optional<EventFormat> hint = options.format;
    if (!hint && path) hint = format_from_extension(*path);
    const Container container = options.format ? (*options.format == EventFormat::Dat      ? Container::Dat
                                                  : *options.format == EventFormat::Csv    ? Container::Csv
                                                  : *options.format == EventFormat::Aedat4 ? Container::Aedat4
                                                                                           : Container::Raw)
                                               : detect_container(prefix, hint, source->name());
    auto sibling = [&]() -> std::unique_ptr<ByteSource> {
        if (!path) return nullptr;
        const auto p = trigger_sibling_path(*path);
        std::error_code ec;
        if (p == *path || !std::filesystem::is_regular_file(p, ec)) return nullptr;
        return open_file_source(p);
    };
    switch (container) {
        case Container::Raw:
            return detail::make_raw_reader(std::move(source), prefix, options);
        case Container::Dat:
            return detail::make_dat_reader(std::move(source), sibling(), prefix, options);
        case Container::Csv: {
            // A trigger file ("p,id,t" lines) is told by its lines; its name decides only when it has none.
            const bool named_as_triggers = path && path->stem().string().ends_with("_trigger");
            return detail::make_csv_reader(std::move(source), sibling(), named_as_triggers, options);
        }
        case Container::Aedat4:
            return detail::make_aedat4_reader(std::move(source), options);
    }
    return nullptr;
}

}  // namespace detail

std::unique_ptr<EventReader> open_reader(const std::filesystem::path& path, const ReaderOptions& options) {
    return detail::open_detected(open_file_source(path), path, options);
}

std::unique_ptr<EventReader> open_memory_reader(std::span<const std::uint8_t> bytes, const std::string& name,
                                                const ReaderOptions& options) {
    return detail::open_detected(make_memory_source(bytes, name), std::nullopt, options);
}

std::unique_ptr<EventReader> open_memory_reader(std::shared_ptr<const std::vector<std::uint8_t>> bytes,
                                                const std::string& name, const ReaderOptions& options) {
    return detail::open_detected(make_shared_memory_source(std::move(bytes), name), std::nullopt, options);
}

Recording read_all(EventReader& reader) {
    Recording r;
    r.info = reader.info();
    EventBatch batch;
    while (reader.read(batch)) {
        r.cd.insert(r.cd.end(), batch.cd.begin(), batch.cd.end());
        r.triggers.insert(r.triggers.end(), batch.triggers.begin(), batch.triggers.end());
    }
    return r;
}

Recording read_all(const std::filesystem::path& path, const ReaderOptions& options) {
    auto reader = open_reader(path, options);
    return read_all(*reader);
}

}  // namespace ergbd
