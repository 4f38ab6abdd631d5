#include "ergbd/pattern/export.hpp"

#include <fstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "ergbd/image/image_file.hpp"
#include "ergbd/io/errors.hpp"
#include "ergbd/io/text_file.hpp"
#include "ergbd/pattern/render.hpp"

namespace ergbd::pattern {
namespace {

using image::write_image;

std::string hex(std::uint32_t v, int digits) {
    return fmt::format("0x{:0{}x}", v, digits);
}

}  // namespace

std::string sequence_json(const Sequence& seq) {
    nlohmann::json j;
    j["name"] = seq.name;
    j["mode"] = seq.spec.mode;
    j["depth_kind"] = seq.spec.mode >= 2 ? std::string(kind_name(seq.spec.depth_kind)) : "none";
    j["spread"] = std::string(spread_name(seq.spec.spread));
    j["id_exposure_us"] = seq.id_exposure_us();
    j["code_exposure_us"] = seq.code_exposure_us();
    j["duration_us"] = seq.duration_us;
    j["scan_rate_hz"] = seq.scan_rate_hz();
    j["coverage_percentage"] = seq.coverage_percentage;
    j["planes"] = seq.plane_count();
    j["flash_images"] = seq.image_count();
    j["led_current"] = seq.spec.led_current ? nlohmann::json(*seq.spec.led_current) : nlohmann::json(nullptr);
    nlohmann::json patterns = nlohmann::json::array();
    for (const Pattern& p : seq.patterns) {
        patterns.push_back({{"label", p.label},
                            {"role", p.role == Role::Id      ? "id"
                                     : p.role == Role::Depth ? "depth"
                                                             : "colour"},
                            {"kind", std::string(kind_name(p.kind))},
                            {"depth_index", p.depth_index},
                            {"led", std::string(led_name(p.led))},
                            {"exposure_us", p.exposure_us},
                            {"period_us", p.period_us}});
    }
    j["patterns"] = patterns;
    nlohmann::json lines = nlohmann::json::array();
    for (const Line& l : seq.lines) {
        lines.push_back({{"first_column", l.first_column}, {"width", l.width}, {"center_x", l.center_x()}});
    }
    j["columns"] = lines;
    nlohmann::json dots = nlohmann::json::array();
    for (const auto& set : seq.dots) {
        nlohmann::json d = nlohmann::json::array();
        for (const Dot& dot : set) d.push_back({dot.center.x, dot.center.y});
        dots.push_back(d);
    }
    j["dots"] = dots;
    j["dot_size"] = seq.spec.dot_size;
    nlohmann::json edges = nlohmann::json::array();
    for (const TriggerEdge& e : seq.trigger_edges())
        edges.push_back({{"t_us", e.t}, {"rising", e.rising}, {"pattern", e.pattern}});
    j["trigger_edges"] = edges;
    return j.dump(2);
}

std::vector<std::filesystem::path> write_flash_images(const std::vector<cv::Mat3b>& images,
                                                      const std::filesystem::path& dir) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw FileError(fmt::format("{}: cannot create: {}", dir.string(), ec.message()));
    std::vector<std::filesystem::path> paths;
    for (std::size_t i = 0; i < images.size(); ++i) {
        paths.push_back(dir / fmt::format("image_{:02d}.bmp", i));
        write_image(paths.back(), images[i]);
    }
    return paths;
}

ExportedFiles export_sequence(const Sequence& seq, const lcr4500::Program& program, const std::filesystem::path& dir) {
    ExportedFiles files;
    std::error_code ec;
    for (const char* sub : {"native", "preview", "lightcrafter"}) {
        std::filesystem::create_directories(dir / sub, ec);
        if (ec) throw FileError(fmt::format("{}: cannot create: {}", (dir / sub).string(), ec.message()));
    }
    for (int p = 0; p < static_cast<int>(seq.patterns.size()); ++p) {
        const std::string name = fmt::format("{:03d}_{}.png", p, seq.patterns[static_cast<std::size_t>(p)].label);
        const cv::Mat1b native = render_native(seq, p);
        files.native.push_back(dir / "native" / name);
        write_image(files.native.back(), native);
        files.previews.push_back(dir / "preview" / name);
        write_image(files.previews.back(), render_preview(native));
    }
    files.contact_sheet = dir / "contact_sheet.png";
    write_image(files.contact_sheet, contact_sheet(seq));
    files.sequence_json = dir / "sequence.json";
    write_text_file(files.sequence_json, sequence_json(seq));

    files.flash_images = write_flash_images(program.images, dir / "lightcrafter");
    nlohmann::json lut;
    lut["mode"] = program.variable_exposure ? "variable-exposure" : "standard";
    lut["exposure_us"] = program.exposure_us;
    lut["period_us"] = program.period_us;
    lut["image_lut"] = program.image_lut;
    lut["patterns_per_trig_out2"] = program.patterns_per_trig_out2;
    // As TI's GUI shows them (0-255); null: the device's own.
    lut["led_current"] = program.led_current ? nlohmann::json(*program.led_current) : nlohmann::json(nullptr);
    nlohmann::json entries = nlohmann::json::array();
    for (std::size_t i = 0; i < program.lut.size(); ++i) {
        const lcr4500::LutEntry& e = program.lut[i];
        entries.push_back({{"pattern", seq.patterns[i].label},
                           {"word", hex(e.word(), 6)},
                           {"trigger_type", e.trigger_type},
                           {"image", e.image},
                           {"pattern_number", e.pattern_number},
                           {"bit_depth", e.bit_depth},
                           {"led", std::string(led_name(e.led))},
                           {"invert", e.invert},
                           {"insert_black", e.insert_black},
                           {"buffer_swap", e.buffer_swap},
                           {"trig_out_prev", e.trig_out_prev},
                           {"exposure_us", e.exposure_us},
                           {"period_us", e.period_us}});
    }
    lut["entries"] = entries;
    files.lut_json = dir / "lightcrafter" / "lut.json";
    write_text_file(files.lut_json, lut.dump(2));

    std::string text;
    std::string bin;
    for (const lcr4500::HidMessage& m : lcr4500::command_stream(program)) {
        text += fmt::format("# {} ({} {:04x})\n", m.what, m.read ? "read" : "write", m.command);
        for (const auto& report : m.reports) {
            text += fmt::format("{:02x}\n", fmt::join(report, " "));
            bin.append(reinterpret_cast<const char*>(report.data()), report.size());
        }
    }
    files.commands_txt = dir / "lightcrafter" / "commands.txt";
    write_text_file(files.commands_txt, text);
    files.commands_bin = dir / "lightcrafter" / "commands.bin";
    write_text_file(files.commands_bin, bin);
    return files;
}

}  // namespace ergbd::pattern
