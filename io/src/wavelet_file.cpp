// The native wavelet file *.wlt.h5; layout in docs/formats.md.
#include "wavamr/io/wavelet_file.h"

#include <hdf5.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "detail_code.h"
#include "hdf5_util.h"
#include "wavamr/error.h"
#include "wavamr/io/atomic_file.h"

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
        if (maxAbs / q < kMaxQuantised) return code::ValueCoding::Quantised;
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
    if (c == code::ValueCoding::Quantised) {
        const std::vector<std::int64_t> k = code::quantise(field.value, q);
        for (std::size_t t = 0; t < k.size(); ++t) f.value[t] = double(k[t]) * q;
    } else if (c == code::ValueCoding::Float32) {
        for (double& v : f.value) v = double(float(v));
    }
    return f;
}

void writeWaveletFile(const std::string& path, const WaveletField& f, const WaveletFileOptions& opt) {
    checkOptions(path, opt);
    AtomicOutput out(path);
    {
        h5::File file = h5::File::create(out.tempPath());
        const hid_t root = file.id();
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
        h5::writeDataset(root, "coarse", f.coarse, {hsize_t(g.count(2, 0)), hsize_t(g.count(1, 0)), hsize_t(g.count(0, 0))});
        if (opt.version == 1) {
            h5::writeDataset(root, "group_offset", f.groupOffset, {hsize_t(f.groupOffset.size())});
            h5::writeDataset(root, "detail_index", f.index, {hsize_t(f.index.size())});
            h5::writeDataset(root, "detail_value", f.value, {hsize_t(f.value.size())});
        } else {
            double q = 0;
            const code::ValueCoding c = valueCoding(f, opt, q);
            const std::vector<std::int64_t> counts = code::groupCounts(f);
            const std::vector<std::uint8_t> indexBytes = code::encodeIndices(f);
            const std::vector<std::uint8_t> valueBytes = code::encodeValues(f.value, c, q);
            const std::vector<std::uint8_t> indexFrame = code::compress(indexBytes, opt.zstdLevel);
            const std::vector<std::uint8_t> valueFrame = code::compress(valueBytes, opt.zstdLevel);
            h5::writeAttr(root, "value_coding", std::string(code::valueCodingName(c)));
            h5::writeAttr(root, "quant_step", q);
            h5::writeAttr(root, "index_bytes", std::int64_t(indexBytes.size()));
            h5::writeAttr(root, "value_bytes", std::int64_t(valueBytes.size()));
            h5::writeDataset(root, "group_count", counts, {hsize_t(counts.size())});
            h5::writeDataset(root, "index_code", indexFrame, {hsize_t(indexFrame.size())});
            h5::writeDataset(root, "value_code", valueFrame, {hsize_t(valueFrame.size())});
        }
        file.close();
    }
    out.commit();
}

bool isWaveletFile(const std::string& path) {
    h5::Silence quiet;
    if (H5Fis_hdf5(path.c_str()) <= 0) return false;
    try {
        h5::File file = h5::File::open(path);
        return h5::hasAttr(file.id(), "format") && h5::readStringAttr(path, file.id(), "format") == kFormat;
    } catch (const std::exception&) {
        return false;
    }
}

namespace {
/// Group counts of a version-2 file, each checked against its lattice; sets @p total.
std::vector<std::int64_t> readGroupCounts(const std::string& path, hid_t root, const GridHierarchy& g, std::int64_t& total) {
    const std::size_t groups = std::size_t(g.maxLevel() + 1) * 8;
    if (datasetLength(path, root, "group_count") != std::int64_t(groups))
        throw InputError(fileMessage(path, "group_count has " + std::to_string(datasetLength(path, root, "group_count")) +
                                               " entries, the grid's " + std::to_string(g.maxLevel() + 1) + " levels need " +
                                               std::to_string(groups)));
    std::vector<std::int64_t> counts = h5::readDataset<std::int64_t>(path, root, "group_count");
    if (counts.size() != groups) throw InputError(fileMessage(path, "group_count changed size while read"));
    total = 0;
    for (std::size_t t = 0; t < groups; ++t) {
        const int j = int(t / 8), fam = int(t % 8);
        const std::int64_t n = counts[t];
        const std::int64_t size = (j == 0 || fam == 0) ? 0 : code::lattice(g, j, fam).size();
        if (n < 0 || n > size)
            throw InputError(fileMessage(path, "group_count of level " + std::to_string(j) + " family " + std::to_string(fam) + " is " +
                                                   std::to_string(n) + ", outside 0.." + std::to_string(size)));
        total += n;
    }
    return counts;
}

/// The kept details of a version-2 file: counts, then the two zstd streams,
/// every size checked before anything of that size is allocated.
void readCodedDetails(const std::string& path, hid_t root, WaveletField& f) {
    std::int64_t total = 0;
    const std::vector<std::int64_t> counts = readGroupCounts(path, root, f.grid, total);
    const code::ValueCoding c = code::parseValueCoding(path, h5::readStringAttr(path, root, "value_coding"));
    const double q = h5::readAttr<double>(path, root, "quant_step");
    if (c == code::ValueCoding::Quantised && !(q > 0 && std::isfinite(q)))
        throw InputError(fileMessage(path, "quantised values need a positive quant_step"));
    const std::int64_t indexBytes = h5::readAttr<std::int64_t>(path, root, "index_bytes");
    const std::int64_t valueBytes = h5::readAttr<std::int64_t>(path, root, "value_bytes");
    // A varint takes 1..10 bytes (one per kept point and one count per
    // group in the index stream); a float 4 or 8.
    const std::int64_t groups = std::int64_t(counts.size());
    if (indexBytes < total + (groups / 8 - 1) * 7 || indexBytes > 10 * (total + groups))
        throw InputError(fileMessage(path, "index_bytes " + std::to_string(indexBytes) + " does not fit " + std::to_string(total) +
                                               " kept points (1 to 10 bytes each, and each group's count)"));
    const std::int64_t w = c == code::ValueCoding::Float32 ? 4 : c == code::ValueCoding::Float64 ? 8 : 0;
    if (w > 0 ? valueBytes != w * total : (valueBytes < total || valueBytes > 10 * total))
        throw InputError(fileMessage(path, "value_bytes " + std::to_string(valueBytes) + " does not fit " + std::to_string(total) + " " +
                                               code::valueCodingName(c) + " values"));
    {
        const std::vector<std::uint8_t> frame = h5::readDataset<std::uint8_t>(path, root, "index_code");
        const std::vector<std::uint8_t> bytes = code::decompress(path, "detail index stream (index_code)", frame, indexBytes);
        code::decodeIndices(path, counts, bytes, f);
    }
    const std::vector<std::uint8_t> frame = h5::readDataset<std::uint8_t>(path, root, "value_code");
    const std::vector<std::uint8_t> bytes = code::decompress(path, "detail value stream (value_code)", frame, valueBytes);
    f.value = code::decodeValues(path, bytes, total, c, q);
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
    f.coarse = h5::readDataset<double>(path, root, "coarse");
    if (version == 1) {
        f.groupOffset = h5::readDataset<std::int64_t>(path, root, "group_offset");
        f.index = h5::readDataset<std::uint64_t>(path, root, "detail_index");
        f.value = h5::readDataset<double>(path, root, "detail_value");
    } else {
        readCodedDetails(path, root, f);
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
    s.coarse = datasetLength(path, root, "coarse");
    if (s.version == 1) {
        s.details = datasetLength(path, root, "detail_index");
    } else if (s.version == 2) {
        if (datasetLength(path, root, "group_count") > 8 * 64)
            throw InputError(fileMessage(path, "group_count is longer than any grid's levels need"));
        for (std::int64_t n : h5::readDataset<std::int64_t>(path, root, "group_count")) {
            if (n < 0) throw InputError(fileMessage(path, "negative group_count"));
            s.details += n;
        }
        s.valueCoding = h5::readStringAttr(path, root, "value_coding");
        s.quantStep = h5::readAttr<double>(path, root, "quant_step");
        s.indexCodeBytes = datasetLength(path, root, "index_code");
        s.valueCodeBytes = datasetLength(path, root, "value_code");
    } else {
        throw InputError(fileMessage(path, "wavelet file version " + std::to_string(s.version) + " is not supported (expected 1 or 2)"));
    }
    return s;
}

}  // namespace wavamr
