// The rig: camera and projector intrinsics, the pose between them, its files.

#include <pybind11/eigen.h>

#include "common.hpp"
#include "ergbd/rig/rig.hpp"

namespace ergbd::python {

void bind_rig(py::module_& m) {
    using rig::Intrinsics;
    using rig::Rig;
    py::class_<Intrinsics>(m, "Intrinsics", "A pinhole lens with OpenCV's distortion (k1, k2, p1, p2, k3)")
        .def_readwrite("width", &Intrinsics::width)
        .def_readwrite("height", &Intrinsics::height)
        .def_readwrite("fx", &Intrinsics::fx)
        .def_readwrite("fy", &Intrinsics::fy)
        .def_readwrite("cx", &Intrinsics::cx)
        .def_readwrite("cy", &Intrinsics::cy)
        .def_readwrite("dist", &Intrinsics::dist)
        .def_property_readonly(
            "K",
            [](const Intrinsics& i) {
                Eigen::Matrix3d k;
                k << i.fx, 0, i.cx, 0, i.fy, i.cy, 0, 0, 1;
                return k;
            },
            "The camera matrix, 3 x 3")
        .def(
            "project", [](const Intrinsics& i, const Eigen::Vector3d& p) { return i.project(p); }, py::arg("point"),
            "The image point (u, v) of a point in this device's frame (z > 0), distortion included")
        .def(
            "ray", [](const Intrinsics& i, double u, double v) { return i.ray(u, v); }, py::arg("u"), py::arg("v"),
            "The normalised ray (x, y, 1) through image point (u, v), distortion undone")
        .def("__repr__", [](const Intrinsics& i) {
            return py::str("Intrinsics({}x{}, fx={:.1f}, fy={:.1f}, cx={:.1f}, cy={:.1f})")
                .format(i.width, i.height, i.fx, i.fy, i.cx, i.cy);
        });

    py::class_<Rig>(m, "Rig",
                    "An event camera and a DLP projector: their lenses and the pose X_p = R X_c + T (mm), camera frame "
                    "as OpenCV's")
        .def(py::init<>())
        .def_readwrite("camera", &Rig::camera)
        .def_readwrite("projector", &Rig::projector, "in the DMD's orthogonal units (1824 x 1140)")
        .def_readwrite("R", &Rig::R, "camera frame -> projector frame, 3 x 3")
        .def_readwrite("T", &Rig::T, "mm")
        .def_readwrite("camera_pixel_pitch_um", &Rig::camera_pixel_pitch_um)
        .def_readwrite("led_power", &Rig::led_power, "relative optical power of the red, green and blue LEDs")
        .def_readwrite("sensor_response", &Rig::sensor_response, "the sensor's response to each LED")
        .def_property_readonly("baseline_mm", &Rig::baseline_mm)
        .def_property_readonly("projector_center", &Rig::projector_center, "in the camera frame, mm")
        .def(
            "save", [](const Rig& r, const std::filesystem::path& path) { rig::save_rig(r, path); }, py::arg("path"),
            "Writes OpenCV FileStorage YAML (cam_K, cam_kc, proj_K, proj_kc, R, T, ...)")
        .def_static(
            "default", &rig::default_rig,
            "The built-in rig: a Gen3 VGA camera behind a 12 mm lens and a LightCrafter 4500 120 mm to its right")
        .def("__repr__", [](const Rig& r) {
            return py::str("Rig(camera {}x{}, projector {}x{}, baseline {:.1f} mm)")
                .format(r.camera.width, r.camera.height, r.projector.width, r.projector.height, r.baseline_mm());
        });

    m.def("load_rig", &rig::load_rig, py::arg("path"),
          "Reads a rig file: ours (ergbd calibrate writes it), or ESL's calib.yaml");
    m.def("default_rig", &rig::default_rig, "The built-in rig (what `ergbd simulate` uses when given none)");
}

}  // namespace ergbd::python
