// The native wavelet file *.wlt.h5; layout in docs/formats.md.
#include "wavamr/io/wavelet_file.h"

#include <hdf5.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <filesystem>
#include <vector>

#include "detail_code.h"
#include "hdf5_util.h"
#include "input_checks.h"
#include "wavamr/error.h"
#include "wavamr/atomic_file.h"
#include "wavamr/wavelet/sparse.h"

namespace wavamr {

namespace {
constexpr const char* kFormat = "wavamr-wavelet";
constexpr int kLatestVersion = 2;

/// Largest |d|/q the quantised coding takes (the integers stay exact in a double).
constexpr double kMaxQuantised = 4503599627370496.0;  // 2^52

/// The value coding a version-2 file of @p f with @p opt uses, and its step.
code::ValueCoding valueCoding(const WaveletField& f, const WaveletFileOptions& opt, double& q) {
    q = quantisationStep(f, opt);
    if (q > 0) {
        double maxAbs = 0;
        for (double v : f.value) maxAbs = std::max(maxAbs, std::abs(v));
        double maxCoarse = 0;
        for (double v : f.coarse) maxCoarse = std::max(maxCoarse, std::abs(v));
        if (maxAbs / q < kMaxQuantised && maxCoarse / code::coarseStep(q) < kMaxQuantised) return code::ValueCoding::Quantised;
        q = 0;  // a step too fine for the values: keep them as floats
    }
    return opt.float32Values ? code::ValueCoding::Float32 : code::ValueCoding::Float64;
}

void checkOptions(const std::string& path, const WaveletFileOptions& opt) {
    if (opt.version != 1 && opt.version != 2)
        throw InputError(fileMessage(path, "wavelet file version " + std::to_string(opt.version) + " cannot be written (1 or 2)"));
    if (!(opt.quantisation >= 0) || !std::isfinite(opt.quantisation))
        throw InputError(fileMessage(path, "the quantisation must be a finite number >= 0"));
    if (opt.version == 1 && (opt.quantisation > 0 || opt.float32Values))
        throw InputError(fileMessage(path, "version 1 stores float64 values only (no quantisation, no float32)"));
    if (opt.zstdLevel < 1 || opt.zstdLevel > 19) throw InputError(fileMessage(path, "the zstd level must be in 1..19"));
}
}  // namespace

namespace {
std::int64_t datasetLength(const std::string& path, hid_t root, const char* name) {
    if (!h5::hasLink(root, name)) throw InputError(fileMessage(path, std::string("missing dataset '") + name + "'"));
    h5::Handle ds(H5Dopen2(root, name, H5P_DEFAULT), h5::Handle::DatasetK);
    if (!ds.valid()) throw InputError(fileMessage(path, std::string("'") + name + "' is not a readable dataset"));
    h5::Handle space(H5Dget_space(ds.id()), h5::Handle::DataspaceK);
    const hssize_t n = H5Sget_simple_extent_npoints(space.id());
    if (n < 0) throw InputError(fileMessage(path, std::string("cannot read the size of '") + name + "'"));
    return std::int64_t(n);
}
}  // namespace

namespace {
/// The details a quantised file stores: those whose value is not 0 (their
/// order kept). The others are points kept only for the closure whose
/// detail rounds to 0; the reader gets them back by closing the set again.
WaveletField nonzeroDetails(const WaveletField& f) {
    WaveletField s;
    s.grid = f.grid;
    const int groups = (f.grid.maxLevel() + 1) * 8;
    s.groupOffset.assign(std::size_t(groups + 1), 0);
    for (int gi = 0; gi < groups; ++gi) {
        for (std::int64_t t = f.groupOffset[std::size_t(gi)]; t < f.groupOffset[std::size_t(gi + 1)]; ++t)
            if (f.value[std::size_t(t)] != 0) {
                s.index.push_back(f.index[std::size_t(t)]);
                s.value.push_back(f.value[std::size_t(t)]);
            }
        s.groupOffset[std::size_t(gi + 1)] = std::int64_t(s.index.size());
    }
    return s;
}

/// Closes the kept set of @p f under the prediction stencils again; points it
/// adds get detail 0 (closeUnderStencils: memory follows the details).
void closeWithZeros(WaveletField& f) {
    std::vector<std::int64_t> offsets;
    std::vector<std::uint64_t> all = sortToFieldOrder(f.grid, closeUnderStencils(f.grid, f.index), offsets);
    if (all.size() == f.index.size()) return;
    std::vector<double> values(all.size(), 0.0);
    // Both lists in field order, the stored ones a subset: one merge per group.
    const int groups = (f.grid.maxLevel() + 1) * 8;
    for (int gi = 0; gi < groups; ++gi) {
        std::int64_t t = f.groupOffset[std::size_t(gi)];
        const std::int64_t e = f.groupOffset[std::size_t(gi + 1)];
        for (std::int64_t u = offsets[std::size_t(gi)]; u < offsets[std::size_t(gi + 1)] && t < e; ++u)
            if (all[std::size_t(u)] == f.index[std::size_t(t)]) values[std::size_t(u)] = f.value[std::size_t(t++)];
    }
    f.index = std::move(all);
    f.value = std::move(values);
    f.groupOffset = std::move(offsets);
}
}  // namespace

double quantisationStep(const WaveletField& f, const WaveletFileOptions& opt) {
    if (opt.version < 2 || !(opt.quantisation > 0)) return 0.0;
    const double q = 2 * opt.quantisation * f.eps * f.normValue;
    return q > 0 && std::isfinite(q) ? q : 0.0;
}

WaveletField codedField(const WaveletField& field, const WaveletFileOptions& opt) {
    WaveletField f = field;
    if (opt.version < 2) return f;
    double q = 0;
    const code::ValueCoding c = valueCoding(field, opt, q);
    for (std::vector<double>* v : {&f.coarse, &f.value}) {
        if (c == code::ValueCoding::Quantised) {
            const double step = v == &f.coarse ? code::coarseStep(q) : q;
            const std::vector<std::int64_t> k = code::quantise(*v, step);
            for (std::size_t t = 0; t < k.size(); ++t) (*v)[t] = double(k[t]) * step;
        } else if (c == code::ValueCoding::Float32) {
            for (double& x : *v) x = double(float(x));
        }
    }
    if (c == code::ValueCoding::Quantised) {
        // What the reader rebuilds: the non-zero details, closed again.
        WaveletField s = nonzeroDetails(f);
        closeWithZeros(s);
        f.index = std::move(s.index);
        f.value = std::move(s.value);
        f.groupOffset = std::move(s.groupOffset);
    }
    return f;
}

void writeWaveletFile(const std::string& path, const WaveletField& f, const WaveletFileOptions& opt) {
    checkOptions(path, opt);
    AtomicOutput out(path);
    h5::writeFile(out.tempPath(), path, [&](const hid_t root) {
        const GridHierarchy& g = f.grid;
        h5::writeAttr(root, "format", std::string(kFormat));
        h5::writeAttr(root, "version", opt.version);
        h5::writeAttr(root, "field_name", f.name);
        h5::writeAttr(root, "source_type", f.sourceType);
        std::vector<int> dims, padded, periodic, levels;
        for (int a = 0; a < 3; ++a) {
            dims.push_back(g.axis(a).size);
            padded.push_back(g.axis(a).paddedSize);
            periodic.push_back(g.axis(a).periodic ? 1 : 0);
            levels.push_back(g.axis(a).levels);
        }
        h5::writeAttr(root, "dims", dims);
        h5::writeAttr(root, "padded_dims", padded);
        h5::writeAttr(root, "periodic", periodic);
        h5::writeAttr(root, "axis_levels", levels);
        h5::writeAttr(root, "dimension", g.dimension());
        h5::writeAttr(root, "origin", std::vector<double>(f.origin.begin(), f.origin.end()));
        h5::writeAttr(root, "spacing", std::vector<double>(f.spacing.begin(), f.spacing.end()));
        h5::writeAttr(root, "order", g.order());
        h5::writeAttr(root, "max_level", g.maxLevel());
        h5::writeAttr(root, "eps", f.eps);
        h5::writeAttr(root, "norm", std::string(normName(f.norm)));
        h5::writeAttr(root, "norm_value", f.normValue);
        h5::writeAttr(root, "input_min", f.inputMin);
        h5::writeAttr(root, "input_max", f.inputMax);
        if (opt.version == 1) {
            h5::writeDataset(root, "coarse", f.coarse, {hsize_t(g.count(2, 0)), hsize_t(g.count(1, 0)), hsize_t(g.count(0, 0))});
            h5::writeDataset(root, "group_offset", f.groupOffset, {hsize_t(f.groupOffset.size())});
            h5::writeDataset(root, "detail_index", f.index, {hsize_t(f.index.size())});
            h5::writeDataset(root, "detail_value", f.value, {hsize_t(f.value.size())});
        } else {
            // One dataset, two zstd frames: the index stream, then the values
            // (coarse values first, then the details in the field's order).
            double q = 0;
            const code::ValueCoding c = valueCoding(f, opt, q);
            // Quantised: only the details that do not round to 0.
            WaveletField nonzero;
            if (c == code::ValueCoding::Quantised) {
                WaveletField k = f;
                for (double& v : k.value) v = double(std::llround(v / q));
                nonzero = nonzeroDetails(k);
                for (double& v : nonzero.value) v *= q;  // back to values: encodeValues rounds them to the same k
            }
            const WaveletField& stored = c == code::ValueCoding::Quantised ? nonzero : f;
            const std::vector<std::uint8_t> indexBytes = code::encodeIndices(stored);
            std::vector<double> values;
            values.reserve(f.coarse.size() + stored.value.size());
            values.insert(values.end(), f.coarse.begin(), f.coarse.end());
            values.insert(values.end(), stored.value.begin(), stored.value.end());
            const std::vector<std::uint8_t> valueBytes = code::encodeValues(values, f.coarse.size(), c, q);
            std::vector<std::uint8_t> frames = code::compress(indexBytes, opt.zstdLevel);
            const std::int64_t indexFrameBytes = std::int64_t(frames.size());
            const std::vector<std::uint8_t> valueFrame = code::compress(valueBytes, opt.zstdLevel);
            frames.insert(frames.end(), valueFrame.begin(), valueFrame.end());
            h5::writeAttr(root, "value_coding", std::string(code::valueCodingName(c)));
            h5::writeAttr(root, "quant_step", q);
            h5::writeAttr(root, "coarse_count", std::int64_t(f.coarse.size()));
            h5::writeAttr(root, "detail_count", std::int64_t(stored.index.size()));
            // The kept set the reader closes the stored one to is a subset of
            // the field's (equal for quantisation <= 1): an upper bound, for
            // the preflights that read the sizes only.
            h5::writeAttr(root, "kept_count", std::int64_t(f.index.size()));
            h5::writeAttr(root, "index_bytes", std::int64_t(indexBytes.size()));
            h5::writeAttr(root, "value_bytes", std::int64_t(valueBytes.size()));
            h5::writeAttr(root, "index_code_bytes", indexFrameBytes);
            h5::writeDataset(root, "code", frames, {hsize_t(frames.size())});
        }
    });
    out.commit();
}

bool isWaveletFile(const std::string& path) {
    h5::Silence quiet;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) return false;  // a FIFO would block H5Fis_hdf5
    if (H5Fis_hdf5(path.c_str()) <= 0) return false;
    try {
        h5::File file = h5::File::open(path);
        return h5::hasAttr(file.id(), "format") && h5::readStringAttr(path, file.id(), "format") == kFormat;
    } catch (const std::exception&) {
        return false;
    }
}

namespace {
/// The coarse values and kept details of a version-2 file, every size checked
/// before anything of that size is allocated.
void readCoded(const std::string& path, hid_t root, WaveletField& f) {
    auto fail = [&](const std::string& what) { throw InputError(fileMessage(path, what)); };
    const GridHierarchy& g = f.grid;
    const std::int64_t coarse = h5::readAttr<std::int64_t>(path, root, "coarse_count");
    if (coarse != g.levelCount(0))
        fail("coarse_count " + std::to_string(coarse) + " is not the level-0 grid's " + std::to_string(g.levelCount(0)) + " points");
    const std::int64_t details = h5::readAttr<std::int64_t>(path, root, "detail_count");
    const std::int64_t kept = h5::readAttr<std::int64_t>(path, root, "kept_count");
    if (kept < 0 || kept > g.paddedCount() - coarse)
        fail("kept_count " + std::to_string(kept) + " is outside 0.." + std::to_string(g.paddedCount() - coarse));
    if (details < 0 || details > kept) fail("detail_count " + std::to_string(details) + " is outside 0.." + std::to_string(kept));
    const code::ValueCoding c = code::parseValueCoding(path, h5::readStringAttr(path, root, "value_coding"));
    const double q = h5::readAttr<double>(path, root, "quant_step");
    if (c == code::ValueCoding::Quantised && !(q > 0 && std::isfinite(q))) fail("quantised values need a positive quant_step");
    const std::int64_t indexBytes = h5::readAttr<std::int64_t>(path, root, "index_bytes");
    const std::int64_t valueBytes = h5::readAttr<std::int64_t>(path, root, "value_bytes");
    const std::int64_t indexFrameBytes = h5::readAttr<std::int64_t>(path, root, "index_code_bytes");
    // A varint takes 1..10 bytes: one per kept point and one count per group
    // (levels 1..J, families 1..7) in the index stream; a float 4 or 8.
    const std::int64_t counts = 7 * std::int64_t(g.maxLevel());
    if (indexBytes < details + counts || indexBytes > 10 * (details + counts))
        fail("index_bytes " + std::to_string(indexBytes) + " does not fit " + std::to_string(details) +
             " kept points and their group counts (1 to 10 bytes each)");
    const std::int64_t values = coarse + details;
    const std::int64_t w = c == code::ValueCoding::Float32 ? 4 : c == code::ValueCoding::Float64 ? 8 : 0;
    if (w > 0 ? valueBytes != w * values : (valueBytes < values || valueBytes > 10 * values))
        fail("value_bytes " + std::to_string(valueBytes) + " does not fit " + std::to_string(values) + " " + code::valueCodingName(c) +
             " values");
    const std::int64_t stored = datasetLength(path, root, "code");
    if (indexFrameBytes <= 0 || indexFrameBytes >= stored)
        fail("index_code_bytes " + std::to_string(indexFrameBytes) + " does not split the " + std::to_string(stored) +
             " bytes of 'code' into two frames");
    const std::vector<std::uint8_t> frames = h5::readDataset<std::uint8_t>(path, root, "code");
    {
        const std::vector<std::uint8_t> frame(frames.begin(), frames.begin() + indexFrameBytes);
        const std::vector<std::uint8_t> bytes = code::decompress(path, "detail index stream", frame, indexBytes);
        code::decodeIndices(path, details, bytes, f);
    }
    const std::vector<std::uint8_t> frame(frames.begin() + indexFrameBytes, frames.end());
    const std::vector<std::uint8_t> bytes = code::decompress(path, "value stream", frame, valueBytes);
    std::vector<double> v = code::decodeValues(path, bytes, values, std::size_t(coarse), c, q);
    f.coarse.assign(v.begin(), v.begin() + coarse);
    v.erase(v.begin(), v.begin() + coarse);
    f.value = std::move(v);
    // Quantised files leave out the details that round to 0: close the set again.
    if (c == code::ValueCoding::Quantised) closeWithZeros(f);
    if (std::int64_t(f.index.size()) > kept)
        fail("the closure of the stored details holds " + std::to_string(f.index.size()) + " points, kept_count says at most " +
             std::to_string(kept));
}
}  // namespace

WaveletField readWaveletFile(const std::string& path) {
    h5::Silence quiet;
    h5::File file = h5::File::openChecked(path);
    const hid_t root = file.id();
    if (!h5::hasAttr(root, "format") || h5::readStringAttr(path, root, "format") != kFormat)
        throw InputError(fileMessage(path, "an HDF5 file, but not a wavamr wavelet file (no format = \"wavamr-wavelet\")"));
    const int version = h5::readAttr<int>(path, root, "version");
    if (version < 1 || version > kLatestVersion)
        throw InputError(fileMessage(path, "wavelet file version " + std::to_string(version) + " is not supported (expected 1 or 2)"));
    const auto dims = h5::readVectorAttr<int>(path, root, "dims", 3);
    const auto padded = h5::readVectorAttr<int>(path, root, "padded_dims", 3);
    const auto periodic = h5::readVectorAttr<int>(path, root, "periodic", 3);
    const auto levels = h5::readVectorAttr<int>(path, root, "axis_levels", 3);
    const int order = h5::readAttr<int>(path, root, "order");
    WaveletField f;
    try {
        f.grid = GridHierarchy({dims[0], dims[1], dims[2]}, {periodic[0] != 0, periodic[1] != 0, periodic[2] != 0}, order);
    } catch (const InputError& e) {
        throw InputError(fileMessage(path, e.what()));
    }
    for (int a = 0; a < 3; ++a)
        if (f.grid.axis(a).paddedSize != padded[std::size_t(a)] || f.grid.axis(a).levels != levels[std::size_t(a)])
            throw InputError(fileMessage(path, "axis layout in the file (padded " + std::to_string(padded[std::size_t(a)]) +
                                                   ", levels " + std::to_string(levels[std::size_t(a)]) +
                                                   ") differs from this version's layout for its dims"));
    if (h5::readAttr<int>(path, root, "max_level") != f.grid.maxLevel())
        throw InputError(fileMessage(path, "max_level does not match the axis levels"));
    const auto origin = h5::readVectorAttr<double>(path, root, "origin", 3);
    const auto spacing = h5::readVectorAttr<double>(path, root, "spacing", 3);
    for (int a = 0; a < 3; ++a) {
        f.origin[std::size_t(a)] = origin[std::size_t(a)];
        f.spacing[std::size_t(a)] = spacing[std::size_t(a)];
        if (!(spacing[std::size_t(a)] > 0)) throw InputError(fileMessage(path, "spacing must be positive"));
    }
    detail::checkGeometry(path, std::array<int, 3>{dims[0], dims[1], dims[2]}, f.origin, f.spacing, /*dense=*/false);
    f.name = h5::readStringAttr(path, root, "field_name");
    f.sourceType = h5::readStringAttr(path, root, "source_type");
    f.eps = h5::readAttr<double>(path, root, "eps");
    try {
        f.norm = parseNorm(h5::readStringAttr(path, root, "norm"));
    } catch (const InputError& e) {
        throw InputError(fileMessage(path, e.what()));
    }
    f.normValue = h5::readAttr<double>(path, root, "norm_value");
    f.inputMin = h5::readAttr<double>(path, root, "input_min");
    f.inputMax = h5::readAttr<double>(path, root, "input_max");
    for (const double x : {f.eps, f.normValue, f.inputMin, f.inputMax})
        if (!std::isfinite(x)) throw InputError(fileMessage(path, "a non-finite eps, norm_value, input_min or input_max"));
    if (version == 1) {
        // Every extent checked against the grid and against the others before
        // anything is read: nothing is sized by what the file merely declares.
        const GridHierarchy& g = f.grid;
        const std::vector<hsize_t> coarseShape = {hsize_t(g.count(2, 0)), hsize_t(g.count(1, 0)), hsize_t(g.count(0, 0))};
        const std::vector<hsize_t> groupShape = {hsize_t((g.maxLevel() + 1) * 8 + 1)};
        const std::vector<hsize_t> detailShape = h5::datasetShape(path, root, "detail_index");
        if (detailShape.size() != 1 || detailShape[0] > hsize_t(g.paddedCount()))
            throw InputError(fileMessage(path, "dataset 'detail_index' is not one-dimensional with at most one entry per grid point"));
        f.coarse = h5::readDataset<double>(path, root, "coarse", nullptr, &coarseShape);
        f.groupOffset = h5::readDataset<std::int64_t>(path, root, "group_offset", nullptr, &groupShape);
        f.index = h5::readDataset<std::uint64_t>(path, root, "detail_index", nullptr, &detailShape);
        f.value = h5::readDataset<double>(path, root, "detail_value", nullptr, &detailShape);
    } else {
        readCoded(path, root, f);
    }
    f.validate(path);
    return f;
}


WaveletFileSizes waveletFileSizes(const std::string& path) {
    h5::Silence quiet;
    h5::File file = h5::File::openChecked(path);
    const hid_t root = file.id();
    if (!h5::hasAttr(root, "format") || h5::readStringAttr(path, root, "format") != kFormat)
        throw InputError(fileMessage(path, "an HDF5 file, but not a wavamr wavelet file (no format = \"wavamr-wavelet\")"));
    WaveletFileSizes s;
    s.version = h5::readAttr<int>(path, root, "version");
    if (s.version == 1) {
        s.coarse = datasetLength(path, root, "coarse");
        s.details = datasetLength(path, root, "detail_index");
    } else if (s.version == 2) {
        s.coarse = h5::readAttr<std::int64_t>(path, root, "coarse_count");
        s.details = h5::readAttr<std::int64_t>(path, root, "kept_count");
        if (s.coarse < 0 || s.details < 0) throw InputError(fileMessage(path, "negative coarse_count or detail_count"));
        s.valueCoding = h5::readStringAttr(path, root, "value_coding");
        s.quantStep = h5::readAttr<double>(path, root, "quant_step");
        s.indexCodeBytes = h5::readAttr<std::int64_t>(path, root, "index_code_bytes");
        s.valueCodeBytes = datasetLength(path, root, "code") - s.indexCodeBytes;
    } else {
        throw InputError(fileMessage(path, "wavelet file version " + std::to_string(s.version) + " is not supported (expected 1 or 2)"));
    }
    return s;
}

}  // namespace wavamr
