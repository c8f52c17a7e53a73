// Helpers of the Python module: arrays that own vectors, figures as dicts,
// keyword parsing, Ctrl-C during long work.
#include <Python.h>

#include <chrono>
#include <thread>

#include "bindings.h"
#include "wavamr/error.h"

namespace wavamr::python {

LoadedField copyLoaded(const LoadedField& f) {
    LoadedField c;
    c.kind = f.kind;
    c.field = f.field;
    c.tree = f.tree;
    if (f.blocks) c.blocks = std::make_unique<WabbitData>(*f.blocks);
    c.region = f.region;
    c.figures = f.figures;
    c.predictedLoadBytes = f.predictedLoadBytes;
    return c;
}

std::vector<py::ssize_t> numpyShape(std::array<int, 3> dims) {
    int top = 0;
    for (int a = 0; a < 3; ++a)
        if (dims[std::size_t(a)] > 1) top = a;
    std::vector<py::ssize_t> shape;
    for (int a = top; a >= 0; --a) shape.push_back(dims[std::size_t(a)]);
    return shape;
}

py::array_t<double> ownedArray(std::vector<double>&& values, const std::vector<py::ssize_t>& shape) {
    auto* held = new std::vector<double>(std::move(values));
    py::capsule owner(held, [](void* p) { delete static_cast<std::vector<double>*>(p); });
    std::vector<py::ssize_t> strides(shape.size());
    py::ssize_t stride = sizeof(double);
    for (std::size_t a = shape.size(); a-- > 0;) {
        strides[a] = stride;
        stride *= shape[a];
    }
    return py::array_t<double>(shape, strides, held->data(), owner);
}

py::object toPython(const nlohmann::json& j) {
    return py::module_::import("json").attr("loads")(j.dump());
}

std::array<bool, 3> periodicAxes(const py::object& value, const std::string& option) {
    if (value.is_none()) return {false, false, false};
    if (py::isinstance<py::bool_>(value)) {
        const bool b = value.cast<bool>();
        return {b, b, b};
    }
    if (py::isinstance<py::str>(value)) {
        const std::string s = value.cast<std::string>();
        if (s == "none" || s.empty()) return {false, false, false};
        if (s == "all") return {true, true, true};
        std::array<bool, 3> p{false, false, false};
        for (char c : s) {
            const int a = c == 'x' ? 0 : c == 'y' ? 1 : c == 'z' ? 2 : -1;
            if (a < 0) throw InputError(option + ": '" + s + "' is not a set of axes (e.g. xyz, xz, all, none)");
            if (p[std::size_t(a)]) throw InputError(option + ": axis '" + std::string(1, c) + "' is named twice in '" + s + "'");
            p[std::size_t(a)] = true;
        }
        return p;
    }
    const auto seq = value.cast<std::vector<bool>>();
    if (seq.size() != 3) throw InputError(option + ": expected three booleans (x, y, z), an axes string or a bool");
    return {seq[0], seq[1], seq[2]};
}

std::optional<Region> regionOf(const py::object& value) {
    if (value.is_none()) return std::nullopt;
    if (py::isinstance<py::str>(value)) return parseRegion(value.cast<std::string>());
    const auto v = value.cast<std::vector<double>>();
    std::string text;
    for (double x : v) text += (text.empty() ? "" : ",") + py::repr(py::float_(x)).cast<std::string>();
    return parseRegion(text);  // the CLI's checks and messages
}

ProgressCallback Interrupt::callback() {
    // Python runs signal handlers in its main thread only: the check is made
    // from the thread that made the call, at most every 50 ms.
    const std::thread::id caller = std::this_thread::get_id();
    auto last = std::make_shared<std::chrono::steady_clock::time_point>(std::chrono::steady_clock::now());
    std::shared_ptr<bool> hit = hit_;
    return [caller, last, hit](double) {
        if (*hit) return true;
        if (std::this_thread::get_id() != caller) return false;
        const auto now = std::chrono::steady_clock::now();
        if (now - *last < std::chrono::milliseconds(50)) return false;
        *last = now;
        py::gil_scoped_acquire gil;
        if (PyErr_CheckSignals() != 0) {
            PyErr_Clear();
            *hit = true;
        }
        return *hit;
    };
}

void Interrupt::rethrow() {
    if (!*hit_) return;
    PyErr_SetNone(PyExc_KeyboardInterrupt);
    throw py::error_already_set();
}

}  // namespace wavamr::python
