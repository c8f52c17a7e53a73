// wavamr.encode, wavamr.load and wavamr.Field: the library's load and convert
// pipeline (pipeline/load.h, pipeline/convert.h) with the command line's
// choices and messages, over numpy arrays.
#include <pybind11/stl.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <cmath>

#include "bindings.h"
#include "wavamr/error.h"
#include "wavamr/atomic_file.h"
#include "wavamr/io/wavelet_file.h"
#include "wavamr/parallel.h"
#include "wavamr/pipeline/convert.h"
#include "wavamr/pipeline/decode.h"
#include "wavamr/pipeline/figures.h"
#include "wavamr/pipeline/memory.h"
#include "wavamr/wavelet/evaluate.h"
#include "wavamr/wavelet/stream_encode.h"
#include "wavamr/wavelet/threshold.h"

namespace wavamr::python {

namespace {

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// The CLI's check that the wavelet file can hold the field (converter/cli.cpp).
void requireRepresentable(const WaveletField& f, const std::string& input) {
    const auto bad = [](const std::vector<double>& v) {
        return std::find_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }) != v.end();
    };
    if (bad(f.value) || bad(f.coarse) || !std::isfinite(f.normValue))
        throw InputError(fileMessage(input, "its values are too large to encode: wavelet details overflow the float64 range "
                                            "(values near +-1.8e308); scale the data down"));
}

/// --max-memory: None (the memory available now, the CLI's default), bytes, or "8G".
long long maxMemoryOf(const py::object& v) {
    if (v.is_none()) return availableMemoryBytes();
    if (py::isinstance<py::str>(v)) return parseByteSize(v.cast<std::string>());
    const long long b = v.cast<long long>();
    if (b <= 0) throw InputError("--max-memory: must be a positive number of bytes");
    return b;
}

/// The numpy dtype's name as the readers name sample types ("float32", "uint8", ...).
std::string dtypeName(const py::array& a) {
    return py::str(a.dtype().attr("name")).cast<std::string>();
}

std::array<double, 3> triple(const py::object& v, double fill, const char* what) {
    if (v.is_none()) return {fill, fill, fill};
    const auto s = v.cast<std::vector<double>>();
    if (s.empty() || s.size() > 3) throw InputError(std::string(what) + ": expected 1 to 3 numbers (x, y, z)");
    std::array<double, 3> t{fill, fill, fill};
    for (std::size_t a = 0; a < s.size(); ++a) t[a] = s[a];
    return t;
}

/// The planes of a numpy array of any real dtype and strides, read in place
/// (no copy of the array): the streaming encoder's source (wavelet/stream_encode.h),
/// which gives the same field as the dense encode() in ~2 bytes a point.
/// The buffer is read without the GIL: the array is kept alive by the caller.
class ArrayPlanes : public PlaneSource {
public:
    ArrayPlanes(const py::array& a, Volume header) : header_(std::move(header)) {
        base_ = static_cast<const char*>(a.data());
        const py::ssize_t nd = a.ndim();
        for (py::ssize_t t = 0; t < nd; ++t) stride_[std::size_t(t)] = a.strides(nd - 1 - t);  // x, y, z
        kind_ = a.dtype().kind();
        size_ = int(a.itemsize());
        if (!((kind_ == 'f' && (size_ == 4 || size_ == 8)) || ((kind_ == 'i' || kind_ == 'u') && size_ <= 8) || kind_ == 'b'))
            throw InputError("encode: the array's dtype " + header_.dtype + " is not a real number type");
    }
    const Volume& header() const override { return header_; }
    void readPlane(int z, double* out) override {
        const int nx = header_.dims[0], ny = header_.dims[1];
        for (int y = 0; y < ny; ++y)
            for (int x = 0; x < nx; ++x) {
                const char* p = base_ + stride_[0] * x + stride_[1] * y + stride_[2] * z;
                const double v = value(p);
                if (!std::isfinite(v))
                    throw InputError("encode: the array holds a value that is not finite (" + std::to_string(v) + " at x=" +
                                     std::to_string(x) + ", y=" + std::to_string(y) + ", z=" + std::to_string(z) + ")");
                *out++ = v;
            }
    }

private:
    template <class T>
    static double as(const char* p) {
        T v;
        std::memcpy(&v, p, sizeof v);
        return double(v);
    }
    double value(const char* p) const {
        switch (kind_) {
            case 'f': return size_ == 8 ? as<double>(p) : as<float>(p);
            case 'b': return as<std::uint8_t>(p) ? 1.0 : 0.0;
            case 'i': return size_ == 1 ? as<std::int8_t>(p) : size_ == 2 ? as<std::int16_t>(p) : size_ == 4 ? as<std::int32_t>(p) : as<std::int64_t>(p);
            default: return size_ == 1 ? as<std::uint8_t>(p) : size_ == 2 ? as<std::uint16_t>(p) : size_ == 4 ? as<std::uint32_t>(p) : as<std::uint64_t>(p);
        }
    }
    Volume header_;
    const char* base_ = nullptr;
    std::array<py::ssize_t, 3> stride_{0, 0, 0};
    char kind_ = 'f';
    int size_ = 8;
};

std::shared_ptr<Field> encodeArray(const py::array& input, double eps, int order, const py::object& periodic,
                                   const std::string& norm, const py::object& levels, const py::object& origin,
                                   const py::object& spacing, const std::string& name) {
    if (input.ndim() < 1 || input.ndim() > 3)
        throw InputError("encode: the array has " + std::to_string(input.ndim()) + " dimensions (expected 1, 2 or 3: (nz, ny, nx), (ny, nx) or (nx,))");
    if (input.size() == 0) throw InputError("encode: the array is empty");
    if (order != 2 && order != 4 && order != 6) throw InputError("--order: " + std::to_string(order) + " is not one of 2, 4, 6");
    if (!(eps > 0) || !std::isfinite(eps) || eps > 1) throw InputError("--eps must be a positive number in (0, 1]");
    EncodeOptions opt;
    opt.order = order;
    opt.eps = eps;
    opt.norm = parseNorm(norm);
    opt.periodic = periodicAxes(periodic);
    opt.maxLevels = levels.is_none() ? -1 : levels.cast<int>();
    if (!levels.is_none() && (opt.maxLevels < 1 || opt.maxLevels > 30)) throw InputError("--levels: must be in 1..30");
    Volume header;
    for (py::ssize_t a = 0; a < input.ndim(); ++a) header.dims[std::size_t(a)] = int(input.shape(input.ndim() - 1 - a));
    header.dtype = dtypeName(input);
    header.origin = triple(origin, 0.0, "origin");
    header.spacing = triple(spacing, 1.0, "spacing");
    header.name = name;
    ArrayPlanes planes(input, header);
    auto out = std::make_shared<Field>();
    out->loaded.kind = InputKind::Volume;
    out->loaded.figures["input_kind"] = "array";
    out->loaded.figures["encode_path"] = "stream";
    out->loaded.field = withoutGil([&](ProgressCallback stop) {
        opt.progress = stop;
        return encodeStream(planes, opt);
    });
    out->options.encode = opt;
    out->options.encode.progress = nullptr;
    return out;
}

std::shared_ptr<Field> loadPath(const std::string& path, double eps, const py::object& maxLevel, const py::object& region,
                                int order, const py::object& periodic, const std::string& norm, const py::object& levels,
                                const py::object& dims, const std::string& dtype, const std::string& endian,
                                const std::string& array, const py::object& maxMemory) {
    if (eps < 0 || !std::isfinite(eps) || eps > 1) throw InputError("--eps must be a number in [0, 1]");
    if (order != 2 && order != 4 && order != 6) throw InputError("--order: " + std::to_string(order) + " is not one of 2, 4, 6");
    LoadOptions lo;
    if (!dims.is_none()) {
        const auto d = dims.cast<std::vector<int>>();
        if (d.empty() || d.size() > 3) throw InputError("--dims: expected X,Y,Z");
        for (std::size_t a = 0; a < d.size(); ++a) lo.read.dims[a] = d[a];
        for (std::size_t a = d.size(); a < 3; ++a) lo.read.dims[a] = 1;
    }
    lo.read.dtype = dtype;
    lo.read.endian = endian;
    lo.read.array = array;
    lo.encode.order = order;
    lo.encode.eps = eps > 0 ? eps : 1e-2;  // a volume is encoded at --eps, 1e-2 without (convert's choice)
    lo.encode.norm = parseNorm(norm);
    lo.encode.periodic = periodicAxes(periodic);
    lo.encode.maxLevels = levels.is_none() ? -1 : levels.cast<int>();
    lo.eps = eps;
    lo.maxLevel = maxLevel.is_none() ? -1 : maxLevel.cast<int>();
    if (lo.maxLevel < -1 || lo.maxLevel > 30) throw InputError("--max-level: must be in 0..30");
    lo.region = regionOf(region);
    lo.maxMemory = maxMemoryOf(maxMemory);
    auto out = std::make_shared<Field>();
    out->path = path;
    out->readapted = eps > 0 || lo.maxLevel >= 0 || lo.region.has_value();
    out->loaded = withoutGil([&](ProgressCallback stop) {
        LoadOptions o = lo;
        o.progress = stop;
        StageLog log(&out->loadStages);
        o.log = &log;
        return loadField(path, o);
    });
    out->options = lo;
    return out;
}

/// The figures of `wavamr info` for a field: fieldFigures plus what the load said.
nlohmann::json figuresOf(const Field& f) {
    nlohmann::json j = fieldFigures(f.loaded.field);
    for (auto it = f.loaded.figures.begin(); it != f.loaded.figures.end(); ++it) j[it.key()] = it.value();
    if (!f.path.empty()) j["input"] = f.path;
    return j;
}

void save(const Field& f, const std::string& path, double quant, int version, int zstdLevel, int classStep) {
    const WaveletField& w = f.loaded.field;
    if (extensionOf(path) != ".h5" || path.size() < 7 || path.compare(path.size() - 7, 7, ".wlt.h5") != 0)
        throw InputError(fileMessage(path, "the output of encode must end in .wlt.h5"));
    if (version < 1 || version > 3) throw InputError("--format-version: must be 1, 2 or 3");
    if (!(quant >= 0) || quant > 1e6) throw InputError("--quant: must be in [0, 1e6]");
    if (zstdLevel < 1 || zstdLevel > 19) throw InputError("--zstd-level: must be in 1..19");
    if (classStep < 1 || classStep > 8) throw InputError("--class-step: must be in 1..8");
    checkOutputPath(path);
    checkNotAnInput(path, {f.path});
    requireRepresentable(w, f.path);
    // encode's file options (converter/cmd_encode.cpp fileOptions).
    WaveletFileOptions o;
    o.version = version;
    if (version >= 2) {
        o.quantisation = quant;
        o.zstdLevel = zstdLevel;
        o.classStepLog2 = classStep;
        o.float32Values = w.sourceType == "float32";
    }
    py::gil_scoped_release release;
    writeWaveletFile(path, w, o);
}

py::array_t<double> decodeField(const Field& f, const py::object& level, const py::object& region) {
    const WaveletField& w = f.loaded.field;
    const int l = level.is_none() ? -1 : level.cast<int>();
    if (!level.is_none() && l < 0) throw InputError("--level: must be in 0..30");
    if (l > w.grid.maxLevel())
        throw InputError(fileMessage(f.path, "--level " + std::to_string(l) + " is past the finest level " + std::to_string(w.grid.maxLevel())));
    std::optional<FineRegion> fr;
    if (std::optional<Region> r = regionOf(region)) fr = fineRegion(*r, w);
    const DecodeBox box = decodeBox(w.grid, l, fr);
    const bool sparse = fr.has_value() || box.level < w.grid.maxLevel();  // decode's choice: the same values either way
    std::array<int, 3> shape = box.shape;
    std::vector<double> v = withoutGil([&](ProgressCallback) { return sparse ? decodeRegion(w, box) : decode(w, box.level, &shape); });
    return ownedArray(std::move(v), numpyShape(shape));
}

py::array_t<double> evaluateField(const Field& f, const py::array_t<double, py::array::c_style | py::array::forcecast>& points,
                                  const std::string& coordinates) {
    if (coordinates != "world" && coordinates != "index")
        throw InputError("coordinates: '" + coordinates + "' is not world or index");
    if (points.ndim() != 2 || points.shape(1) != 3) throw InputError("evaluate: points must be an N x 3 array (x, y, z per row)");
    const std::int64_t n = points.shape(0);
    const double* p = points.data();
    const bool world = coordinates == "world";
    std::vector<double> out = withoutGil([&](ProgressCallback) {
        const FieldEvaluator ev(f.loaded.field);
        std::vector<double> v(std::size_t(n), 0.0);
        parallelFor(0, n, [&](std::int64_t i) {
            const double* q = p + 3 * i;
            v[std::size_t(i)] = world ? ev.atWorld(q[0], q[1], q[2]) : ev.at(q[0], q[1], q[2]);
        }, 256);
        return v;
    });
    return ownedArray(std::move(out), {py::ssize_t(n)});
}

}  // namespace

LoadedField readaptedCopy(const Field& f, double eps, int ml, const std::optional<Region>& reg, long long maxMemory,
                          bool keepBlocks, nlohmann::json* fig) {
    const bool readapts = eps > 0 || ml >= 0 || reg.has_value();
    LoadedField l;
    if (readapts && !f.path.empty()) {
        // As the CLI: the input loaded again with --eps / --max-level / --region.
        LoadOptions lo = f.options;
        lo.eps = std::max(lo.eps, eps);
        if (ml >= 0) lo.maxLevel = lo.maxLevel >= 0 ? std::min(lo.maxLevel, ml) : ml;
        if (reg) lo.region = reg;
        lo.maxMemory = maxMemory;
        lo.keepBlocks = keepBlocks;
        std::unique_ptr<StageLog> log;
        if (fig) {
            log = std::make_unique<StageLog>(fig);
            lo.log = log.get();
        }
        return loadField(f.path, lo);
    }
    l = copyLoaded(f.loaded);
    if (!keepBlocks) l.blocks.reset();
    if (fig)
        for (auto it = f.loadStages.begin(); it != f.loadStages.end(); ++it) (*fig)[it.key()] = it.value();
    if (eps > l.field.eps) {
        l.field = rethreshold(l.field, eps);
        l.tree = AmrTree();
        l.blocks.reset();
    }
    if (ml >= 0 && ml < l.field.grid.maxLevel()) {
        l.field = truncateLevels(l.field, ml);
        l.tree = AmrTree();
        l.blocks.reset();
    }
    if (ml >= 0) l.figures["max_level"] = std::min(ml, l.field.grid.maxLevel());
    if (reg) {
        fineRegion(*reg, l.field);  // refuses a region outside the domain
        l.region = reg;
        l.figures["region"] = regionText(*reg);
    }
    return l;
}

namespace {

py::object convertTo(const Field& f, const std::string& output, const std::string& cells, const std::string& format,
                     const std::string& compression, int compressionLevel, const std::string& centering, double boxEfficiency,
                     int maxBoxSize, const std::string& vdb, int vdbResolution, double vdbThreshold, bool check,
                     const std::string& via, double eps, const py::object& maxLevel, const py::object& region,
                     const py::object& maxMemory) {
    const auto t0 = Clock::now();
    // convertOne (converter/cmd_convert.cpp): everything that can be refused first.
    ConvertOptions co;
    co.input = f.path;
    co.output = output;
    co.format = format;
    co.cells = cells;
    co.compression = compression;
    co.compressionLevel = compressionLevel;
    co.centering = centering;
    co.boxEfficiency = boxEfficiency;
    co.maxBoxSize = maxBoxSize;
    co.vdb = vdb;
    co.vdbResolution = vdbResolution;
    co.vdbThreshold = vdbThreshold;
    co.check = check;
    co.via = via;
    if (compressionLevel < 0 || compressionLevel > 9) throw InputError("--compression-level: must be in 0..9");
    if (!(boxEfficiency > 0 && boxEfficiency <= 1)) throw InputError("--box-efficiency: must be in (0, 1]");
    if (via != "auto" && via != "blocks" && via != "field") throw InputError("--via: '" + via + "' is not auto, blocks or field");
    validateConvert(co);
    checkOutputPath(output);
    checkNotAnInput(output, {f.path});
    if (eps < 0 || !std::isfinite(eps) || eps > 1) throw InputError("--eps must be a number >= 0");
    const int ml = maxLevel.is_none() ? -1 : maxLevel.cast<int>();
    if (ml < -1 || ml > 30) throw InputError("--max-level: must be in 0..30");
    const std::optional<Region> reg = regionOf(region);
    co.maxMemory = maxMemoryOf(maxMemory);
    const bool readapts = eps > 0 || ml >= 0 || reg.has_value();

    nlohmann::json figures = withoutGil([&](ProgressCallback) {
        nlohmann::json fig;
        // WABBIT to Chombo or OpenVDB levels, not re-adapted: from the blocks in the file.
        if (f.loaded.kind == InputKind::Wabbit && !f.path.empty() && !f.readapted && wantsWabbitBlocks(co, readapts) &&
            convertWabbitBlocks(co, fig))
            return fig;
        LoadedField l = readaptedCopy(f, eps, ml, reg, co.maxMemory, true, &fig);
        requireRepresentable(l.field, f.path);
        for (auto it = l.figures.begin(); it != l.figures.end(); ++it)
            if (!fig.contains(it.key())) fig[it.key()] = it.value();
        return convertField(std::move(l), co, std::move(fig));
    });
    figures["seconds"] = secondsSince(t0);
    return toPython(figures);
}

std::shared_ptr<Field> derived(const Field& f, WaveletField w) {
    auto out = std::make_shared<Field>();
    out->loaded.kind = f.loaded.kind;
    out->loaded.field = std::move(w);
    out->loaded.figures = f.loaded.figures;
    out->options = f.options;
    return out;
}

}  // namespace

void bindField(py::module_& m) {
    py::class_<Field, std::shared_ptr<Field>> field(m, "Field", R"doc(
A sparse wavelet field: coarse values plus the kept details of each level
(wavelet/field.h), with what came with it from the input (a WABBIT file's own
leaves and blocks). Made by :func:`encode` (from a numpy array) or :func:`load`
(from any input the command line reads).

Index convention: fine index i of axis a lies at ``origin[a] + spacing[a] * i``;
numpy arrays are (nz, ny, nx) in C order (x fastest), as ``.npy`` files.)doc");
    const auto& W = [](const Field& f) -> const WaveletField& { return f.loaded.field; };
    field.def_property_readonly("kind", [](const Field& f) { return f.path.empty() ? std::string("array") : std::string(inputKindName(f.loaded.kind)); },
                                "What the field came from: 'array' (encode), 'volume', 'wavelet' (*.wlt.h5) or 'wabbit'.")
        .def_property_readonly("path", [](const Field& f) { return f.path; }, "The file it was loaded from ('' for encode).")
        .def_property_readonly("name", [W](const Field& f) { return W(f).name; }, "The field's (array's) name.")
        .def_property_readonly("dims", [W](const Field& f) { return W(f).grid.dims(); }, "Input points per axis (x, y, z).")
        .def_property_readonly("shape", [W](const Field& f) { return py::tuple(py::cast(numpyShape(W(f).grid.dims()))); },
                               "The numpy shape of decode(): (nz, ny, nx), (ny, nx) or (nx,).")
        .def_property_readonly("padded_dims", [W](const Field& f) { return W(f).grid.paddedDims(); }, "Points per axis of the padded finest grid.")
        .def_property_readonly("periodic", [W](const Field& f) {
            const GridHierarchy& g = W(f).grid;
            return std::array<bool, 3>{g.axis(0).periodic, g.axis(1).periodic, g.axis(2).periodic};
        }, "Periodic axes (x, y, z).")
        .def_property_readonly("order", [W](const Field& f) { return W(f).grid.order(); }, "Wavelet order: 2, 4 or 6.")
        .def_property_readonly("levels", [W](const Field& f) { return W(f).grid.maxLevel() + 1; }, "Number of levels (0 .. max_level).")
        .def_property_readonly("max_level", [W](const Field& f) { return W(f).grid.maxLevel(); }, "The finest level J (the input grid).")
        .def_property_readonly("eps", [W](const Field& f) { return W(f).eps; }, "Relative threshold the details were kept at (0: all kept).")
        .def_property_readonly("norm_value", [W](const Field& f) { return W(f).normValue; }, "||u|| of the input (the threshold's scale).")
        .def_property_readonly("range", [W](const Field& f) { return std::make_pair(W(f).inputMin, W(f).inputMax); }, "(min, max) of the input samples.")
        .def_property_readonly("origin", [W](const Field& f) { return W(f).origin; }, "World position of fine index (0, 0, 0).")
        .def_property_readonly("spacing", [W](const Field& f) { return W(f).spacing; }, "World distance between fine points, per axis.")
        .def_property_readonly("source_type", [W](const Field& f) { return W(f).sourceType; }, "Sample type of the input (float32, uint8, ...).")
        .def_property_readonly("kept", [W](const Field& f) { return W(f).keptCount(); }, "Kept points: coarse points plus kept details.")
        .def_property_readonly("details", [W](const Field& f) { return W(f).detailCount(); }, "Kept details (all levels).")
        .def_property_readonly("coarse_points", [W](const Field& f) { return W(f).coarseCount(); }, "Points of the level-0 grid.")
        .def_property_readonly("sigma", [W](const Field& f) { return W(f).sigma(); }, "Kept points / points of the input grid.")
        .def_property_readonly("details_per_level", [W](const Field& f) {
            std::vector<std::int64_t> d;
            for (int j = 0; j <= W(f).grid.maxLevel(); ++j) d.push_back(W(f).levelDetailCount(j));
            return d;
        }, "Kept details of each level, 0 .. max_level.")
        .def_property_readonly("figures", [](const Field& f) { return toPython(figuresOf(f)); },
                               "The figures `wavamr info` and `encode --json` give for the field, as a dict.")
        .def_property_readonly("coarse", [](py::object self) {
            // A view of the level-0 values: no copy, kept alive by the Field.
            const Field& f = self.cast<const Field&>();
            const GridHierarchy& g = f.loaded.field.grid;
            const std::vector<py::ssize_t> shape = numpyShape({g.count(0, 0), g.count(1, 0), g.count(2, 0)});
            std::vector<py::ssize_t> strides(shape.size());
            py::ssize_t s = sizeof(double);
            for (std::size_t a = shape.size(); a-- > 0;) { strides[a] = s; s *= shape[a]; }
            py::array_t<double> a(shape, strides, f.loaded.field.coarse.data(), self);
            a.attr("setflags")(py::arg("write") = false);
            return a;
        }, "Level-0 grid values (read-only view, no copy), numpy order.")
        .def("save", &save, py::arg("path"), py::arg("quant") = 0.5, py::arg("format_version") = 3, py::arg("zstd_level") = 9,
             py::arg("class_step") = 3, R"doc(
Writes the field to a wavamr wavelet file (``*.wlt.h5``), as ``wavamr encode`` does: the same
options give the same bytes.

:param path: the output, ending in ``.wlt.h5``; written atomically (no file on failure).
:param quant: quantisation of the kept details (formats 2 and 3): step 2*quant*eps*||u||; 0
    stores them unquantised (float32 for a float32 input). Default 0.5, the CLI's ``--quant``.
:param format_version: 3 (coded, progressive: a reader at a larger eps reads a prefix),
    2 (coded) or 1 (uint64 index + float64 value per detail). Default 3, as the CLI.
:param zstd_level: zstd level of the coded streams, 1..19. Default 9.
:param class_step: format 3: magnitude classes 2^S apart, S in 1..8. Default 3.
:raises InputError: a bad name or option, or the path is the field's own input.)doc")
        .def("decode", &decodeField, py::arg("level") = py::none(), py::arg("region") = py::none(), R"doc(
The field on the grid of a level, as ``wavamr decode --level L --region R`` writes it.

:param level: 0 .. max_level; None (default): the finest (the input grid).
:param region: None (default: the whole extent), ``"X0,X1,Y0,Y1,Z0,Z1"`` or 6 (2-D: 4) numbers, world
    coordinates: the level's points of the smallest box of its grid that holds it.
:returns: float64 numpy array, (nz, ny, nx) (or (ny, nx), (nx,)), owning its memory (no copy).
    The whole finest grid is the dense inverse (memory follows the grid); a coarser level or a
    region goes through the sparse inverse (memory follows the points asked for).)doc")
        .def("evaluate", &evaluateField, py::arg("points"), py::arg("coordinates") = "world", R"doc(
Values at arbitrary points by direct wavelet summation (Eq. 1; wavelet/evaluate.h), equal to
the trilinear interpolant of decode() to round-off.

:param points: N x 3 array, one (x, y, z) per row (for 2-D and 1-D fields the unused
    coordinates are the origin's, or 0 in index units).
:param coordinates: ``"world"`` (default: origin + spacing * index) or ``"index"`` (fine-grid
    index units, 0 .. size-1 per axis).
:returns: float64 numpy array of N values.)doc")
        .def("convert", &convertTo, py::arg("path"), py::kw_only(), py::arg("cells") = "tetra", py::arg("format") = "",
             py::arg("compression") = "zlib", py::arg("compression_level") = 1, py::arg("centering") = "cell",
             py::arg("box_efficiency") = 0.7, py::arg("max_box_size") = 0, py::arg("vdb") = "levels",
             py::arg("vdb_resolution") = 256, py::arg("vdb_threshold") = -1.0, py::arg("check") = false, py::arg("via") = "auto",
             py::arg("eps") = 0.0, py::arg("max_level") = py::none(), py::arg("region") = py::none(),
             py::arg("max_memory") = py::none(), R"doc(
Completes the field to AMR and writes it, as ``wavamr convert`` (pipeline/convert.h).

:param path: the output; its extension picks the format: .vtu, .vtk, .vtkhdf, .hdf5 (Chombo),
    .vdb (OpenVDB), .htg (VTK HyperTreeGrid). Written atomically.
:param cells: .vtu/.vtk/.vtkhdf cells: tetra (six per leaf), voxel, conforming or delaunay. Default tetra.
:param format: the format whatever the extension ("" default: from it).
:param compression: zlib, lz4 or none. Default zlib. ``compression_level``: 0..9, default 1.
:param centering: Chombo: cell or node. Default cell. ``box_efficiency`` (default 0.7), ``max_box_size`` (0: no limit).
:param vdb: OpenVDB: levels or single; ``vdb_resolution`` (default 256), ``vdb_threshold`` (-1: the field's eps).
:param check: validate the completed tree (isComplete). Default False.
:param via: WABBIT to Chombo/OpenVDB levels: auto, blocks or field. Default auto.
:param eps: re-threshold to this eps when larger than the field's own (a loaded file is loaded again
    with it, as the CLI does). Default 0 (as it is).
:param max_level: keep no detail finer than this level. Default None (all).
:param region: convert only the leaves that meet this world box (see decode). Default None.
:param max_memory: refuse a conversion predicted to need more bytes (int, or "8G"). Default: the memory available.
:returns: the figures ``wavamr convert --json`` prints, as a dict.
:raises InputError: bad options or input, the output is the input, the memory preflight refuses.)doc")
        .def("rethreshold", [](const Field& f, double eps) {
            return derived(f, withoutGil([&](ProgressCallback) { return rethreshold(f.loaded.field, eps); }));
        }, py::arg("eps"), "A new field re-thresholded at the larger eps (threshold.h rethreshold); the same field when eps is not larger.")
        .def("truncate", [](const Field& f, int maxLevel) {
            return derived(f, withoutGil([&](ProgressCallback) { return truncateLevels(f.loaded.field, maxLevel); }));
        }, py::arg("max_level"), "A new field without the details of levels finer than max_level (threshold.h truncateLevels).")
        .def("__repr__", [W](const Field& f) {
            const auto d = W(f).grid.dims();
            return "<wavamr.Field '" + W(f).name + "' " + std::to_string(d[0]) + "x" + std::to_string(d[1]) + "x" + std::to_string(d[2]) +
                   " order " + std::to_string(W(f).grid.order()) + ", " + std::to_string(W(f).grid.maxLevel() + 1) + " levels, " +
                   std::to_string(W(f).keptCount()) + " kept points (sigma " + std::to_string(W(f).sigma()) + ")>";
        });

    m.def("encode", &encodeArray, py::arg("array"), py::kw_only(), py::arg("eps") = 1e-2, py::arg("order") = 4,
          py::arg("periodic") = py::none(), py::arg("norm") = "max", py::arg("levels") = py::none(), py::arg("origin") = py::none(),
          py::arg("spacing") = py::none(), py::arg("name") = "u", R"doc(
Wavelet-encodes a uniform volume, as ``wavamr encode`` does: the streaming encoder
(wavelet/stream_encode.h, the same field as the dense one) reads the array in place, plane by
plane, so it holds about 2 bytes a point beside it.

:param array: numpy array (nz, ny, nx), (ny, nx) or (nx,) of any real dtype and strides (no
    copy is made). Do not change it while encode runs.
:param eps: relative threshold, keep |d| > eps * ||u||, in (0, 1]. Default 1e-2.
:param order: wavelet order 2, 4 or 6. Default 4.
:param periodic: periodic axes: "xyz", "xz", "all", "none", True/False, or three bools (x, y, z). Default none.
:param norm: the scale ||u||: "max" or "l2". Default "max".
:param levels: cap on the levels of each axis, 1..30. Default None (as many as fit).
:param origin: world position of sample (0, 0, 0), (x, y, z). Default (0, 0, 0).
:param spacing: world distance between samples, (x, y, z). Default (1, 1, 1).
:param name: the field's name. Default "u".
:returns: a :class:`Field`. The GIL is released while it encodes; Ctrl-C stops it (KeyboardInterrupt).)doc");

    m.def("load", &loadPath, py::arg("path"), py::kw_only(), py::arg("eps") = 0.0, py::arg("max_level") = py::none(),
          py::arg("region") = py::none(), py::arg("order") = 4, py::arg("periodic") = py::none(), py::arg("norm") = "max",
          py::arg("levels") = py::none(), py::arg("dims") = py::none(), py::arg("dtype") = "", py::arg("endian") = "little",
          py::arg("array") = "", py::arg("max_memory") = py::none(), R"doc(
Loads any input the command line reads (pipeline/load.h loadField), with ``convert``'s choices:
a wavamr wavelet file (``*.wlt.h5``), WABBIT solver output (its blocks' cells are the AMR
leaves), or a uniform volume (.npy, .raw, .vti, .nrrd/.nhdr, ``FILE.h5:/dataset``), encoded.

:param path: the input file.
:param eps: re-threshold to this eps when larger than the file's own; a volume is encoded at it
    (1e-2 when 0). Default 0.
:param max_level: keep no detail finer than this level. Default None (all).
:param region: read and keep only this world box (a WABBIT file is read only there): a string
    "X0,X1,Y0,Y1,Z0,Z1" or 6 (2-D: 4) numbers. Default None.
:param order, periodic, norm, levels: how a volume is encoded (see :func:`encode`).
:param dims, dtype, endian: ``.raw`` input only: (X, Y, Z), sample type, "little" or "big".
:param array: ``.vti`` only: the point-data array (default: the active scalars).
:param max_memory: refuse a load predicted to need more bytes (int, or "8G"). Default: the memory available.
:returns: a :class:`Field`.
:raises InputError: the CLI's message naming the file and the problem.)doc");

    m.def("available_memory", &availableMemoryBytes, "Memory the machine has available now (MemAvailable), in bytes.");
    m.def("peak_rss", &peakRssBytes, "Peak resident memory of this process (VmHWM), in bytes.");
}

}  // namespace wavamr::python
