// The module `ergbd._ergbd`: what the binding files share, the errors, and the module itself.

#include <stdexcept>

#include "common.hpp"
#include "ergbd/calib/calibrate.hpp"
#include "ergbd/io/errors.hpp"
#include "ergbd/pattern/sequence.hpp"
#include "ergbd/version.hpp"

namespace ergbd::python {

py::dtype structured_dtype(const std::vector<std::string>& names, const std::vector<std::string>& formats,
                           const std::vector<std::size_t>& offsets, std::size_t itemsize) {
    py::dict spec;
    spec["names"] = names;
    spec["formats"] = formats;
    spec["offsets"] = offsets;
    spec["itemsize"] = itemsize;
    return py::dtype::from_args(spec);
}

py::dtype cd_dtype() {
    static_assert(offsetof(EventCD, x) == 0 && offsetof(EventCD, y) == 2 && offsetof(EventCD, p) == 4 &&
                  offsetof(EventCD, t) == 8 && sizeof(EventCD) == 16);
    return structured_dtype({"x", "y", "p", "t"}, {"<u2", "<u2", "<i2", "<i8"}, {0, 2, 4, 8}, 16);
}

py::dtype trigger_dtype() {
    static_assert(offsetof(EventExtTrigger, p) == 0 && offsetof(EventExtTrigger, t) == 8 &&
                  offsetof(EventExtTrigger, id) == 16 && sizeof(EventExtTrigger) == 24);
    return structured_dtype({"p", "t", "id"}, {"<i2", "<i8", "<i2"}, {0, 8, 16}, 24);
}

namespace {

py::dtype dtype_of_depth(int depth) {
    switch (depth) {
        case CV_8U:
            return py::dtype::of<std::uint8_t>();
        case CV_16U:
            return py::dtype::of<std::uint16_t>();
        case CV_16S:
            return py::dtype::of<std::int16_t>();
        case CV_32S:
            return py::dtype::of<std::int32_t>();
        case CV_32F:
            return py::dtype::of<float>();
        case CV_64F:
            return py::dtype::of<double>();
        default:
            throw std::invalid_argument("an image of a pixel type Python is not given");
    }
}

}  // namespace

py::array mat_view(const cv::Mat& mat) {
    if (mat.empty()) return py::array(py::dtype::of<float>(), py::array::ShapeContainer{0, 0});
    auto* held = new cv::Mat(mat);  // shares the pixels, and keeps them alive while the array lives
    py::capsule owner(held, [](void* p) { delete static_cast<cv::Mat*>(p); });
    const auto rows = static_cast<py::ssize_t>(mat.rows), cols = static_cast<py::ssize_t>(mat.cols);
    const auto row_step = static_cast<py::ssize_t>(mat.step[0]), pixel = static_cast<py::ssize_t>(mat.elemSize());
    const py::dtype dtype = dtype_of_depth(mat.depth());
    if (mat.channels() == 1) return py::array(dtype, {rows, cols}, {row_step, pixel}, held->data, owner);
    return py::array(dtype, {rows, cols, static_cast<py::ssize_t>(mat.channels())},
                     {row_step, pixel, static_cast<py::ssize_t>(mat.elemSize1())}, held->data, owner);
}

cv::Mat mat_over(const py::array& array) {
    const py::array a = py::array::ensure(array, py::array::c_style);
    if (!a || (a.ndim() != 2 && a.ndim() != 3)) throw std::invalid_argument("expected a 2D or 3D array (an image)");
    const int channels = a.ndim() == 3 ? static_cast<int>(a.shape(2)) : 1;
    int depth = -1;
    if (a.dtype().is(py::dtype::of<std::uint8_t>())) depth = CV_8U;
    if (a.dtype().is(py::dtype::of<std::uint16_t>())) depth = CV_16U;
    if (a.dtype().is(py::dtype::of<float>())) depth = CV_32F;
    if (depth < 0 || channels > 4) throw std::invalid_argument("expected an image of uint8, uint16 or float32");
    return cv::Mat(static_cast<int>(a.shape(0)), static_cast<int>(a.shape(1)), CV_MAKETYPE(depth, channels),
                   const_cast<void*>(a.data()));
}

py::array as_dtype(const py::handle& events, const py::dtype& dtype) {
    py::array a = py::array::ensure(events);
    if (!a) throw std::invalid_argument("expected a numpy array of events");
    if (a.ndim() != 1) throw std::invalid_argument("expected a one-dimensional array of events");
    if (a.dtype().is(dtype)) return py::array::ensure(a, py::array::c_style);
    // Field by field, by name: numpy's own cast between structured types goes by position.
    const py::object given = a.dtype().attr("names");
    const py::object wanted = dtype.attr("names");
    const auto missing = [&] {
        for (const auto& name : wanted) {
            if (given.is_none() || !given.contains(name)) return true;
        }
        return false;
    };
    if (missing()) {
        throw std::invalid_argument(
            py::str("expected a structured array with fields {}, not dtype {}").format(wanted, a.dtype()));
    }
    py::array out(dtype, py::array::ShapeContainer{a.shape(0)});
    for (const auto& name : wanted) out[name] = a[name];
    return out;
}

EventBatch batch_from_arrays(const py::handle& cd, const py::handle& triggers) {
    EventBatch batch;
    if (!cd.is_none()) {
        const py::array a = as_dtype(cd, cd_dtype());
        const auto* first = static_cast<const EventCD*>(a.data());
        batch.cd.assign(first, first + a.shape(0));
    }
    if (!triggers.is_none()) {
        const py::array a = as_dtype(triggers, trigger_dtype());
        const auto* first = static_cast<const EventExtTrigger*>(a.data());
        batch.triggers.assign(first, first + a.shape(0));
    }
    return batch;
}

Geometry geometry_argument(const py::object& geometry) {
    if (geometry.is_none()) return {};
    if (py::isinstance<py::str>(geometry)) return parse_geometry(geometry.cast<std::string>());
    const auto [width, height] = geometry.cast<std::pair<int, int>>();
    return {width, height};
}

EventFormat format_argument(const std::string& name) {
    const auto format = parse_format_name(name);
    if (!format) throw std::invalid_argument("format '" + name + "': expected evt2, evt21, evt3, dat, csv or aedat4");
    return *format;
}

ReaderOptions reader_options(const std::optional<std::string>& format, const py::object& geometry) {
    ReaderOptions options;
    if (format) options.format = format_argument(*format);
    if (!geometry.is_none()) options.geometry = geometry_argument(geometry);
    return options;
}

void bind_errors(py::module_& m) {
    // InputError carries where the problem is, as the C++ one does: file, offset (None if none) and problem.
    static py::exception<InputError> input_error(m, "InputError", PyExc_ValueError);
    static py::exception<FileError> file_error(m, "FileError", PyExc_OSError);
    static py::exception<pattern::SequenceError> sequence_error(m, "SequenceError", PyExc_ValueError);
    static py::exception<calib::CalibrationError> calibration_error(m, "CalibrationError", PyExc_RuntimeError);
    input_error.doc() = "A recording or description that is not what it claims to be: .file, .offset, .problem";
    py::register_exception_translator([](std::exception_ptr thrown) {
        try {
            if (thrown) std::rethrow_exception(thrown);
        } catch (const InputError& e) {
            py::object error = py::reinterpret_borrow<py::object>(input_error.ptr())(e.what());
            error.attr("file") = e.file();
            error.attr("offset") = e.byte_offset() ? py::cast(*e.byte_offset()) : py::none();
            error.attr("problem") = e.problem();
            PyErr_SetObject(input_error.ptr(), error.ptr());
        } catch (const FileError& e) {
            PyErr_SetString(file_error.ptr(), e.what());
        } catch (const pattern::SequenceError& e) {
            PyErr_SetString(sequence_error.ptr(), e.what());
        } catch (const calib::CalibrationError& e) {
            PyErr_SetString(calibration_error.ptr(), e.what());
        }
    });
}

}  // namespace ergbd::python

PYBIND11_MODULE(_ergbd, m) {
    namespace ep = ergbd::python;
    m.doc() = "ergbd's C++ library: events, sequences, the rig, the digital twin, the reconstruction, evaluation";
    m.attr("__version__") = ergbd::kVersion;
    m.attr("EVENT_CD_DTYPE") = ep::cd_dtype();
    m.attr("EVENT_TRIGGER_DTYPE") = ep::trigger_dtype();
    ep::bind_errors(m);
    ep::bind_io(m);
    ep::bind_pattern(m);
    ep::bind_rig(m);
    ep::bind_sim(m);
    ep::bind_reconstruct(m);
    ep::bind_eval(m);
}
