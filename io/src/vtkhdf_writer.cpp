// VTKHDF 1.0 UnstructuredGrid writer (vtkhdf.h, layout in docs/formats.md).
#include <hdf5.h>

#include <algorithm>
#include <numeric>
#include <vector>

#include "hdf5_util.h"
#include "vtkhdf_part.h"
#include "wavamr/error.h"
#include "wavamr/atomic_file.h"
#include "wavamr/io/vtkhdf.h"

namespace wavamr {

namespace {

constexpr H5Z_filter_t kLz4Filter = 32004;  // HDF5's registered id of the LZ4 filter

}  // namespace

bool vtkHdfLz4Available() {
    h5::Silence quiet;
    if (H5Zfilter_avail(kLz4Filter) <= 0) return false;
    unsigned int flags = 0;
    if (H5Zget_filter_info(kLz4Filter, &flags) < 0) return false;
    return (flags & H5Z_FILTER_CONFIG_ENCODE_ENABLED) != 0;
}

void checkVtkHdfCompression(const std::string& path, VtkCompression compression) {
    if (compression == VtkCompression::Lz4 && !vtkHdfLz4Available())
        throw InputError(fileMessage(path, "--compression lz4 needs HDF5's LZ4 filter plugin (Debian: hdf5-filter-plugin); use zlib or none"));
}

bool isVtkHdfPath(const std::string& path) { return extensionOf(path) == ".vtkhdf"; }

namespace detail {

VtkHdfLayout VtkHdfLayout::single(const CellMesh& mesh) {
    VtkHdfLayout l;
    l.nodes = {mesh.nodeCount()};
    l.cells = {mesh.cellCount()};
    l.ids = {mesh.cellCount() * mesh.nodesPerCell};
    l.wideIds = mesh.wideIds();
    l.fieldName = mesh.fieldName;
    return l;
}

std::string vtkHdfFieldDatasetName(const std::string& fieldName) {
    std::string n = fieldName.empty() ? std::string("u") : fieldName;
    std::replace(n.begin(), n.end(), '/', '_');
    if (n == ".") n = "u";
    if (n == "level") n += "_field";
    return n;
}

namespace {

/// The file being written, its path for messages, and the running progress.
struct Writer {
    hid_t file;
    hid_t dxpl;
    const std::string& path;
    const VtkHdfWriteOptions& options;
    std::int64_t totalRows = 0, doneRows = 0;

    void check(herr_t status, const std::string& what) const {
        if (status < 0) throw RuntimeError(fileMessage(path, "HDF5 failed to write " + what + h5::causeSuffix()));
    }
    hid_t checkId(hid_t id, const std::string& what) const {
        if (id < 0) throw RuntimeError(fileMessage(path, "HDF5 failed to create " + what + h5::causeSuffix()));
        return id;
    }
    void advance(std::int64_t rows) {
        doneRows += rows;
        if (options.progress && totalRows > 0 && options.progress(100.0 * double(doneRows) / double(totalRows)))
            throw RuntimeError(fileMessage(path, "interrupted (stopped while writing)"));
    }

    h5::Handle group(hid_t loc, const char* name) const {
        h5::Handle gcpl(H5Pcreate(H5P_GROUP_CREATE), h5::Handle::PlistK);
        H5Pset_obj_track_times(gcpl.id(), 0);
        return h5::Handle(checkId(H5Gcreate2(loc, name, H5P_DEFAULT, gcpl.id(), H5P_DEFAULT), std::string("group ") + name),
                          h5::Handle::GroupK);
    }

    /// A dataset of @p rows x @p cols (cols 0: one-dimensional) of file type @p type,
    /// chunked and filtered when compressed.
    h5::Handle dataset(hid_t loc, const std::string& name, hid_t type, std::int64_t rows, int cols, bool compress) const {
        const int rank = cols > 0 ? 2 : 1;
        const hsize_t dims[2] = {hsize_t(rows), hsize_t(cols > 0 ? cols : 1)};
        h5::Handle space(checkId(H5Screate_simple(rank, dims, nullptr), "the dataspace of " + name), h5::Handle::DataspaceK);
        h5::Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), h5::Handle::PlistK);
        H5Pset_obj_track_times(dcpl.id(), 0);  // same input, same bytes
        if (compress && options.compression != VtkCompression::None && rows > 0) {
            const hsize_t chunk[2] = {hsize_t(std::min<std::int64_t>(rows, std::max<std::int64_t>(1, options.chunkElements))), dims[1]};
            check(H5Pset_chunk(dcpl.id(), rank, chunk), "the chunk layout of " + name);
            check(H5Pset_shuffle(dcpl.id()), "the shuffle filter of " + name);
            if (options.compression == VtkCompression::Zlib)
                check(H5Pset_deflate(dcpl.id(), unsigned(std::clamp(options.compressionLevel, 1, 9))), "the deflate filter of " + name);
            else
                check(H5Pset_filter(dcpl.id(), kLz4Filter, H5Z_FLAG_MANDATORY, 0, nullptr), "the LZ4 filter of " + name);
        }
        return h5::Handle(checkId(H5Dcreate2(loc, name.c_str(), type, space.id(), H5P_DEFAULT, dcpl.id(), H5P_DEFAULT), "dataset " + name),
                          h5::Handle::DatasetK);
    }

    /// Writes rows [@p first, @p first + @p rows) of @p ds from @p data (memory type
    /// @p memType, @p cols values a row, cols 0: one-dimensional). Empty selections
    /// still take part, so that every rank of a collective write calls alike.
    void rows(hid_t ds, hid_t memType, std::int64_t first, std::int64_t rows, int cols, const void* data, const std::string& name) {
        const int rank = cols > 0 ? 2 : 1;
        h5::Handle fileSpace(checkId(H5Dget_space(ds), "the dataspace of " + name), h5::Handle::DataspaceK);
        const hsize_t start[2] = {hsize_t(first), 0};
        const hsize_t count[2] = {hsize_t(rows), hsize_t(cols > 0 ? cols : 1)};
        const hsize_t memDims[2] = {hsize_t(std::max<std::int64_t>(rows, 1)), count[1]};
        h5::Handle memSpace(checkId(H5Screate_simple(rank, memDims, nullptr), "a memory dataspace"), h5::Handle::DataspaceK);
        static const double dummy[3] = {0, 0, 0};
        if (rows > 0) {
            check(H5Sselect_hyperslab(fileSpace.id(), H5S_SELECT_SET, start, nullptr, count, nullptr), name + " (selection)");
        } else {
            H5Sselect_none(fileSpace.id());
            H5Sselect_none(memSpace.id());
            data = dummy;
        }
        check(H5Dwrite(ds, memType, memSpace.id(), fileSpace.id(), dxpl, data), name);
        advance(rows);
    }
};

std::int64_t sumBefore(const std::vector<std::int64_t>& v, int part) {
    return std::accumulate(v.begin(), v.begin() + part, std::int64_t(0));
}
std::int64_t sumAll(const std::vector<std::int64_t>& v) { return std::accumulate(v.begin(), v.end(), std::int64_t(0)); }
std::int64_t maxOf(const std::vector<std::int64_t>& v) { return v.empty() ? 0 : *std::max_element(v.begin(), v.end()); }

/// Rows of a big array written in batches of kVtkHdfBatch; every partition makes
/// as many calls as the largest one (collective writes must match).
template <class Fill>
void batched(Writer& w, hid_t ds, hid_t memType, std::int64_t first, std::int64_t rows, std::int64_t maxRows, int cols,
             const std::string& name, Fill fill) {
    const std::int64_t batches = (maxRows + kVtkHdfBatch - 1) / kVtkHdfBatch;
    for (std::int64_t b = 0; b < std::max<std::int64_t>(batches, 1); ++b) {
        const std::int64_t lo = std::min(rows, b * kVtkHdfBatch), hi = std::min(rows, lo + kVtkHdfBatch);
        w.rows(ds, memType, first + lo, hi - lo, cols, hi > lo ? fill(lo, hi) : nullptr, name);
    }
}

}  // namespace

void writeVtkHdfPartition(hid_t file, const CellMesh& mesh, const VtkHdfLayout& L, const VtkHdfWriteOptions& o, hid_t dxpl,
                          const std::string& path) {
    Writer w{file, dxpl, path, o};
    const int parts = int(L.nodes.size()), p = L.part;
    const std::int64_t nodes = mesh.nodeCount(), cells = mesh.cellCount(), ids = cells * mesh.nodesPerCell;
    if (L.nodes[std::size_t(p)] != nodes || L.cells[std::size_t(p)] != cells || L.ids[std::size_t(p)] != ids || L.wideIds != mesh.wideIds())
        throw RuntimeError(fileMessage(path, "internal error: the VTKHDF partition does not match its layout"));
    const std::int64_t nodeOff = sumBefore(L.nodes, p), cellOff = sumBefore(L.cells, p), idOff = sumBefore(L.ids, p);
    const std::int64_t offOff = cellOff + p;  // each partition's Offsets has cells + 1 entries
    const std::int64_t allNodes = sumAll(L.nodes), allCells = sumAll(L.cells), allIds = sumAll(L.ids);
    const std::int64_t maxNodes = maxOf(L.nodes), maxCells = maxOf(L.cells), maxIds = maxOf(L.ids);
    w.totalRows = 3 + nodes * 3 + ids + (cells + 1) + cells + nodes * 2 + cells;

    h5::Handle root = w.group(file, "VTKHDF");
    {
        const long long version[2] = {1, 0};
        const hsize_t two = 2;
        h5::Handle space(H5Screate_simple(1, &two, nullptr), h5::Handle::DataspaceK);
        h5::Handle attr(w.checkId(H5Acreate2(root.id(), "Version", H5T_STD_I64LE, space.id(), H5P_DEFAULT, H5P_DEFAULT), "attribute Version"),
                        h5::Handle::AttributeK);
        w.check(H5Awrite(attr.id(), H5T_NATIVE_LLONG, version), "attribute Version");
        h5::writeAttr(root.id(), "Type", std::string("UnstructuredGrid"));
    }

    // Counts per partition: each writes its own entry.
    const hid_t idFile = L.wideIds ? H5T_STD_I64LE : H5T_STD_I32LE;
    const hid_t idMem = L.wideIds ? H5T_NATIVE_LLONG : H5T_NATIVE_INT32;
    const struct { const char* name; std::int64_t value; } counts[] = {
        {"NumberOfPoints", nodes}, {"NumberOfCells", cells}, {"NumberOfConnectivityIds", ids}};
    for (const auto& c : counts) {
        h5::Handle ds = w.dataset(root.id(), c.name, H5T_STD_I64LE, parts, 0, false);
        const long long v = c.value;
        w.rows(ds.id(), H5T_NATIVE_LLONG, p, 1, 0, &v, c.name);
    }

    {
        h5::Handle ds = w.dataset(root.id(), "Points", H5T_IEEE_F32LE, allNodes, 3, true);
        batched(w, ds.id(), H5T_NATIVE_FLOAT, nodeOff, nodes, maxNodes, 3, "Points",
                [&](std::int64_t lo, std::int64_t) { return static_cast<const void*>(mesh.points.data() + 3 * lo); });
    }
    {
        h5::Handle ds = w.dataset(root.id(), "Connectivity", idFile, allIds, 0, true);
        batched(w, ds.id(), idMem, idOff, ids, maxIds, 0, "Connectivity", [&](std::int64_t lo, std::int64_t) {
            return L.wideIds ? static_cast<const void*>(mesh.conn64.data() + lo) : static_cast<const void*>(mesh.conn32.data() + lo);
        });
    }
    {
        h5::Handle ds = w.dataset(root.id(), "Offsets", idFile, allCells + parts, 0, true);
        std::vector<long long> off64;
        std::vector<std::int32_t> off32;
        const int npc = mesh.nodesPerCell;
        batched(w, ds.id(), idMem, offOff, cells + 1, maxCells + 1, 0, "Offsets", [&](std::int64_t lo, std::int64_t hi) {
            if (L.wideIds) {
                off64.resize(std::size_t(hi - lo));
                for (std::int64_t c = lo; c < hi; ++c) off64[std::size_t(c - lo)] = c * npc;
                return static_cast<const void*>(off64.data());
            }
            off32.resize(std::size_t(hi - lo));
            for (std::int64_t c = lo; c < hi; ++c) off32[std::size_t(c - lo)] = std::int32_t(c * npc);
            return static_cast<const void*>(off32.data());
        });
    }
    {
        h5::Handle ds = w.dataset(root.id(), "Types", H5T_STD_U8LE, allCells, 0, true);
        std::vector<std::uint8_t> types;
        batched(w, ds.id(), H5T_NATIVE_UINT8, cellOff, cells, maxCells, 0, "Types", [&](std::int64_t lo, std::int64_t hi) {
            types.assign(std::size_t(hi - lo), std::uint8_t(mesh.cellType));
            return static_cast<const void*>(types.data());
        });
    }
    {
        h5::Handle pd = w.group(root.id(), "PointData");
        const std::string fieldName = vtkHdfFieldDatasetName(L.fieldName);
        h5::Handle values = w.dataset(pd.id(), fieldName, H5T_IEEE_F64LE, allNodes, 0, true);
        batched(w, values.id(), H5T_NATIVE_DOUBLE, nodeOff, nodes, maxNodes, 0, "PointData/" + fieldName,
                [&](std::int64_t lo, std::int64_t) { return static_cast<const void*>(mesh.values.data() + lo); });
        h5::Handle level = w.dataset(pd.id(), "level", H5T_STD_U8LE, allNodes, 0, true);
        batched(w, level.id(), H5T_NATIVE_UINT8, nodeOff, nodes, maxNodes, 0, "PointData/level",
                [&](std::int64_t lo, std::int64_t) { return static_cast<const void*>(mesh.nodeLevel.data() + lo); });
    }
    {
        h5::Handle cd = w.group(root.id(), "CellData");
        h5::Handle level = w.dataset(cd.id(), "level", H5T_STD_U8LE, allCells, 0, true);
        batched(w, level.id(), H5T_NATIVE_UINT8, cellOff, cells, maxCells, 0, "CellData/level",
                [&](std::int64_t lo, std::int64_t) { return static_cast<const void*>(mesh.cellLevel.data() + lo); });
    }
}

}  // namespace detail

std::int64_t vtkHdfWriteWorkBytes(std::int64_t cells, bool wideIds, const VtkHdfWriteOptions& o) {
    const std::int64_t batch = std::min<std::int64_t>(cells + 1, detail::kVtkHdfBatch);
    std::int64_t bytes = batch * (wideIds ? 8 : 4) + batch;  // Offsets and Types batches
    // HDF5's chunk cache (1 MiB a dataset, one open at a time) and the filter's
    // in and out buffers of the largest chunk (Points: 12 bytes a row).
    if (o.compression != VtkCompression::None) bytes += (1 << 20) + 3 * std::max<std::int64_t>(1, o.chunkElements) * 12;
    return bytes + (2 << 20);  // HDF5's metadata cache
}

void writeVtkHdfMesh(const std::string& path, const CellMesh& mesh, const VtkHdfWriteOptions& options) {
    checkVtkHdfCompression(path, options.compression);
    AtomicOutput out(path);
    // The shared HDF5 write: every status checked up to the close, the cause named.
    h5::writeFile(out.tempPath(), path, [&](hid_t file) {
        detail::writeVtkHdfPartition(file, mesh, detail::VtkHdfLayout::single(mesh), options, H5P_DEFAULT, path);
    });
    out.commit();
}

}  // namespace wavamr
