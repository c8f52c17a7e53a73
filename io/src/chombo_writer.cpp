// Chombo HDF5 writer. The layout is the one yt 4.1 and VisIt read: root
// attributes num_levels, num_components, iteration, max_level (int32), time
// (float64), component_N (fixed-length strings: yt fails on variable-length
// ones), filetype; group Chombo_global (SpaceDim, testReal); per level_L the
// attributes dx, dt, time, ref_ratio, prob_domain (compound of int32) and the
// datasets boxes, data:datatype=0, data:offsets=0 (always written: without it
// yt uses level 0's boxes everywhere), Processors, and data_attributes.
#include "wavamr/io/chombo.h"

#include <hdf5.h>

#include "hdf5_util.h"
#include "wavamr/error.h"
#include "wavamr/atomic_file.h"

namespace wavamr {

std::int64_t chomboBoxValues(const IndexBox& b, int spaceDim, bool nodeCentred) {
    std::int64_t n = 1;
    for (int a = 0; a < spaceDim; ++a) n *= std::int64_t(b.hi[std::size_t(a)]) - b.lo[std::size_t(a)] + 1 + (nodeCentred ? 1 : 0);
    return n;
}

namespace {

/// Compound type of int32 fields named by `names`, packed.
h5::Handle compoundInts(const std::vector<std::string>& names) {
    h5::Handle t(H5Tcreate(H5T_COMPOUND, names.size() * sizeof(int)), h5::Handle::DatatypeK);
    for (std::size_t i = 0; i < names.size(); ++i) H5Tinsert(t.id(), names[i].c_str(), i * sizeof(int), H5T_NATIVE_INT);
    return t;
}

std::vector<std::string> boxFieldNames(int dim) {
    std::vector<std::string> n;
    const char* ax = "ijk";
    for (int a = 0; a < dim; ++a) n.push_back(std::string("lo_") + ax[a]);
    for (int a = 0; a < dim; ++a) n.push_back(std::string("hi_") + ax[a]);
    return n;
}

std::vector<int> boxInts(const IndexBox& b, int dim) {
    std::vector<int> v;
    for (int a = 0; a < dim; ++a) v.push_back(b.lo[std::size_t(a)]);
    for (int a = 0; a < dim; ++a) v.push_back(b.hi[std::size_t(a)]);
    return v;
}

void writeCompoundAttr(hid_t obj, const char* name, const h5::Handle& type, const std::vector<int>& v) {
    h5::Handle space(H5Screate(H5S_SCALAR), h5::Handle::DataspaceK);
    h5::Handle attr(H5Acreate2(obj, name, type.id(), space.id(), H5P_DEFAULT, H5P_DEFAULT), h5::Handle::AttributeK);
    if (!attr.valid() || H5Awrite(attr.id(), type.id(), v.data()) < 0) throw RuntimeError(std::string("cannot write attribute ") + name + h5::causeSuffix());
}

h5::Handle makeGroup(hid_t loc, const std::string& name) {
    h5::Handle gcpl(H5Pcreate(H5P_GROUP_CREATE), h5::Handle::PlistK);
    H5Pset_obj_track_times(gcpl.id(), 0);  // no modification times: byte-identical files
    h5::Handle g(H5Gcreate2(loc, name.c_str(), H5P_DEFAULT, gcpl.id(), H5P_DEFAULT), h5::Handle::GroupK);
    if (!g.valid()) throw RuntimeError("cannot create HDF5 group " + name + h5::causeSuffix());
    return g;
}

bool insideBox(const IndexBox& inner, const IndexBox& outer, int dim) {
    for (int a = 0; a < dim; ++a)
        if (inner.lo[std::size_t(a)] < outer.lo[std::size_t(a)] || inner.hi[std::size_t(a)] > outer.hi[std::size_t(a)]) return false;
    return true;
}

/// True if every cell of `b` (level l+1) lies in the union of `coarse` boxes refined by r.
bool nestedIn(const IndexBox& b, const std::vector<IndexBox>& coarse, int r, int dim) {
    IndexBox c = b;
    for (int a = 0; a < dim; ++a) {
        c.lo[std::size_t(a)] = b.lo[std::size_t(a)] / r;
        c.hi[std::size_t(a)] = b.hi[std::size_t(a)] / r;
    }
    // Count coarse cells of c covered by the (disjoint) coarse boxes.
    std::int64_t covered = 0;
    for (const IndexBox& o : coarse) {
        std::int64_t n = 1;
        for (int a = 0; a < dim; ++a) {
            const int lo = std::max(c.lo[std::size_t(a)], o.lo[std::size_t(a)]), hi = std::min(c.hi[std::size_t(a)], o.hi[std::size_t(a)]);
            n *= std::max(0, hi - lo + 1);
        }
        covered += n;
    }
    IndexBox c2 = c;
    for (int a = dim; a < 3; ++a) c2.lo[std::size_t(a)] = c2.hi[std::size_t(a)] = 0;
    return covered == c2.cells();
}

}  // namespace

namespace {

/// The level's data dataset, with writeDataset's layout (hdf5_util.cpp): chunks
/// of 2^16 values, shuffle and deflate 4 from 4096 values on.
constexpr hsize_t kChunk = hsize_t(1) << 16;

void writeLevelData(const std::string& path, hid_t group, std::size_t level, const ChomboLevel& L, int D, bool nodeCentred, int nc,
                    const ChomboFill* fill, std::int64_t batch) {
    if (!fill) {
        h5::writeDataset(group, "data:datatype=0", L.data, {hsize_t(L.data.size())});
        return;
    }
    std::int64_t total = 0;
    for (const IndexBox& b : L.boxes) total += chomboBoxValues(b, D, nodeCentred) * nc;
    const hsize_t n = hsize_t(total);
    h5::Handle space(H5Screate_simple(1, &n, nullptr), h5::Handle::DataspaceK);
    h5::Handle plist(H5Pcreate(H5P_DATASET_CREATE), h5::Handle::PlistK);
    H5Pset_obj_track_times(plist.id(), 0);
    if (n >= 4096) {
        const hsize_t chunk = std::min<hsize_t>(n, kChunk);
        H5Pset_chunk(plist.id(), 1, &chunk);
        H5Pset_shuffle(plist.id());
        H5Pset_deflate(plist.id(), 4);
    }
    h5::Handle ds(H5Dcreate2(group, "data:datatype=0", H5T_NATIVE_DOUBLE, space.id(), H5P_DEFAULT, plist.id(), H5P_DEFAULT), h5::Handle::DatasetK);
    if (!ds.valid()) throw RuntimeError(fileMessage(path, "cannot create the data of Chombo level " + std::to_string(level)));
    if (n == 0) return;
    // Whole chunks per write (the last excepted); the values of a box that
    // cross the batch's end are carried to the next one.
    const std::int64_t step = std::max<std::int64_t>(std::int64_t(kChunk), batch / std::int64_t(kChunk) * std::int64_t(kChunk));
    std::vector<double> buf;
    std::int64_t written = 0;
    auto flush = [&](bool last) {
        const std::int64_t m = last ? std::int64_t(buf.size()) : std::int64_t(buf.size()) / step * step;
        if (m == 0) return;
        const hsize_t start = hsize_t(written), count = hsize_t(m);
        h5::Handle file(H5Dget_space(ds.id()), h5::Handle::DataspaceK);
        H5Sselect_hyperslab(file.id(), H5S_SELECT_SET, &start, nullptr, &count, nullptr);
        h5::Handle mem(H5Screate_simple(1, &count, nullptr), h5::Handle::DataspaceK);
        if (H5Dwrite(ds.id(), H5T_NATIVE_DOUBLE, mem.id(), file.id(), H5P_DEFAULT, buf.data()) < 0)
            throw RuntimeError(fileMessage(path, "cannot write the data of Chombo level " + std::to_string(level) + h5::causeSuffix()));
        written += m;
        buf.erase(buf.begin(), buf.begin() + m);
    };
    std::size_t first = 0;
    while (first < L.boxes.size()) {
        std::size_t end = first;
        std::int64_t values = 0;
        while (end < L.boxes.size() && (end == first || values < step)) values += chomboBoxValues(L.boxes[end++], D, nodeCentred) * nc;
        const std::size_t at = buf.size();
        buf.resize(at + std::size_t(values));
        (*fill)(level, first, end, buf.data() + at);
        first = end;
        flush(false);
    }
    flush(true);
    if (written != total) throw RuntimeError(fileMessage(path, "internal error: Chombo level " + std::to_string(level) + " wrote " +
                                                                 std::to_string(written) + " of " + std::to_string(total) + " values"));
    ds.closeChecked("the data of Chombo level " + std::to_string(level));
}

/// A contiguous dataset of @p n values of @p type that writer 0 writes whole
/// (collectively: the others select nothing), for the small per-level lists
/// (boxes, offsets, Processors) of a shared file.
void writeSharedList(hid_t group, const char* name, hid_t type, const void* data, hsize_t n, const ChomboShare& share, const std::string& path) {
    h5::Handle space(H5Screate_simple(1, &n, nullptr), h5::Handle::DataspaceK);
    h5::Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), h5::Handle::PlistK);
    H5Pset_obj_track_times(dcpl.id(), 0);
    h5::Handle ds(H5Dcreate2(group, name, type, space.id(), H5P_DEFAULT, dcpl.id(), H5P_DEFAULT), h5::Handle::DatasetK);
    if (!ds.valid()) throw RuntimeError(fileMessage(path, std::string("cannot create ") + name + h5::causeSuffix()));
    if (n == 0) return;
    h5::Handle file(H5Dget_space(ds.id()), h5::Handle::DataspaceK);
    h5::Handle mem(H5Screate_simple(1, &n, nullptr), h5::Handle::DataspaceK);
    if (share.writer != 0) {
        H5Sselect_none(file.id());
        H5Sselect_none(mem.id());
    }
    if (H5Dwrite(ds.id(), type, mem.id(), file.id(), hid_t(share.dxpl), data) < 0)
        throw RuntimeError(fileMessage(path, std::string("cannot write ") + name + h5::causeSuffix()));
    ds.closeChecked(name);
}

/// The level's data in a shared file: each writer's boxes in batches of about
/// @p batch values, as many collective writes on every writer (the most any
/// writer needs: each one's batches are known from share.owner).
void writeSharedLevelData(const std::string& path, hid_t group, std::size_t level, const ChomboLevel& L, int D, bool nodeCentred, int nc,
                          const ChomboFill& fill, std::int64_t batch, const ChomboShare& share) {
    const std::vector<int>& owner = share.owner[level];
    std::vector<std::int64_t> offset(L.boxes.size() + 1, 0);
    for (std::size_t b = 0; b < L.boxes.size(); ++b) offset[b + 1] = offset[b] + chomboBoxValues(L.boxes[b], D, nodeCentred) * nc;
    const hsize_t n = hsize_t(offset.back());
    h5::Handle space(H5Screate_simple(1, &n, nullptr), h5::Handle::DataspaceK);
    h5::Handle plist(H5Pcreate(H5P_DATASET_CREATE), h5::Handle::PlistK);
    H5Pset_obj_track_times(plist.id(), 0);
    H5Pset_alloc_time(plist.id(), H5D_ALLOC_TIME_EARLY);
    h5::Handle ds(H5Dcreate2(group, "data:datatype=0", H5T_NATIVE_DOUBLE, space.id(), H5P_DEFAULT, plist.id(), H5P_DEFAULT), h5::Handle::DatasetK);
    if (!ds.valid()) throw RuntimeError(fileMessage(path, "cannot create the data of Chombo level " + std::to_string(level) + h5::causeSuffix()));
    // Batches per writer: runs of its boxes in file order, cut after batch values.
    const std::int64_t step = std::max<std::int64_t>(1, batch);
    std::vector<std::vector<std::pair<std::size_t, std::size_t>>> batches(std::size_t(share.writers));  // [first box, end box) of mine
    for (int w = 0; w < share.writers; ++w) {
        std::int64_t in = 0;
        std::size_t first = L.boxes.size();
        for (std::size_t b = 0; b <= L.boxes.size(); ++b) {
            const bool mine = b < L.boxes.size() && owner[b] == w;
            if (mine && first == L.boxes.size()) first = b;
            if (mine) in += offset[b + 1] - offset[b];
            if (first < L.boxes.size() && (b == L.boxes.size() || in >= step)) {
                batches[std::size_t(w)].push_back({first, mine ? b + 1 : b});
                first = L.boxes.size();
                in = 0;
            }
        }
    }
    std::size_t calls = 0;
    for (const auto& b : batches) calls = std::max(calls, b.size());
    const auto& mine = batches[std::size_t(share.writer)];
    std::vector<double> buf;
    for (std::size_t c = 0; c < calls; ++c) {
        h5::Handle file(H5Dget_space(ds.id()), h5::Handle::DataspaceK);
        H5Sselect_none(file.id());
        hsize_t count = 0;
        if (c < mine.size()) {
            // The batch's boxes of this writer: runs of consecutive owned boxes
            // are one hyperslab each, filled one after another into buf.
            const auto [first, end] = mine[c];
            std::int64_t values = 0;
            for (std::size_t b = first; b < end; ++b)
                if (owner[b] == share.writer) values += offset[b + 1] - offset[b];
            buf.resize(std::size_t(values));
            std::size_t b = first;
            while (b < end) {
                if (owner[b] != share.writer) {
                    ++b;
                    continue;
                }
                std::size_t e = b;
                while (e < end && owner[e] == share.writer) ++e;
                fill(level, b, e, buf.data() + count);
                const hsize_t start = hsize_t(offset[b]), len = hsize_t(offset[e] - offset[b]);
                H5Sselect_hyperslab(file.id(), H5S_SELECT_OR, &start, nullptr, &len, nullptr);
                count += len;
                b = e;
            }
        }
        const hsize_t memCount = std::max<hsize_t>(count, 1);
        h5::Handle mem(H5Screate_simple(1, &memCount, nullptr), h5::Handle::DataspaceK);
        if (count == 0) H5Sselect_none(mem.id());
        if (H5Dwrite(ds.id(), H5T_NATIVE_DOUBLE, mem.id(), file.id(), hid_t(share.dxpl), count ? buf.data() : nullptr) < 0)
            throw RuntimeError(fileMessage(path, "cannot write the data of Chombo level " + std::to_string(level) + h5::causeSuffix()));
    }
    ds.closeChecked("the data of Chombo level " + std::to_string(level));
}

void checkChombo(const std::string& path, const ChomboFile& f, bool checkNesting, const ChomboFill* fill) {
    const int D = f.spaceDim;
    if (D != 2 && D != 3) throw InputError(fileMessage(path, "Chombo output needs a 2-D or 3-D field"));
    if (f.levels.empty() || f.components.empty()) throw InputError(fileMessage(path, "Chombo output needs at least one level and one component"));
    const int nc = int(f.components.size());
    for (std::size_t l = 0; l < f.levels.size(); ++l) {
        const ChomboLevel& L = f.levels[l];
        std::int64_t expect = 0;
        for (const IndexBox& b : L.boxes) {
            if (!insideBox(b, L.probDomain, D))
                throw InputError(fileMessage(path, "Chombo level " + std::to_string(l) + ": a box lies outside the level's domain"));
            expect += chomboBoxValues(b, D, f.nodeCentred) * nc;
        }
        if (!fill && std::int64_t(L.data.size()) != expect)
            throw InputError(fileMessage(path, "Chombo level " + std::to_string(l) + ": " + std::to_string(L.data.size()) +
                                                   " values for boxes that hold " + std::to_string(expect)));
        if (checkNesting && l > 0)
            for (const IndexBox& b : L.boxes)
                if (!nestedIn(b, f.levels[l - 1].boxes, f.refRatio, D))
                    throw InputError(fileMessage(path, "Chombo level " + std::to_string(l) + " is not properly nested in level " + std::to_string(l - 1)));
    }
}

/// The file's groups, attributes and datasets in @p root; @p share: a shared file (writeChomboShared).
void writeChomboBody(hid_t root, const std::string& path, const ChomboFile& f, const ChomboFill* fill, std::int64_t batch, const ChomboShare* share) {
    const int D = f.spaceDim;
    const int nc = int(f.components.size());
    {
        h5::writeAttr(root, "num_levels", int(f.levels.size()));
        h5::writeAttr(root, "num_components", nc);
        h5::writeAttr(root, "iteration", f.iteration);
        h5::writeAttr(root, "max_level", int(f.levels.size()) - 1);
        h5::writeAttr(root, "time", f.time);
        h5::writeAttr(root, "filetype", std::string("VanillaAMRFileType"));
        if (f.nodeCentred) h5::writeAttr(root, "data_centering", 7);
        for (int c = 0; c < nc; ++c) h5::writeAttr(root, ("component_" + std::to_string(c)).c_str(), f.components[std::size_t(c)]);
        for (const auto& n : f.notes) h5::writeAttr(root, n.first.c_str(), n.second);
        {
            h5::Handle g = makeGroup(root, "Chombo_global");
            h5::writeAttr(g.id(), "SpaceDim", D);
            h5::writeAttr(g.id(), "testReal", 0.0);
        }
        const h5::Handle boxType = compoundInts(boxFieldNames(D));
        std::vector<std::string> ivNames;
        for (int a = 0; a < D; ++a) ivNames.push_back(std::string("intvect") + "ijk"[a]);
        const h5::Handle ivType = compoundInts(ivNames);
        for (std::size_t l = 0; l < f.levels.size(); ++l) {
            const ChomboLevel& L = f.levels[l];
            h5::Handle g = makeGroup(root, "level_" + std::to_string(l));
            h5::writeAttr(g.id(), "dx", L.dx);
            h5::writeAttr(g.id(), "dt", 0.0);
            h5::writeAttr(g.id(), "time", f.time);
            h5::writeAttr(g.id(), "ref_ratio", f.refRatio);
            writeCompoundAttr(g.id(), "prob_domain", boxType, boxInts(L.probDomain, D));
            for (int a = 0; a < D; ++a)
                h5::writeAttr(g.id(), (std::string("is_periodic_") + std::to_string(a)).c_str(), f.periodic[std::size_t(a)] ? 1 : 0);
            // boxes
            std::vector<int> boxes;
            for (const IndexBox& b : L.boxes) {
                const auto v = boxInts(b, D);
                boxes.insert(boxes.end(), v.begin(), v.end());
            }
            if (share) {
                writeSharedList(g.id(), "boxes", boxType.id(), boxes.data(), L.boxes.size(), *share, path);
                writeSharedLevelData(path, g.id(), l, L, D, f.nodeCentred, nc, *fill, batch, *share);
                std::vector<std::int64_t> offsets(1, 0);
                for (const IndexBox& b : L.boxes) offsets.push_back(offsets.back() + chomboBoxValues(b, D, f.nodeCentred) * nc);
                writeSharedList(g.id(), "data:offsets=0", H5T_NATIVE_INT64, offsets.data(), offsets.size(), *share, path);
                writeSharedList(g.id(), "Processors", H5T_NATIVE_INT, share->owner[l].data(), share->owner[l].size(), *share, path);
            } else {
            {
                const hsize_t n = L.boxes.size();
                h5::Handle space(H5Screate_simple(1, &n, nullptr), h5::Handle::DataspaceK);
                h5::Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), h5::Handle::PlistK);
                H5Pset_obj_track_times(dcpl.id(), 0);
                h5::Handle ds(H5Dcreate2(g.id(), "boxes", boxType.id(), space.id(), H5P_DEFAULT, dcpl.id(), H5P_DEFAULT), h5::Handle::DatasetK);
                if (!ds.valid() || (n && H5Dwrite(ds.id(), boxType.id(), H5S_ALL, H5S_ALL, H5P_DEFAULT, boxes.data()) < 0))
                    throw RuntimeError(fileMessage(path, "cannot write boxes" + h5::causeSuffix()));
                ds.closeChecked("the boxes of level " + std::to_string(l));
            }
            writeLevelData(path, g.id(), l, L, D, f.nodeCentred, nc, fill, batch);
            std::vector<std::int64_t> offsets(1, 0);
            for (const IndexBox& b : L.boxes) offsets.push_back(offsets.back() + chomboBoxValues(b, D, f.nodeCentred) * nc);
            h5::writeDataset(g.id(), "data:offsets=0", offsets, {hsize_t(offsets.size())});
            h5::writeDataset(g.id(), "Processors", std::vector<int>(L.boxes.size(), 0), {hsize_t(L.boxes.size())});
            }
            h5::Handle da = makeGroup(g.id(), "data_attributes");
            const std::vector<int> zeros(std::size_t(D), 0);
            writeCompoundAttr(da.id(), "outputGhost", ivType, zeros);
            writeCompoundAttr(da.id(), "ghost", ivType, zeros);
            h5::writeAttr(da.id(), "comps", nc);
            h5::writeAttr(da.id(), "objectType", std::string("FArrayBox"));
        }
    }
}

void writeChomboImpl(const std::string& path, const ChomboFile& f, bool checkNesting, const ChomboFill* fill, std::int64_t batch) {
    checkChombo(path, f, checkNesting, fill);
    AtomicOutput out(path);
    h5::writeFile(out.tempPath(), path, [&](const hid_t root) { writeChomboBody(root, path, f, fill, batch, nullptr); });
    out.commit();
}

}  // namespace

void writeChombo(const std::string& path, const ChomboFile& f, bool checkNesting) { writeChomboImpl(path, f, checkNesting, nullptr, 0); }

void writeChombo(const std::string& path, const ChomboFile& f, const ChomboFill& fill, bool checkNesting, std::int64_t batchValues) {
    writeChomboImpl(path, f, checkNesting, &fill, batchValues);
}

void writeChomboShared(std::int64_t root, const std::string& path, const ChomboFile& f, const ChomboFill& fill, const ChomboShare& share,
                       bool checkNesting, std::int64_t batchValues) {
    checkChombo(path, f, checkNesting, &fill);
    if (share.owner.size() != f.levels.size()) throw RuntimeError(fileMessage(path, "internal error: box owners for another number of levels"));
    for (std::size_t l = 0; l < f.levels.size(); ++l) {
        if (share.owner[l].size() != f.levels[l].boxes.size()) throw RuntimeError(fileMessage(path, "internal error: box owners for other boxes"));
        for (const int w : share.owner[l])
            if (w < 0 || w >= share.writers) throw RuntimeError(fileMessage(path, "internal error: a box without a writer"));
    }
    writeChomboBody(hid_t(root), path, f, &fill, batchValues, &share);
}

std::int64_t chomboStreamWorkBytes(std::int64_t batchValues, std::int64_t largestLevelValues) {
    // The batch and its carry (under one step more), at most a level and a box;
    // HDF5's chunk cache (1 MB a dataset) and deflate buffers of a 512 kB chunk.
    const std::int64_t step = std::max<std::int64_t>(batchValues, std::int64_t(1) << 16);
    return 8 * std::min(2 * step, largestLevelValues + (std::int64_t(1) << 16)) + (std::int64_t(4) << 20);
}

}  // namespace wavamr
