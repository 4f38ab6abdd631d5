#pragma once
// What the binding files share: the event dtypes, arrays over C++ memory without a copy, and the arguments every
// entry point takes alike (a format's name, a geometry, a path).

#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>
#include <opencv2/core.hpp>

#include "ergbd/io/events.hpp"
#include "ergbd/io/formats.hpp"
#include "ergbd/io/reader.hpp"

namespace ergbd::python {

namespace py = pybind11;

/// A numpy structured dtype: fields at the given byte offsets in items of `itemsize` bytes.
py::dtype structured_dtype(const std::vector<std::string>& names, const std::vector<std::string>& formats,
                           const std::vector<std::size_t>& offsets, std::size_t itemsize);
/// An array of no elements.
inline py::array empty_array(const py::dtype& dtype) {
    return py::array(dtype, py::array::ShapeContainer{0});
}
/// Metavision's EventCD: x u2, y u2, p i2, t i8 at offsets 0, 2, 4, 8 in 16 bytes (ergbd::EventCD's layout).
py::dtype cd_dtype();
/// Metavision's EventExtTrigger: p i2, t i8, id i2 at offsets 0, 8, 16 in 24 bytes.
py::dtype trigger_dtype();

/// An array over a vector's elements, owning the vector (moved onto the heap): no copy.
template <class T, class Allocator>
py::array own_vector(std::vector<T, Allocator>&& values, const py::dtype& dtype) {
    if (values.empty()) return empty_array(dtype);
    auto* held = new std::vector<T, Allocator>(std::move(values));
    py::capsule owner(held, [](void* p) { delete static_cast<std::vector<T, Allocator>*>(p); });
    return py::array(dtype, {static_cast<py::ssize_t>(held->size())}, {static_cast<py::ssize_t>(sizeof(T))},
                     held->data(), owner);
}

/// An array over a cv::Mat's pixels (rows x cols, or rows x cols x channels), sharing them: no copy.
py::array mat_view(const cv::Mat& mat);
/// A cv::Mat over a C-contiguous 2D or 3D array of uint8, uint16 or float32, sharing it (the array must outlive it).
cv::Mat mat_over(const py::array& array);

/// A C-contiguous array of exactly `dtype`: the given one if it already is, else converted field by field (any
/// structured array with the same field names, as Metavision's or one a user built).
py::array as_dtype(const py::handle& events, const py::dtype& dtype);
/// An event batch from arrays of CD events and trigger edges (either may be None).
EventBatch batch_from_arrays(const py::handle& cd, const py::handle& triggers);

/// One batch of events (ergbd.Batch). Its arrays view the batch's memory, which lives as long as the batch or an
/// array of it does.
struct Batch {
    EventBatch events;
};

/// JSON text (the library's reports) as Python objects.
inline py::object json_loads(const std::string& text) {
    return py::module_::import("json").attr("loads")(text);
}

/// A format by its command-line name ("evt3"); throws std::invalid_argument naming the names.
EventFormat format_argument(const std::string& name);
/// The reader options from the Python arguments: a format name ("evt3"), a geometry as (width, height) or "WxH".
ReaderOptions reader_options(const std::optional<std::string>& format, const py::object& geometry);
Geometry geometry_argument(const py::object& geometry);

void bind_errors(py::module_& m);
void bind_io(py::module_& m);
void bind_pattern(py::module_& m);
void bind_rig(py::module_& m);
void bind_sim(py::module_& m);
void bind_reconstruct(py::module_& m);
void bind_eval(py::module_& m);

}  // namespace ergbd::python
