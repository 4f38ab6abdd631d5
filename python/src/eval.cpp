// Scoring against ground truth, and calibration: geometry from blinking-target recordings, colour from a chart.

#include "common.hpp"
#include "ergbd/calib/calibrate.hpp"
#include "ergbd/calib/colour.hpp"
#include "ergbd/calib/find_chart.hpp"
#include "ergbd/colour/srgb.hpp"
#include "ergbd/eval/evaluation.hpp"
#include "ergbd/frames/frame.hpp"
#include "ergbd/reconstruct/candidates.hpp"

namespace ergbd::python {
namespace {

eval::Estimate estimate_argument(const py::object& estimate) {
    if (py::isinstance<frames::Frame>(estimate)) {
        const auto& f = estimate.cast<const frames::Frame&>();
        return {f.depth, colour::to_srgb8(f.colour)};
    }
    return eval::load_estimate(estimate.cast<std::filesystem::path>());
}

}  // namespace

void bind_eval(py::module_& m) {
    m.def(
        "evaluate",
        [](const std::filesystem::path& truth, const py::object& estimate, int scan) {
            const eval::GroundTruth gt = eval::load_ground_truth(truth, scan);
            const eval::Estimate est = estimate_argument(estimate);
            std::string json;
            {
                py::gil_scoped_release release;
                json = eval::evaluation_json(eval::evaluate(gt, est));
            }
            return json_loads(json);
        },
        py::arg("truth"), py::arg("estimate"), py::arg("scan") = -1,
        "Scores an estimate (a Frame, or a folder `ergbd reconstruct` wrote) against a ground-truth folder (`ergbd "
        "simulate`'s; scan >= 0: a moving scene's truth of that scan) as `ergbd evaluate --json` does: depth "
        "(rmse_mm, mae_mm, median_abs_mm, fill_rate, completeness, ...) and colour (psnr_db, ciede2000_mean, ...)");

    py::class_<calib::Calibration>(m, "Calibration", "What `ergbd calibrate` finds: the rig and its errors")
        .def_readonly("rig", &calib::Calibration::rig)
        .def_readonly("camera_rms", &calib::Calibration::camera_rms, "px, the LEDs in the camera")
        .def_readonly("projector_rms", &calib::Calibration::projector_rms, "projector px, the projector's own fit")
        .def_readonly("stereo_rms", &calib::Calibration::stereo_rms, "both devices' circles, the pose fit")
        .def_property_readonly(
            "views",
            [](const calib::Calibration& c) {
                py::list views;
                for (const auto& v : c.views) {
                    py::dict d;
                    d["name"] = v.name;
                    d["used"] = v.rejected.empty();
                    d["rejected"] = v.rejected;
                    d["camera_rms"] = v.camera_rms;
                    d["projector_rms"] = v.projector_rms;
                    views.append(d);
                }
                return views;
            },
            "Per recording: its name, whether it was used (else why not) and its RMS errors")
        .def(
            "save",
            [](const calib::Calibration& c, const std::filesystem::path& path) { calib::save_calibration(c, path); },
            py::arg("path"), "The rig file with a `calibration` block (what `ergbd calibrate --out` writes)");

    m.def(
        "calibrate",
        [](const std::vector<std::filesystem::path>& recordings) {
            const rig::CalibrationTarget target;
            py::gil_scoped_release release;
            std::vector<calib::View> views;
            for (const auto& r : recordings) views.push_back(calib::detect_view(r, target));
            return calib::calibrate(std::move(views), target);
        },
        py::arg("recordings"),
        "Calibrates the rig from recordings of the paper's blinking target (its default board: 10 x 6 LEDs at "
        "33.5 mm, 8 x 5 projected circles), as `ergbd calibrate` does. Raises CalibrationError saying what to change.");

    m.def(
        "calibrate_colour",
        [](const std::filesystem::path& recording, const rig::Rig& rig,
           const std::optional<std::filesystem::path>& truth) {
            const auto chart = truth ? calib::chart_from_ground_truth(*truth)
                                     : calib::find_chart(recording, cv::Size(rig.camera.width, rig.camera.height));
            std::string source;
            auto candidates = reconstruct::default_candidates(recording, &source);
            calib::ColourCalibration fit;
            {
                py::gil_scoped_release release;
                fit = calib::calibrate_colour(recording, rig, std::move(candidates), chart);
            }
            rig::Rig calibrated = rig;
            calibrated.colour = fit.response;
            return py::make_tuple(calibrated, fit.samples, fit.scans);
        },
        py::arg("recording"), py::arg("rig"), py::arg("truth") = py::none(),
        "Fits the colour response on a recording of a colour checker, as `ergbd calibrate-color` does: the chart "
        "found in the events, or where a simulator's ground-truth folder `truth` shows it; returns (the rig with the "
        "response, answers fitted on, scans). Raises CalibrationError naming a patch with too few answers.");
}

}  // namespace ergbd::python
