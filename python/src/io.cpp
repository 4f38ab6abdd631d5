// Events: readers as iterators of batches, writers, a recording's report.

#include <memory>
#include <optional>
#include <span>
#include <string>

#include "common.hpp"
#include "ergbd/io/errors.hpp"
#include "ergbd/io/recording_report.hpp"
#include "ergbd/io/writer.hpp"

namespace ergbd::python {
namespace {

py::dict info_dict(const RecordingInfo& info) {
    py::dict header;
    for (const auto& f : info.header) header[py::str(f.key)] = f.value;
    py::dict d;
    d["path"] = info.path;
    d["format"] = std::string(format_name(info.format));
    d["geometry"] = info.geometry.known() ? py::cast(std::pair{info.geometry.width, info.geometry.height}) : py::none();
    d["geometry_source"] = info.geometry_source;
    d["format_source"] = info.format_source;
    d["header"] = header;
    d["data_offset"] = info.data_offset;
    d["size_bytes"] = info.size_bytes;
    d["trigger_path"] = info.trigger_path.empty() ? py::none() : py::cast(info.trigger_path);
    return d;
}

py::dict stats_dict(const ReaderStats& s) {
    py::dict words;
    for (const auto& [name, count] : s.words_by_type) words[py::str(name)] = count;
    py::dict d;
    d["words_by_type"] = words;
    d["unknown_words"] = s.unknown_words;
    d["words_before_time_base"] = s.words_before_time_base;
    d["time_high_loops"] = s.time_high_loops;
    d["time_wraps"] = s.time_wraps;
    d["records"] = s.records;
    d["truncated_tail_bytes"] = s.truncated_tail_bytes;
    return d;
}

class Reader {
public:
    Reader(std::unique_ptr<EventReader> reader, std::size_t batch_events)
        : reader_(std::move(reader)), batch_events_(batch_events) {
        if (batch_events_ == 0) throw std::invalid_argument("batch_events: expected at least 1");
    }

    std::shared_ptr<Batch> next() {
        if (!reader_) throw py::stop_iteration();
        auto batch = std::make_shared<Batch>();
        bool more = false;
        {
            py::gil_scoped_release release;
            more = reader_->read(batch->events, batch_events_);
        }
        if (!more) throw py::stop_iteration();
        return batch;
    }
    [[nodiscard]] const EventReader& reader() const {
        if (!reader_) throw std::runtime_error("the reader is closed");
        return *reader_;
    }
    void close() { reader_.reset(); }

private:
    std::unique_ptr<EventReader> reader_;
    std::size_t batch_events_;
};

class Writer {
public:
    Writer(const std::filesystem::path& path, const std::optional<std::string>& format, const py::object& geometry,
           const std::string& date) {
        const auto f = format ? format_argument(*format) : format_from_extension(path);
        if (!f) {
            throw std::invalid_argument(path.string() +
                                        ": no format from its extension (.raw, .dat, .csv): give format=");
        }
        writer_ = open_writer(path, *f, {geometry_argument(geometry), date});
    }
    void write(const py::object& cd, const py::object& triggers) {
        EventWriter& w = writer();
        if (py::isinstance<Batch>(cd)) {
            const EventBatch& b = cd.cast<const Batch&>().events;
            py::gil_scoped_release release;
            w.write(b);
            return;
        }
        // The arrays are read where they are: spans over their memory, no copy (but for a conversion of dtype).
        const py::array c = cd.is_none() ? empty_array(cd_dtype()) : as_dtype(cd, cd_dtype());
        const py::array t = triggers.is_none() ? empty_array(trigger_dtype()) : as_dtype(triggers, trigger_dtype());
        const std::span<const EventCD> cd_span(static_cast<const EventCD*>(c.data()), c.shape(0));
        const std::span<const EventExtTrigger> trigger_span(static_cast<const EventExtTrigger*>(t.data()), t.shape(0));
        py::gil_scoped_release release;
        w.write(cd_span, trigger_span);
    }
    std::vector<std::filesystem::path> close() {
        const auto paths = writer().paths();
        writer_->close();
        writer_.reset();
        return paths;
    }
    [[nodiscard]] bool writer_open() const { return writer_ != nullptr; }
    EventWriter& writer() {
        if (!writer_) throw std::runtime_error("the writer is closed");
        return *writer_;
    }

private:
    std::unique_ptr<EventWriter> writer_;
};

}  // namespace

void bind_io(py::module_& m) {
    py::class_<Batch, std::shared_ptr<Batch>>(m, "Batch",
                                              "Events decoded from one stretch of a recording, in time order")
        .def(py::init([](const py::object& cd, const py::object& triggers) {
                 return std::make_shared<Batch>(Batch{batch_from_arrays(cd, triggers)});
             }),
             py::arg("cd") = py::none(), py::arg("triggers") = py::none(),
             "A batch from arrays (copied): CD events and trigger edges, each in time order")
        .def_property_readonly(
            "cd",
            [](const py::object& self) {
                const EventCDBuffer& cd = self.cast<const Batch&>().events.cd;
                return py::array(cd_dtype(), {static_cast<py::ssize_t>(cd.size())}, {py::ssize_t{16}}, cd.data(), self);
            },
            "CD events: a structured array (x u2, y u2, p i2, t i8), a view of the batch")
        .def_property_readonly(
            "triggers",
            [](const py::object& self) {
                const auto& triggers = self.cast<const Batch&>().events.triggers;
                return py::array(trigger_dtype(), {static_cast<py::ssize_t>(triggers.size())}, {py::ssize_t{24}},
                                 triggers.data(), self);
            },
            "Trigger edges: a structured array (p i2, t i8, id i2), a view of the batch")
        .def("__len__", [](const Batch& b) { return b.events.size(); })
        .def("__repr__", [](const Batch& b) {
            return py::str("Batch({} CD events, {} trigger edges)")
                .format(b.events.cd.size(), b.events.triggers.size());
        });

    py::class_<Reader>(m, "Reader", "A recording read batch by batch: iterate it, or use it in a with statement")
        .def("__iter__", [](Reader& r) -> Reader& { return r; })
        .def("__next__", &Reader::next)
        .def("__enter__", [](Reader& r) -> Reader& { return r; })
        .def("__exit__", [](Reader& r, const py::args&) { r.close(); })
        .def("close", &Reader::close)
        .def_property_readonly(
            "info", [](const Reader& r) { return info_dict(r.reader().info()); },
            "What the file says about itself: path, format, geometry (width, height) or None, header, ...")
        .def_property_readonly(
            "geometry",
            [](const Reader& r) -> py::object {
                const Geometry g = r.reader().info().geometry;
                return g.known() ? py::cast(std::pair{g.width, g.height}) : py::none();
            },
            "(width, height), or None if the file does not say")
        .def_property_readonly(
            "bytes_consumed", [](const Reader& r) { return r.reader().bytes_consumed(); },
            "Bytes of the file decoded so far (info['size_bytes'] in all)")
        .def(
            "stats", [](const Reader& r) { return stats_dict(r.reader().stats()); },
            "What the decoder saw so far: words by type, unknown words, time loops, a truncated tail");

    m.def(
        "open",
        [](const std::filesystem::path& path, std::size_t batch_events, const std::optional<std::string>& format,
           const py::object& geometry) {
            return Reader(open_reader(path, reader_options(format, geometry)), batch_events);
        },
        py::arg("path"), py::arg("batch_events") = kDefaultBatchEvents, py::arg("format") = py::none(),
        py::arg("geometry") = py::none(),
        "Opens a recording (RAW EVT 2.0/2.1/3.0, DAT, CSV, iniVation AEDAT 4.0; detected from its content) to iterate "
        "its batches of at "
        "most batch_events CD events each, in bounded memory. format ('evt3', ...) reads headerless data; geometry "
        "((width, height) or 'WxH') overrides the file's. Raises InputError for a file that is not a recording.");
    m.def(
        "open_bytes",
        [](const py::bytes& data, const std::string& name, std::size_t batch_events,
           const std::optional<std::string>& format, const py::object& geometry) {
            const std::string_view view = data;
            auto bytes = std::make_shared<std::vector<std::uint8_t>>(view.begin(), view.end());
            return Reader(open_memory_reader(std::move(bytes), name, reader_options(format, geometry)), batch_events);
        },
        py::arg("data"), py::arg("name") = "<memory>", py::arg("batch_events") = kDefaultBatchEvents,
        py::arg("format") = py::none(), py::arg("geometry") = py::none(),
        "Reads a recording's bytes (copied) as open() reads a file; `name` in its error messages.");
    m.def(
        "_read_all",
        [](const std::filesystem::path& path, const std::optional<std::string>& format, const py::object& geometry) {
            Recording r;
            {
                py::gil_scoped_release release;
                r = read_all(path, reader_options(format, geometry));
            }
            return py::make_tuple(own_vector(std::move(r.cd), cd_dtype()),
                                  own_vector(std::move(r.triggers), trigger_dtype()), info_dict(r.info));
        },
        py::arg("path"), py::arg("format") = py::none(), py::arg("geometry") = py::none());
    m.def(
        "info",
        [](const std::filesystem::path& path, const std::optional<std::string>& format, const py::object& geometry) {
            std::string json;
            {
                const ReaderOptions options = reader_options(format, geometry);
                py::gil_scoped_release release;
                json = recording_report_json(describe_recording(path, options));
            }
            return json_loads(json);
        },
        py::arg("path"), py::arg("format") = py::none(), py::arg("geometry") = py::none(),
        "Reads the recording through once and reports what `ergbd info --json` does, as a dict: format, geometry, "
        "header, times, CD counts, trigger channels with pulse widths and periods, words by type, anomalies (a "
        "problem part way is reported in anomalies['error'], not raised).");

    py::class_<Writer>(m, "Writer", "Writes a recording batch by batch; close() (or the with statement) finishes it")
        .def(py::init<const std::filesystem::path&, const std::optional<std::string>&, const py::object&,
                      const std::string&>(),
             py::arg("path"), py::arg("format") = py::none(), py::arg("geometry") = py::none(), py::arg("date") = "",
             "format: 'evt2', 'evt3', 'dat' or 'csv' (default from the extension: .raw is EVT 3.0); geometry "
             "(width, height) goes into the header; date 'YYYY-MM-DD HH:MM:SS' (default now) makes a file "
             "reproducible")
        .def("write", &Writer::write, py::arg("cd") = py::none(), py::arg("triggers") = py::none(),
             "Appends a Batch, or arrays of CD events and trigger edges, after everything written before")
        .def("close", &Writer::close, "Flushes and closes; returns the files written (DAT and CSV: and triggers)")
        .def("__enter__", [](Writer& w) -> Writer& { return w; })
        .def("__exit__", [](Writer& w, const py::args&) {
            if (w.writer_open()) w.close();
        });
}

}  // namespace ergbd::python
