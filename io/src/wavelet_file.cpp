// The native wavelet file *.wlt.h5; layout in docs/formats.md.
#include "wavamr/io/wavelet_file.h"

#include <hdf5.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <vector>

#include "hdf5_util.h"
#include "input_checks.h"
#include "wavamr/error.h"
#include "wavamr/io/atomic_file.h"

namespace wavamr {

namespace {
constexpr const char* kFormat = "wavamr-wavelet";
constexpr int kVersion = 1;
}  // namespace

void writeWaveletFile(const std::string& path, const WaveletField& f) {
    AtomicOutput out(path);
    {
        h5::File file = h5::File::create(out.tempPath());
        const hid_t root = file.id();
        const GridHierarchy& g = f.grid;
        h5::writeAttr(root, "format", std::string(kFormat));
        h5::writeAttr(root, "version", kVersion);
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
        h5::writeDataset(root, "group_offset", f.groupOffset, {hsize_t(f.groupOffset.size())});
        h5::writeDataset(root, "detail_index", f.index, {hsize_t(f.index.size())});
        h5::writeDataset(root, "detail_value", f.value, {hsize_t(f.value.size())});
        file.close();
    }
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

WaveletField readWaveletFile(const std::string& path) {
    h5::Silence quiet;
    h5::File file = h5::File::openChecked(path);
    const hid_t root = file.id();
    if (!h5::hasAttr(root, "format") || h5::readStringAttr(path, root, "format") != kFormat)
        throw InputError(fileMessage(path, "an HDF5 file, but not a wavamr wavelet file (no format = \"wavamr-wavelet\")"));
    const int version = h5::readAttr<int>(path, root, "version");
    if (version != kVersion) throw InputError(fileMessage(path, "wavelet file version " + std::to_string(version) + " is not supported (expected 1)"));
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
    detail::checkGeometry(path, std::array<int, 3>{dims[0], dims[1], dims[2]}, f.origin, f.spacing);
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
    f.validate(path);
    return f;
}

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

WaveletFileSizes waveletFileSizes(const std::string& path) {
    h5::Silence quiet;
    h5::File file = h5::File::openChecked(path);
    const hid_t root = file.id();
    if (!h5::hasAttr(root, "format") || h5::readStringAttr(path, root, "format") != kFormat)
        throw InputError(fileMessage(path, "an HDF5 file, but not a wavamr wavelet file (no format = \"wavamr-wavelet\")"));
    WaveletFileSizes s;
    s.coarse = datasetLength(path, root, "coarse");
    s.details = datasetLength(path, root, "detail_index");
    return s;
}

}  // namespace wavamr
