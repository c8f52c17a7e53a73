#pragma once
// Shared pieces of the Python module _wavamr (python/src/*.cpp): the Field the
// module hands out, numpy arrays that own a std::vector without copying it,
// the JSON figures as Python dicts, and the error translation.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "wavamr/pipeline/load.h"
#include "wavamr/pipeline/region.h"

namespace wavamr::python {

namespace py = pybind11;

/// What a Python wavamr.Field holds: the loaded field (with the input's own
/// leaves and WABBIT blocks where the input gave them), where it came from,
/// and how it was loaded, so that convert can take the CLI's paths (straight
/// from the WABBIT blocks; re-adaptation by reloading with --eps, --max-level).
struct Field {
    LoadedField loaded;
    std::string path;          ///< the file it was loaded from ("" for wavamr.encode)
    LoadOptions options;       ///< the options of that load (progress, log cleared)
    bool readapted = false;    ///< loaded with eps, max_level or region
    nlohmann::json loadStages; ///< the load's seconds_* and peak_rss_bytes_* (StageLog), for convert's figures
};

/// A deep copy of @p f's LoadedField (convertField consumes one; the Python
/// object keeps its own).
LoadedField copyLoaded(const LoadedField& f);

/// The field @p f as a job needs it: re-thresholded at @p eps (when larger than
/// its own), without levels past @p maxLevel (>= 0), restricted to @p region:
/// a loaded file is loaded again with those options (the CLI's path, so that a
/// WABBIT tree re-adapts as `convert --eps` does); an encoded array is copied
/// and changed in place. Without any of them, a copy.
/// @param keepBlocks keep the WABBIT blocks (node values from them).
/// @param fig stage figures of a reload (seconds_read, ...), if not null.
LoadedField readaptedCopy(const Field& f, double eps, int maxLevel, const std::optional<Region>& region, long long maxMemory,
                          bool keepBlocks, nlohmann::json* fig = nullptr);

/// The field's shape as numpy orders it: the axes up to the last one of size
/// > 1, reversed ((nz, ny, nx), (ny, nx) or (nx,)), as `wavamr decode` writes .npy.
std::vector<py::ssize_t> numpyShape(std::array<int, 3> dims);

/// A float64 numpy array of @p shape that owns @p values (no copy: a capsule
/// holds the vector). @pre values.size() is the product of @p shape.
py::array_t<double> ownedArray(std::vector<double>&& values, const std::vector<py::ssize_t>& shape);

/// A JSON value as the Python object json.loads would give.
py::object toPython(const nlohmann::json& j);

/// "xyz", "xz", "all", "none", a bool (all axes) or three bools (x, y, z).
/// @throws InputError naming @p option.
std::array<bool, 3> periodicAxes(const py::object& value, const std::string& option = "periodic");

/// A region from None, "X0,X1,Y0,Y1[,Z0,Z1]" or a sequence of 4 or 6 numbers (world coordinates).
std::optional<Region> regionOf(const py::object& value);

/// A progress callback for the library: checks for Ctrl-C (KeyboardInterrupt)
/// from the thread that holds the call, and asks the work to stop when it came.
class Interrupt {
public:
    ProgressCallback callback();
    /// Re-raises the KeyboardInterrupt if one stopped the work; else nothing.
    void rethrow();

private:
    std::shared_ptr<bool> hit_ = std::make_shared<bool>(false);
};

/// Runs @p body with the GIL released, turning a stop asked by Ctrl-C into KeyboardInterrupt.
template <class Body>
auto withoutGil(Body&& body) {
    Interrupt stop;
    try {
        py::gil_scoped_release release;
        return body(stop.callback());
    } catch (const RuntimeError& e) {
        stop.rethrow();
        throw;
    }
}

void bindField(py::module_& m);
void bindRender(py::module_& m);
void bindChombo(py::module_& m);

}  // namespace wavamr::python
