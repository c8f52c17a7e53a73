// "FILE.h5:/path/to/dataset": one numeric HDF5 dataset as a uniform volume.
//
// The dataset has rank 1, 2 or 3 in C order, (nz, ny, nx), x varying fastest,
// as h5py and numpy write it. Any integer or floating-point type, either byte
// order, is converted to double by HDF5. Geometry, when present, comes from
// two optional attributes of the dataset itself:
//   origin   world position of the first sample
//   spacing  distance between samples
// each either one number (the same on every axis) or one value per axis in
// x, y, z order (the order of wavamr's Volume and of the *.wlt.h5 file, i.e.
// the reverse of the dataset's shape). Missing ones default to 0 and 1.
#include <algorithm>
#include <cmath>

#include "hdf5_util.h"
#include "input_checks.h"
#include "readers.h"
#include "wavamr/error.h"
#include "wavamr/io/volume.h"

namespace wavamr::detail {

namespace {

std::string typeName(hid_t type) {
    const std::size_t bits = H5Tget_size(type) * 8;
    if (H5Tget_class(type) == H5T_FLOAT) return "float" + std::to_string(bits);
    return std::string(H5Tget_sign(type) == H5T_SGN_NONE ? "uint" : "int") + std::to_string(bits);
}

/// Up to 8 numeric datasets of the file, for the "no such dataset" message.
std::string listDatasets(hid_t file) {
    struct Acc {
        std::vector<std::string> names;
    } acc;
    auto visit = [](hid_t, const char* name, const H5O_info_t* info, void* data) -> herr_t {
        auto* a = static_cast<Acc*>(data);
        if (info->type == H5O_TYPE_DATASET && name[0] != '.') a->names.push_back(std::string("/") + name);
        return a->names.size() >= 9 ? 1 : 0;
    };
    H5Ovisit(file, H5_INDEX_NAME, H5_ITER_INC, visit, &acc);
    if (acc.names.empty()) return "it has no datasets";
    std::string s = "datasets: ";
    for (std::size_t i = 0; i < std::min<std::size_t>(acc.names.size(), 8); ++i) s += (i ? ", " : "") + acc.names[i];
    if (acc.names.size() > 8) s += ", ...";
    return s;
}

/// Optional per-axis geometry attribute: 1 value or @p rank values in x, y, z order.
bool readGeometry(const std::string& where, hid_t ds, const char* name, int rank, std::array<double, 3>& out) {
    if (!h5::hasAttr(ds, name)) return false;
    const std::vector<double> v = h5::readVectorAttr<double>(where, ds, name);
    if (v.size() != 1 && v.size() != std::size_t(rank))
        throw InputError(fileMessage(where, std::string("attribute '") + name + "' has " + std::to_string(v.size()) +
                                                " values; expected 1 or " + std::to_string(rank) + " (x, y, z order)"));
    for (int a = 0; a < rank; ++a) {
        const double x = v.size() == 1 ? v[0] : v[std::size_t(a)];
        if (!std::isfinite(x)) throw InputError(fileMessage(where, std::string("attribute '") + name + "' is not finite"));
        out[std::size_t(a)] = x;
    }
    return true;
}

}  // namespace

Hdf5Volume openHdf5Volume(const std::string& file, const std::string& datasetPath) {
    h5::Silence quiet;
    Hdf5Volume out;
    std::string name = datasetPath;
    if (name.empty() || name == "/")
        throw InputError(fileMessage(file, "no dataset named after ':' (use FILE.h5:/path/to/dataset)"));
    if (name[0] != '/') name = "/" + name;
    const std::string where = file + ":" + name;
    out.file = h5::File::openChecked(file);
    const h5::File& f = out.file;
    if (!h5::hasLink(f.id(), name))
        throw InputError(fileMessage(file, "no dataset '" + name + "' (" + listDatasets(f.id()) + ")"));
    H5O_info_t info;
    if (H5Oget_info_by_name(f.id(), name.c_str(), &info, H5P_DEFAULT) < 0 || info.type != H5O_TYPE_DATASET)
        throw InputError(fileMessage(file, "'" + name + "' is not a dataset (" + listDatasets(f.id()) + ")"));
    out.dataset = h5::Handle(H5Dopen2(f.id(), name.c_str(), H5P_DEFAULT), h5::Handle::DatasetK);
    const h5::Handle& ds = out.dataset;
    if (!ds.valid()) throw InputError(fileMessage(file, "cannot open dataset '" + name + "' (corrupt?)"));

    h5::Handle type(H5Dget_type(ds.id()), h5::Handle::DatatypeK);
    const H5T_class_t cls = H5Tget_class(type.id());
    if (cls != H5T_INTEGER && cls != H5T_FLOAT)
        throw InputError(fileMessage(where, "not a numeric dataset (integer or floating-point values needed)"));
    h5::Handle space(H5Dget_space(ds.id()), h5::Handle::DataspaceK);
    const int rank = H5Sget_simple_extent_ndims(space.id());
    if (rank < 1 || rank > 3)
        throw InputError(fileMessage(where, "rank " + std::to_string(rank) + "; a volume needs rank 1 to 3 in C order (nz, ny, nx)"));
    std::vector<hsize_t> shape(static_cast<std::size_t>(rank));
    H5Sget_simple_extent_dims(space.id(), shape.data(), nullptr);

    Volume& v = out.header;
    out.where = where;
    out.rank = rank;
    std::array<std::int64_t, 3> dims{1, 1, 1};
    for (int a = 0; a < rank; ++a) {
        const hsize_t n = shape[std::size_t(rank - 1 - a)];  // the last axis is x
        if (n == 0) throw InputError(fileMessage(where, std::string("zero-size axis ") + char('x' + a)));
        if (n > hsize_t(1) << 30) throw InputError(fileMessage(where, std::string("axis ") + char('x' + a) + " is too large"));
        dims[std::size_t(a)] = std::int64_t(n);
        v.dims[std::size_t(a)] = int(n);
    }
    v.dtype = typeName(type.id());
    const auto slash = name.find_last_of('/');
    v.name = name.substr(slash + 1);
    readGeometry(where, ds.id(), "origin", rank, v.origin);
    if (readGeometry(where, ds.id(), "spacing", rank, v.spacing))
        for (int a = 0; a < rank; ++a)
            if (!(v.spacing[std::size_t(a)] > 0)) throw InputError(fileMessage(where, "attribute 'spacing' must be positive"));
    checkGeometry(where, dims, v.origin, v.spacing);
    h5::checkDatasetStorage(where, ds.id(), name, std::uint64_t(v.count()));

    return out;
}

Volume readHdf5Dataset(const std::string& file, const std::string& datasetPath) {
    h5::Silence quiet;
    Hdf5Volume h = openHdf5Volume(file, datasetPath);
    Volume v = std::move(h.header);
    const std::string& where = h.where;
    const h5::Handle& ds = h.dataset;
    v.values.resize(std::size_t(v.count()));
    if (H5Dread(ds.id(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.values.data()) < 0)
        throw InputError(fileMessage(where, "cannot read the values (truncated or corrupt file, or a compression filter "
                                            "this HDF5 lacks)"));
    checkFinite(where, v);
    return v;
}

}  // namespace wavamr::detail
