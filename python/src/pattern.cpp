// Sequences: by name or file, their patterns and timing, their DMD images, the LightCrafter export.

#include <opencv2/imgproc.hpp>

#include "common.hpp"
#include "ergbd/pattern/export.hpp"
#include "ergbd/pattern/lightcrafter.hpp"
#include "ergbd/pattern/render.hpp"
#include "ergbd/pattern/sequence.hpp"
#include "ergbd/reconstruct/candidates.hpp"

namespace ergbd::python {
namespace {

using pattern::Sequence;

std::string_view role_name(pattern::Role role) {
    switch (role) {
        case pattern::Role::Id:
            return "id";
        case pattern::Role::Depth:
            return "depth";
        case pattern::Role::Colour:
            return "colour";
    }
    return "?";
}

py::array trigger_edges(const Sequence& seq, timestamp_us t0, int scans) {
    std::vector<EventExtTrigger> edges;
    for (const auto& e : seq.trigger_edges(t0, scans)) {
        edges.push_back({static_cast<std::int16_t>(e.rising ? 1 : 0), e.t, 0});
    }
    return own_vector(std::move(edges), trigger_dtype());
}

py::array native_image(const Sequence& seq, int p) {
    if (p < 0 || p >= static_cast<int>(seq.patterns.size())) {
        throw py::index_error(py::str("pattern {}: the sequence has {}").format(p, seq.patterns.size()));
    }
    return mat_view(pattern::render_native(seq, p));
}

py::array rgb(const cv::Mat3b& bgr) {
    cv::Mat3b out;
    cv::cvtColor(bgr, out, cv::COLOR_BGR2RGB);
    return mat_view(out);
}

}  // namespace

void bind_pattern(py::module_& m) {
    py::class_<pattern::Pattern>(m, "Pattern", "One pattern of a sequence, in projection order")
        .def_readonly("label", &pattern::Pattern::label, "'ID', 'CODE', 'D7', 'R', ... unique in the sequence")
        .def_property_readonly(
            "role", [](const pattern::Pattern& p) { return role_name(p.role); }, "'id', 'depth' or 'colour'")
        .def_property_readonly("kind", [](const pattern::Pattern& p) { return pattern::kind_name(p.kind); })
        .def_property_readonly("led", [](const pattern::Pattern& p) { return pattern::led_name(p.led); })
        .def_readonly("depth_index", &pattern::Pattern::depth_index, "which line or dot set (0-based), -1 none")
        .def_readonly("exposure_us", &pattern::Pattern::exposure_us)
        .def_readonly("period_us", &pattern::Pattern::period_us, "from its start to the next pattern's start")
        .def("__repr__", [](const pattern::Pattern& p) {
            return py::str("Pattern('{}', {}, {} us)").format(p.label, pattern::kind_name(p.kind), p.exposure_us);
        });

    py::class_<Sequence>(m, "Sequence", "A structured-light sequence: what the projector shows, and its triggers")
        .def(py::init([](const std::string& name_or_path) {
                 return pattern::make_sequence(pattern::sequence_spec_from_argument(name_or_path));
             }),
             py::arg("name_or_path"),
             "By name ('M3L45', 'M3D45-dense', 'M1-gap', ...) or from a YAML file (docs/sequences.md). Raises "
             "SequenceError if the DLPC350 cannot show it.")
        .def_readonly("name", &Sequence::name)
        .def_property_readonly(
            "mode", [](const Sequence& s) { return s.spec.mode; },
            "1 colour, 2 depth, 3 depth then colour, 4 depth in colour")
        .def_readonly("patterns", &Sequence::patterns)
        .def_readonly("duration_us", &Sequence::duration_us, "one scan")
        .def_property_readonly("scan_rate_hz", &Sequence::scan_rate_hz)
        .def_readonly("coverage_percentage", &Sequence::coverage_percentage)
        .def_property_readonly(
            "line_columns",
            [](const Sequence& s) {
                std::vector<std::pair<int, int>> lines;
                for (const auto& l : s.lines) lines.emplace_back(l.first_column, l.width);
                return lines;
            },
            "Each depth line's (first native column, width in columns): the paper's Columns")
        .def_property_readonly(
            "line_centers",
            [](const Sequence& s) {
                std::vector<double> x;
                for (const auto& l : s.lines) x.push_back(l.center_x());
                return x;
            },
            "Each depth line's centre in orthogonal projector x (what the tagger triangulates)")
        .def("trigger_edges", &trigger_edges, py::arg("t0") = 0, py::arg("scans") = 1,
             "TRIG_OUT_1 as the camera records it: a rising edge at each exposure's start, a falling one at its end")
        .def("image", &native_image, py::arg("pattern"),
             "Pattern p as the DMD takes it: 1140 x 912 uint8, 255 where the mirror is on")
        .def(
            "contact_sheet", [](const Sequence& s, int columns) { return rgb(pattern::contact_sheet(s, columns)); },
            py::arg("columns") = 8, "Every pattern in order, tinted with its LED colour (RGB uint8)")
        .def(
            "to_dict", [](const Sequence& s) { return json_loads(pattern::sequence_json(s)); },
            "What sequence.json holds: patterns, lines or dots, coverage, timing, one scan's trigger edges")
        .def(
            "export",
            [](const Sequence& s, const std::filesystem::path& dir) {
                const pattern::ExportedFiles f = pattern::export_sequence(s, pattern::lcr4500::make_program(s), dir);
                py::dict d;
                d["contact_sheet"] = f.contact_sheet;
                d["sequence_json"] = f.sequence_json;
                d["native"] = f.native;
                d["previews"] = f.previews;
                d["flash_images"] = f.flash_images;
                d["lut_json"] = f.lut_json;
                d["commands_txt"] = f.commands_txt;
                d["commands_bin"] = f.commands_bin;
                return d;
            },
            py::arg("dir"),
            "Writes what `ergbd patterns` does: DMD images, previews, the contact sheet, sequence.json and the "
            "LightCrafter 4500 files (24-bit flash images, the LUT, the USB command stream)")
        .def("__len__", [](const Sequence& s) { return s.patterns.size(); })
        .def("__repr__", [](const Sequence& s) {
            return py::str("Sequence('{}', {} patterns, {} us a scan)")
                .format(s.name, s.patterns.size(), s.duration_us);
        });

    m.def("sequence_names", &reconstruct::project_sequence_names,
          "Every sequence the project names (their triggers tell them apart)");
}

}  // namespace ergbd::python
