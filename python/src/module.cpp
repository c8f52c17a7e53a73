// The Python module wavamr._wavamr (imported by the package wavamr): pybind11
// bindings over the libraries, not over the command line. docs/python.md.
#include <signal.h>

#include <memory>

#include <tbb/global_control.h>

#include "bindings.h"
#include "wavamr/error.h"
#include "wavamr/atomic_file.h"

PYBIND11_MODULE(_wavamr, m) {
    namespace py = pybind11;
    m.doc() = "wavamr: wavelet-adaptive fields to AMR files and images (the C++ library's Python module; see the package wavamr).";
    // Bad input -> wavamr.InputError (a ValueError) with the CLI's message,
    // naming the file; wavamr::RuntimeError is a std::runtime_error, which
    // pybind11 raises as RuntimeError.
    py::register_exception<wavamr::InputError>(m, "InputError", PyExc_ValueError);
    m.attr("InputError").attr("__module__") = "wavamr";
    m.attr("InputError").attr("__doc__") = "Bad input or options: the message names the file (where there is one) and the problem. A ValueError.";

    // Temporaries of atomic writes are removed on SIGTERM, SIGHUP and SIGQUIT
    // (wavamr/atomic_file.h); SIGINT stays Python's (KeyboardInterrupt), which the
    // long calls check for (bindings.h Interrupt) and which unwinds them, so
    // their temporaries go too.
    struct sigaction keep {};
    ::sigaction(SIGINT, nullptr, &keep);
    wavamr::installTemporaryCleanup();
    ::sigaction(SIGINT, &keep, nullptr);

    // One thread limit for the process, as --threads (results do not depend on it).
    static std::unique_ptr<tbb::global_control> threads;
    m.def("set_threads", [](int n) {
        if (n < 0 || n > 4096) throw wavamr::InputError("--threads: must be in 0..4096");
        threads.reset(n > 0 ? new tbb::global_control(tbb::global_control::max_allowed_parallelism, std::size_t(n)) : nullptr);
    }, py::arg("threads"), R"doc(
Limits the worker threads of every later call, as the CLI's ``--threads``: 0 (the default)
uses all cores. Results are the same bytes whatever the count.)doc");
    m.def("threads", [] { return int(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism)); },
          "The worker threads calls may use now.");
    m.add_object("_release_threads", py::capsule(+[] { threads.reset(); }));

    wavamr::python::bindField(m);
    wavamr::python::bindRender(m);
    wavamr::python::bindChombo(m);
}
