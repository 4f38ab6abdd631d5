#include "header.hpp"

#include <array>

#include <fmt/format.h>

#include "../writer_impl.hpp"
#include "ergbd/io/errors.hpp"
#include "ergbd/version.hpp"

namespace ergbd::raw {
namespace {

struct KnownCamera {
    std::string_view plugin;  // HAL plugin name as written in "% plugin_name"
    int system_id;            // -1 if this plugin has no single ID
    Geometry geometry;
    EventFormat native_format;
};

// The cameras whose recordings carry no geometry line. System IDs from OpenEB's file headers.
constexpr std::array<KnownCamera, 9> kKnownCameras{{
    {"hal_plugin_gen3_fx3", 21, {640, 480}, EventFormat::Evt2},
    {"hal_plugin_gen31_fx3", -1, {640, 480}, EventFormat::Evt2},
    {"hal_plugin_gen31_evk2", -1, {640, 480}, EventFormat::Evt2},
    {"hal_plugin_gen31_evk3", -1, {640, 480}, EventFormat::Evt2},
    {"hal_plugin_gen41_evk2", -1, {1280, 720}, EventFormat::Evt3},
    {"hal_plugin_gen41_evk3", 48, {1280, 720}, EventFormat::Evt3},
    {"hal_plugin_imx636_evk3", -1, {1280, 720}, EventFormat::Evt3},
    {"hal_plugin_imx636_evk4", 49, {1280, 720}, EventFormat::Evt3},
    {"hal_plugin_imx636_psee_fpga", -1, {1280, 720}, EventFormat::Evt3},
}};

const KnownCamera* find_camera(std::string_view plugin, std::optional<int> system_id) {
    for (const auto& c : kKnownCameras) {
        if (!plugin.empty() && c.plugin == plugin) return &c;
    }
    if (system_id) {
        for (const auto& c : kKnownCameras) {
            if (c.system_id == *system_id) return &c;
        }
    }
    return nullptr;
}

std::optional<EventFormat> format_from_evt_version(std::string_view v) {
    if (v == "2.0") return EventFormat::Evt2;
    if (v == "2.1") return EventFormat::Evt21;
    if (v == "3.0") return EventFormat::Evt3;
    return std::nullopt;
}

std::optional<EventFormat> format_from_format_name(std::string_view v) {
    if (v == "EVT2") return EventFormat::Evt2;
    if (v == "EVT21") return EventFormat::Evt21;
    if (v == "EVT3") return EventFormat::Evt3;
    return std::nullopt;
}

// Applies "% format EVT3;height=720;width=1280;endianness=legacy".
void apply_format_line(const std::string& value, RawHeader& h, const std::string& name) {
    std::string_view rest(value);
    const std::size_t semi = rest.find(';');
    const std::string_view fmt_name = rest.substr(0, semi);
    const auto f = format_from_format_name(fmt_name);
    if (!f) {
        throw InputError(name, std::nullopt,
                         fmt::format("header line '% format {}': unknown format '{}', expected EVT2, EVT21 or EVT3",
                                     value, fmt_name));
    }
    h.format = f;
    h.format_source = fmt::format("'% format {}'", value);
    int width = 0;
    int height = 0;
    rest = semi == std::string_view::npos ? std::string_view{} : rest.substr(semi + 1);
    while (!rest.empty()) {
        const std::size_t next = rest.find(';');
        const std::string_view option = rest.substr(0, next);
        rest = next == std::string_view::npos ? std::string_view{} : rest.substr(next + 1);
        const std::size_t eq = option.find('=');
        if (eq == std::string_view::npos) continue;
        const std::string_view key = option.substr(0, eq);
        const std::string_view val = option.substr(eq + 1);
        if (key == "width" || key == "height") {
            const auto n = parse_int(val);
            if (!n || *n <= 0 || *n > 2048) {
                throw InputError(
                    name, std::nullopt,
                    fmt::format("header line '% format {}': {} '{}' is not a size from 1 to 2048", value, key, val));
            }
            (key == "width" ? width : height) = *n;
        } else if (key == "endianness") {
            h.evt21_legacy_order = val != "little";
        }
    }
    if (width > 0 && height > 0) {
        h.geometry = {width, height};
        h.geometry_source = h.format_source;
    }
}

}  // namespace

std::optional<Geometry> camera_geometry(std::string_view plugin_name, std::optional<int> system_id) {
    const KnownCamera* c = find_camera(plugin_name, system_id);
    if (c == nullptr) return std::nullopt;
    return c->geometry;
}

RawHeader parse_raw_header(std::span<const std::uint8_t> bytes, const std::string& name) {
    RawHeader h;
    h.text = parse_percent_header(bytes);
    if (h.text.fields.empty() && !h.text.ended_by_marker) {
        throw InputError(name, 0,
                         bytes.empty() ? "empty file: expected a Prophesee RAW header ('% evt 3.0' ...)"
                                       : "no Prophesee RAW header: expected text lines starting with '% ' "
                                         "(pass --input-format and --geometry for headerless EVT data)");
    }
    if (!h.text.complete) {
        throw InputError(name, h.text.data_offset, "the file ends inside the header: expected a line ending '\\n'");
    }

    if (const std::string* v = h.text.find("format")) apply_format_line(*v, h, name);
    if (const std::string* v = h.text.find("evt")) {
        const auto f = format_from_evt_version(*v);
        if (!f) {
            throw InputError(name, std::nullopt,
                             fmt::format("header line '% evt {}': unknown version, expected 2.0, 2.1 or 3.0", *v));
        }
        if (h.format && *h.format != *f) {
            throw InputError(name, std::nullopt,
                             fmt::format("the header contradicts itself: '% evt {}' but {}", *v, h.format_source));
        }
        if (!h.format) {
            h.format = f;
            h.format_source = fmt::format("'% evt {}'", *v);
        }
    }
    if (const std::string* v = h.text.find("geometry")) {
        Geometry g;
        try {
            g = parse_geometry(*v);
        } catch (const std::invalid_argument&) {
            throw InputError(name, std::nullopt,
                             fmt::format("header line '% geometry {}': expected WIDTHxHEIGHT such as 1280x720", *v));
        }
        if (h.geometry.known() && h.geometry != g) {
            throw InputError(name, std::nullopt,
                             fmt::format("the header contradicts itself: '% geometry {}' but {} says {}", *v,
                                         h.geometry_source, h.geometry.str()));
        }
        h.geometry = g;
        h.geometry_source = fmt::format("'% geometry {}'", *v);
    }

    const std::string* plugin = h.text.find("plugin_name");
    const std::string* system_id_text = h.text.find("system_ID");
    std::optional<int> system_id = system_id_text ? parse_int(*system_id_text) : std::nullopt;
    if (const KnownCamera* c = find_camera(plugin ? *plugin : "", system_id)) {
        const bool by_plugin = plugin != nullptr && c->plugin == *plugin;
        const std::string camera =
            by_plugin ? fmt::format("plugin {}", *plugin) : fmt::format("system ID {}", *system_id);
        if (!h.geometry.known()) {
            h.geometry = c->geometry;
            h.geometry_source = camera;
        }
        if (!h.format) {
            h.format = c->native_format;
            h.format_source = camera;
        }
    }
    return h;
}

std::string make_raw_header(EventFormat format, Geometry geometry, const std::string& date) {
    const char* evt = format == EventFormat::Evt2 ? "2.0" : format == EventFormat::Evt21 ? "2.1" : "3.0";
    const char* name = format == EventFormat::Evt2 ? "EVT2" : format == EventFormat::Evt21 ? "EVT21" : "EVT3";
    std::string h = fmt::format("% date {}\n% evt {}\n", detail::header_date(date), evt);
    if (geometry.known()) {
        h += fmt::format("% format {};height={};width={}\n% geometry {}x{}\n", name, geometry.height, geometry.width,
                         geometry.width, geometry.height);
    } else {
        h += fmt::format("% format {}\n", name);
    }
    h += fmt::format("% generator ergbd {}\n% end\n", kVersion);
    return h;
}

}  // namespace ergbd::raw
