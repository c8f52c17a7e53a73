#include "hdf5_util.h"

#include "input_checks.h"
#include "wavamr/error.h"

namespace wavamr::h5 {

namespace {
template <class T> hid_t nativeType();
template <> hid_t nativeType<int>() { return H5T_NATIVE_INT; }
template <> hid_t nativeType<double>() { return H5T_NATIVE_DOUBLE; }
template <> hid_t nativeType<float>() { return H5T_NATIVE_FLOAT; }
template <> hid_t nativeType<std::int64_t>() { return H5T_NATIVE_INT64; }
template <> hid_t nativeType<std::uint64_t>() { return H5T_NATIVE_UINT64; }
template <> hid_t nativeType<std::uint8_t>() { return H5T_NATIVE_UINT8; }
}  // namespace

namespace {
// HDF5's atexit handler closes the files still open; one whose write failed
// (disk full) cannot be closed, and closing it again at exit crashes in
// H5F__close_cb (HDF5 1.10). Every file wavamr writes is closed, or given up
// after a failure, before exit, so the handler is not wanted. Effective only
// before the first HDF5 call: hence a static initialiser of this library.
const int kNoAtexit = (H5dont_atexit(), 0);
}  // namespace

Silence::Silence() {
    (void)kNoAtexit;
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}
Silence::~Silence() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }

Handle& Handle::operator=(Handle&& o) noexcept {
    if (this != &o) {
        close();
        id_ = o.id_;
        kind_ = o.kind_;
        o.id_ = -1;
    }
    return *this;
}

void Handle::closeChecked(const std::string& what) {
    if (id_ < 0) return;
    const hid_t id = release();
    herr_t st = 0;
    switch (kind_) {
        case FileK: st = H5Fclose(id); break;
        case GroupK: st = H5Gclose(id); break;
        case DatasetK: st = H5Dclose(id); break;
        case DataspaceK: st = H5Sclose(id); break;
        case DatatypeK: st = H5Tclose(id); break;
        case AttributeK: st = H5Aclose(id); break;
        case PlistK: st = H5Pclose(id); break;
    }
    if (st < 0) throw RuntimeError("cannot write " + what + causeSuffix());
}

void Handle::close() {
    if (id_ < 0) return;
    switch (kind_) {
        case FileK: H5Fclose(id_); break;
        case GroupK: H5Gclose(id_); break;
        case DatasetK: H5Dclose(id_); break;
        case DataspaceK: H5Sclose(id_); break;
        case DatatypeK: H5Tclose(id_); break;
        case AttributeK: H5Aclose(id_); break;
        case PlistK: H5Pclose(id_); break;
    }
    id_ = -1;
}

namespace {
herr_t collectCause(unsigned, const H5E_error2_t* e, void* data) {
    auto* out = static_cast<std::pair<std::string, std::string>*>(data);
    const std::string desc = e->desc ? e->desc : "";
    // The sec2 driver: "... errno = 28, error message = 'No space left on device', ..."
    const std::string tag = "error message = '";
    const auto at = desc.find(tag);
    if (at != std::string::npos && out->first.empty()) {
        const auto end = desc.find('\'', at + tag.size());
        out->first = desc.substr(at + tag.size(), end == std::string::npos ? std::string::npos : end - at - tag.size());
    }
    if (!desc.empty() && out->second.empty()) out->second = desc;  // walked upward: the innermost first
    return 0;
}
}  // namespace

std::string errorCause() {
    std::pair<std::string, std::string> found;
    H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, collectCause, &found);
    return !found.first.empty() ? found.first : found.second;
}

std::string causeSuffix() {
    const std::string c = errorCause();
    return c.empty() ? std::string() : ": " + c;
}

std::string withFile(const std::string& shownAs, const std::string& message) {
    return message.compare(0, shownAs.size() + 1, shownAs + ":") == 0 ? message : fileMessage(shownAs, message);
}

File File::create(const std::string& path) {
    File f;
    Handle fapl(H5Pcreate(H5P_FILE_ACCESS), Handle::PlistK);
    // Semi: closing the file with objects still open fails instead of leaving
    // it open behind our back; finish() closes every object first.
    H5Pset_fclose_degree(fapl.id(), H5F_CLOSE_SEMI);
    f.h_ = Handle(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.id()), Handle::FileK);
    if (!f.h_.valid()) throw RuntimeError(fileMessage(path, "cannot create the HDF5 file" + causeSuffix()));
    return f;
}

void File::finish(const std::string& shownAs) {
    if (!h_.valid()) return;
    const hid_t id = h_.id();
    if (H5Fflush(id, H5F_SCOPE_GLOBAL) < 0) {
        const std::string cause = causeSuffix();
        h_.close();
        throw RuntimeError(fileMessage(shownAs, "cannot write the file (HDF5 flush failed)" + cause));
    }
    h_.release();  // closed here with its status checked
    if (H5Fclose(id) < 0) throw RuntimeError(fileMessage(shownAs, "cannot write the file (HDF5 close failed)" + causeSuffix()));
}

File File::open(const std::string& path) {
    File f;
    f.h_ = Handle(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), Handle::FileK);
    if (!f.h_.valid()) throw InputError(fileMessage(path, "cannot open as HDF5"));
    return f;
}

File File::openChecked(const std::string& path) {
    Silence quiet;
    detail::requireRegularFile(path);  // stat, not open: a FIFO would block
    if (H5Fis_hdf5(path.c_str()) <= 0) throw InputError(fileMessage(path, "not an HDF5 file (or truncated)"));
    File f;
    f.h_ = Handle(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), Handle::FileK);
    if (!f.h_.valid()) throw InputError(fileMessage(path, "cannot open the HDF5 file (corrupt or truncated)"));
    return f;
}

bool hasAttr(hid_t obj, const char* name) { return H5Aexists(obj, name) > 0; }

bool hasLink(hid_t loc, const std::string& path) {
    // Check each component so that a missing intermediate group is not an error.
    std::size_t pos = 0;
    while (true) {
        pos = path.find('/', pos + 1);
        const std::string part = path.substr(0, pos);
        if (!part.empty() && part != "/" && H5Lexists(loc, part.c_str(), H5P_DEFAULT) <= 0) return false;
        if (pos == std::string::npos) return true;
    }
}

namespace {
void writeAttrRaw(hid_t obj, const char* name, hid_t type, const void* data, hsize_t n, bool scalar) {
    Handle space(scalar ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &n, nullptr), Handle::DataspaceK);
    Handle attr(H5Acreate2(obj, name, type, space.id(), H5P_DEFAULT, H5P_DEFAULT), Handle::AttributeK);
    if (!space.valid() || !attr.valid() || H5Awrite(attr.id(), type, data) < 0)
        throw RuntimeError(std::string("cannot write HDF5 attribute ") + name + causeSuffix());
    attr.closeChecked(std::string("HDF5 attribute ") + name);
}
}  // namespace

void writeAttr(hid_t obj, const char* name, int v) { writeAttrRaw(obj, name, H5T_NATIVE_INT, &v, 1, true); }
void writeAttr(hid_t obj, const char* name, std::int64_t v) { writeAttrRaw(obj, name, H5T_NATIVE_INT64, &v, 1, true); }
void writeAttr(hid_t obj, const char* name, double v) { writeAttrRaw(obj, name, H5T_NATIVE_DOUBLE, &v, 1, true); }
void writeAttr(hid_t obj, const char* name, const std::vector<int>& v) {
    writeAttrRaw(obj, name, H5T_NATIVE_INT, v.data(), v.size(), false);
}
void writeAttr(hid_t obj, const char* name, const std::vector<double>& v) {
    writeAttrRaw(obj, name, H5T_NATIVE_DOUBLE, v.data(), v.size(), false);
}
void writeAttr(hid_t obj, const char* name, const std::vector<std::int64_t>& v) {
    writeAttrRaw(obj, name, H5T_NATIVE_INT64, v.data(), v.size(), false);
}
void writeAttr(hid_t obj, const char* name, const std::string& v) {
    Handle type(H5Tcopy(H5T_C_S1), Handle::DatatypeK);
    H5Tset_size(type.id(), v.empty() ? 1 : v.size());
    H5Tset_strpad(type.id(), H5T_STR_NULLTERM);
    const std::string data = v.empty() ? std::string(1, '\0') : v;
    writeAttrRaw(obj, name, type.id(), data.data(), 1, true);
}

namespace {
Handle openAttr(const std::string& file, hid_t obj, const char* name) {
    Handle a(H5Aopen(obj, name, H5P_DEFAULT), Handle::AttributeK);
    if (!a.valid()) throw InputError(fileMessage(file, std::string("missing attribute '") + name + "'"));
    return a;
}
}  // namespace

template <class T>
T readAttr(const std::string& file, hid_t obj, const char* name) {
    Handle a = openAttr(file, obj, name);
    Handle space(H5Aget_space(a.id()), Handle::DataspaceK);
    const hssize_t n = H5Sget_simple_extent_npoints(space.id());
    if (n != 1) throw InputError(fileMessage(file, std::string("attribute '") + name + "' is not a single value"));
    Handle type(H5Aget_type(a.id()), Handle::DatatypeK);
    const H5T_class_t cls = H5Tget_class(type.id());
    if (cls != H5T_INTEGER && cls != H5T_FLOAT)
        throw InputError(fileMessage(file, std::string("attribute '") + name + "' is not a number"));
    T v{};
    if (H5Aread(a.id(), nativeType<T>(), &v) < 0)
        throw InputError(fileMessage(file, std::string("cannot read attribute '") + name + "'"));
    return v;
}
template int readAttr<int>(const std::string&, hid_t, const char*);
template double readAttr<double>(const std::string&, hid_t, const char*);
template std::int64_t readAttr<std::int64_t>(const std::string&, hid_t, const char*);

std::string readStringAttr(const std::string& file, hid_t obj, const char* name) {
    Handle a = openAttr(file, obj, name);
    {
        // H5Aread writes every element: a string array would overrun one string's room.
        Handle space(H5Aget_space(a.id()), Handle::DataspaceK);
        if (H5Sget_simple_extent_npoints(space.id()) != 1)
            throw InputError(fileMessage(file, std::string("attribute '") + name + "' is not a single string"));
    }
    Handle type(H5Aget_type(a.id()), Handle::DatatypeK);
    if (H5Tget_class(type.id()) != H5T_STRING)
        throw InputError(fileMessage(file, std::string("attribute '") + name + "' is not a string"));
    if (H5Tis_variable_str(type.id()) > 0) {
        Handle mem(H5Tcopy(H5T_C_S1), Handle::DatatypeK);
        H5Tset_size(mem.id(), H5T_VARIABLE);
        char* s = nullptr;
        if (H5Aread(a.id(), mem.id(), &s) < 0) throw InputError(fileMessage(file, std::string("cannot read attribute '") + name + "'"));
        std::string out = s ? s : "";
        H5free_memory(s);
        return out;
    }
    const std::size_t n = H5Tget_size(type.id());
    std::string s(n, '\0');
    if (H5Aread(a.id(), type.id(), s.data()) < 0) throw InputError(fileMessage(file, std::string("cannot read attribute '") + name + "'"));
    const auto end = s.find('\0');
    if (end != std::string::npos) s.resize(end);
    return s;
}

template <class T>
std::vector<T> readVectorAttr(const std::string& file, hid_t obj, const char* name, std::size_t expected) {
    Handle a = openAttr(file, obj, name);
    Handle space(H5Aget_space(a.id()), Handle::DataspaceK);
    const hssize_t n = H5Sget_simple_extent_npoints(space.id());
    if (n < 0 || n > (1 << 20) || (expected && std::size_t(n) != expected))
        throw InputError(fileMessage(file, std::string("attribute '") + name + "' has " + std::to_string(n) +
                                               " values, expected " + std::to_string(expected)));
    std::vector<T> v(static_cast<std::size_t>(n));
    if (H5Aread(a.id(), nativeType<T>(), v.data()) < 0)
        throw InputError(fileMessage(file, std::string("cannot read attribute '") + name + "'"));
    return v;
}
template std::vector<int> readVectorAttr<int>(const std::string&, hid_t, const char*, std::size_t);
template std::vector<double> readVectorAttr<double>(const std::string&, hid_t, const char*, std::size_t);
template std::vector<std::int64_t> readVectorAttr<std::int64_t>(const std::string&, hid_t, const char*, std::size_t);

template <class T>
void writeDataset(hid_t loc, const char* name, const std::vector<T>& data, const std::vector<hsize_t>& shape) {
    hsize_t total = 1;
    for (hsize_t s : shape) total *= s;
    if (total != data.size()) throw RuntimeError(std::string("dataset ") + name + ": shape does not match the data");
    Handle space(H5Screate_simple(int(shape.size()), shape.data(), nullptr), Handle::DataspaceK);
    Handle plist(H5Pcreate(H5P_DATASET_CREATE), Handle::PlistK);
    H5Pset_obj_track_times(plist.id(), 0);  // no modification time in the header: same input, same bytes
    // Bytes are coded streams already (zstd frames): no filter on them.
    if (shape.size() == 1 && total >= 4096 && sizeof(T) > 1) {
        const hsize_t chunk = std::min<hsize_t>(total, 1 << 16);
        H5Pset_chunk(plist.id(), 1, &chunk);
        H5Pset_shuffle(plist.id());
        H5Pset_deflate(plist.id(), 4);
    }
    Handle ds(H5Dcreate2(loc, name, nativeType<T>(), space.id(), H5P_DEFAULT, plist.id(), H5P_DEFAULT), Handle::DatasetK);
    if (!ds.valid() || (total > 0 && H5Dwrite(ds.id(), nativeType<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0))
        throw RuntimeError(std::string("cannot write HDF5 dataset ") + name + causeSuffix());
    ds.closeChecked(std::string("HDF5 dataset ") + name);
}
template void writeDataset<double>(hid_t, const char*, const std::vector<double>&, const std::vector<hsize_t>&);
template void writeDataset<float>(hid_t, const char*, const std::vector<float>&, const std::vector<hsize_t>&);
template void writeDataset<int>(hid_t, const char*, const std::vector<int>&, const std::vector<hsize_t>&);
template void writeDataset<std::int64_t>(hid_t, const char*, const std::vector<std::int64_t>&, const std::vector<hsize_t>&);
template void writeDataset<std::uint64_t>(hid_t, const char*, const std::vector<std::uint64_t>&, const std::vector<hsize_t>&);
template void writeDataset<std::uint8_t>(hid_t, const char*, const std::vector<std::uint8_t>&, const std::vector<hsize_t>&);

void checkDatasetStorage(const std::string& file, hid_t ds, const std::string& name, std::uint64_t count) {
    if (count > (std::uint64_t(1) << 40))
        throw InputError(fileMessage(file, "dataset '" + name + "' declares " + std::to_string(count) + " values (at most 2^40)"));
    if (count == 0) return;
    Handle type(H5Dget_type(ds), Handle::DatatypeK);
    const std::size_t width = type.valid() ? H5Tget_size(type.id()) : 0;
    if (width == 0 || width > 64) throw InputError(fileMessage(file, "dataset '" + name + "' has an unreadable type"));
    Handle dcpl(H5Dget_create_plist(ds), Handle::PlistK);
    if (!dcpl.valid()) throw InputError(fileMessage(file, "dataset '" + name + "' has no readable layout"));
    const H5D_layout_t layout = H5Pget_layout(dcpl.id());
    if (layout == H5D_COMPACT) return;  // held in the object header, already read
    const int filters = layout == H5D_CHUNKED ? H5Pget_nfilters(dcpl.id()) : 0;
    const long double need = (long double)count * (long double)width;
    const long double stored = (long double)H5Dget_storage_size(ds);
    const long double ratio = filters > 0 ? 1100.0L : 1.0L;
    if (stored * ratio < need)
        throw InputError(fileMessage(file, "dataset '" + name + "' declares " + std::to_string(count) + " values (" +
                                               std::to_string(std::uint64_t(need)) + " bytes) but the file stores " +
                                               std::to_string(std::uint64_t(stored)) + " bytes for it (truncated or corrupt)"));
}

std::vector<hsize_t> datasetShape(const std::string& file, hid_t loc, const std::string& name) {
    if (!hasLink(loc, name)) throw InputError(fileMessage(file, "missing dataset '" + name + "'"));
    Handle ds(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), Handle::DatasetK);
    if (!ds.valid()) throw InputError(fileMessage(file, "'" + name + "' is not a readable dataset"));
    Handle space(H5Dget_space(ds.id()), Handle::DataspaceK);
    const int rank = space.valid() ? H5Sget_simple_extent_ndims(space.id()) : -1;
    if (rank < 0 || rank > 32) throw InputError(fileMessage(file, "dataset '" + name + "' has no readable shape"));
    std::vector<hsize_t> dims(std::size_t(rank), 0);
    if (rank > 0 && H5Sget_simple_extent_dims(space.id(), dims.data(), nullptr) < 0)
        throw InputError(fileMessage(file, "dataset '" + name + "' has no readable shape"));
    return dims;
}

namespace {
std::string shapeText(const std::vector<hsize_t>& s) {
    std::string t = "(";
    for (std::size_t i = 0; i < s.size(); ++i) t += (i ? ", " : "") + std::to_string(s[i]);
    return t + ")";
}
}  // namespace

template <class T>
std::vector<T> readDataset(const std::string& file, hid_t loc, const std::string& name, std::vector<hsize_t>* shape,
                           const std::vector<hsize_t>* expected) {
    const std::vector<hsize_t> dims = datasetShape(file, loc, name);
    if (expected && dims != *expected)
        throw InputError(fileMessage(file, "dataset '" + name + "' has shape " + shapeText(dims) + ", expected " + shapeText(*expected)));
    Handle ds(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), Handle::DatasetK);
    if (!ds.valid()) throw InputError(fileMessage(file, "'" + name + "' is not a readable dataset"));
    std::uint64_t total = 1;
    for (hsize_t d : dims)
        if (__builtin_mul_overflow(total, std::uint64_t(d), &total))
            throw InputError(fileMessage(file, "dataset '" + name + "' has a shape whose size overflows 64 bits"));
    Handle type(H5Dget_type(ds.id()), Handle::DatatypeK);
    const H5T_class_t cls = H5Tget_class(type.id());
    if (cls != H5T_INTEGER && cls != H5T_FLOAT)
        throw InputError(fileMessage(file, "dataset '" + name + "' is not numeric"));
    checkDatasetStorage(file, ds.id(), name, total);
    std::vector<T> v(static_cast<std::size_t>(total));
    if (total > 0 && H5Dread(ds.id(), nativeType<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0)
        throw InputError(fileMessage(file, "cannot read dataset '" + name + "' (corrupt or truncated)"));
    if (shape) *shape = dims;
    return v;
}
template std::vector<double> readDataset<double>(const std::string&, hid_t, const std::string&, std::vector<hsize_t>*,
                                                    const std::vector<hsize_t>*);
template std::vector<float> readDataset<float>(const std::string&, hid_t, const std::string&, std::vector<hsize_t>*,
                                                    const std::vector<hsize_t>*);
template std::vector<int> readDataset<int>(const std::string&, hid_t, const std::string&, std::vector<hsize_t>*,
                                                    const std::vector<hsize_t>*);
template std::vector<std::int64_t> readDataset<std::int64_t>(const std::string&, hid_t, const std::string&, std::vector<hsize_t>*,
                                                    const std::vector<hsize_t>*);
template std::vector<std::uint64_t> readDataset<std::uint64_t>(const std::string&, hid_t, const std::string&, std::vector<hsize_t>*,
                                                    const std::vector<hsize_t>*);
template std::vector<std::uint8_t> readDataset<std::uint8_t>(const std::string&, hid_t, const std::string&, std::vector<hsize_t>*,
                                                    const std::vector<hsize_t>*);

}  // namespace wavamr::h5
