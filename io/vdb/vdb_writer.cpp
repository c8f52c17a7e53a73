// OpenVDB writer (kept apart: OpenVDB's headers are slow to compile).
#include <openvdb/openvdb.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <mutex>

#include "wavamr/error.h"
#include "wavamr/atomic_file.h"
#include "wavamr/io/quiet.h"
#include "wavamr/io/vdb.h"
#include "wavamr/parallel.h"

namespace wavamr {

void quietOpenVdbMessages() {
    static std::once_flag once;
    std::call_once(once, [] { openvdb::logging::setLevel(openvdb::logging::Level::Fatal); });
}


namespace {

void initialiseVdb() {
    static std::once_flag once;
    std::call_once(once, [] { openvdb::initialize(); });
}

openvdb::FloatGrid::Ptr makeGrid(const std::string& path, const std::string& name, double voxelSize, const std::array<double, 3>& origin, float background) {
    if (!(voxelSize > 0)) throw InputError(fileMessage(path, "grid " + name + ": voxel size must be positive"));
    openvdb::FloatGrid::Ptr grid = openvdb::FloatGrid::create(background);
    grid->setName(name);
    grid->setGridClass(openvdb::GRID_FOG_VOLUME);
    openvdb::math::Transform::Ptr xf = openvdb::math::Transform::createLinearTransform(voxelSize);
    xf->postTranslate(openvdb::Vec3d(origin[0], origin[1], origin[2]));
    grid->setTransform(xf);
    return grid;
}

/// openvdb::io::File::write does not check its stream after writing: a full
/// disk leaves a truncated file and no error. This archive writes the same
/// bytes (the seekable layout File writes) into a stream we own and check.
class CheckedArchive : public openvdb::io::Archive {
public:
    void writeTo(std::ostream& os, const openvdb::GridCPtrVec& grids) const { Archive::write(os, grids, /*seekable=*/true); }
};

void writeGrids(const std::string& path, const openvdb::GridPtrVec& out, const VdbOptions& options) {
    AtomicOutput tmp(path);
    errno = 0;
    std::ofstream os(tmp.tempPath(), std::ios::out | std::ios::binary | std::ios::trunc);
    if (!os) tmp.fail(std::string("cannot create the file: ") + std::strerror(errno ? errno : EIO));
    std::string failure;
    try {
        CheckedArchive archive;
        archive.setCompression(options.blosc ? openvdb::io::COMPRESS_BLOSC : openvdb::io::COMPRESS_ZIP);
        archive.writeTo(os, openvdb::GridCPtrVec(out.begin(), out.end()));
        os.flush();
    } catch (const std::exception& e) {
        failure = std::string("OpenVDB: ") + e.what();
    }
    const int err = errno;
    const bool streamFailed = !os;
    os.close();
    if (!failure.empty()) tmp.fail(failure);
    if (streamFailed || !os) throw RuntimeError(writeFailureMessage(path, err));  // tmp's destructor removes the temporary
    reportProgress(options.progress, 100.0);  // a stop asked now still leaves nothing
    tmp.commit();
}

}  // namespace

std::vector<std::int64_t> writeVdb(const std::string& path, const std::vector<VdbGridSource>& grids, const VdbOptions& options) {
    initialiseVdb();
    if (grids.empty()) throw InputError(fileMessage(path, "no grid to write"));
    openvdb::GridPtrVec out;
    std::vector<std::int64_t> active;
    constexpr std::int64_t kBatch = 256;  // parts computed at once
    for (const VdbGridSource& g : grids) {
        openvdb::FloatGrid::Ptr grid = makeGrid(path, g.name, g.voxelSize, g.origin, g.background);
        auto acc = grid->getAccessor();
        std::vector<std::vector<std::array<int, 3>>> coords(std::size_t(std::min(kBatch, std::max<std::int64_t>(g.parts, 1))));
        std::vector<std::vector<float>> values(coords.size());
        for (std::int64_t first = 0; first < g.parts; first += kBatch) {
            const std::int64_t end = std::min(g.parts, first + kBatch);
            parallelFor(first, end, [&](std::int64_t p) {
                auto& c = coords[std::size_t(p - first)];
                auto& v = values[std::size_t(p - first)];
                c.clear();
                v.clear();
                g.voxels(p, c, v);
                if (c.size() != v.size()) throw RuntimeError(fileMessage(path, "grid " + g.name + ": coordinates and values differ in number"));
            });
            for (std::int64_t p = first; p < end; ++p) {
                const auto& c = coords[std::size_t(p - first)];
                const auto& v = values[std::size_t(p - first)];
                for (std::size_t i = 0; i < c.size(); ++i) acc.setValueOn(openvdb::Coord(c[i][0], c[i][1], c[i][2]), v[i]);
            }
        }
        for (const auto& m : g.intMeta) grid->insertMeta(m.first, openvdb::Int64Metadata(m.second));
        for (const auto& m : g.stringMeta) grid->insertMeta(m.first, openvdb::StringMetadata(m.second));
        active.push_back(std::int64_t(grid->activeVoxelCount()));
        out.push_back(grid);
    }
    writeGrids(path, out, options);
    return active;
}

void writeVdb(const std::string& path, const std::vector<VdbGrid>& grids, const VdbOptions& options) {
    initialiseVdb();
    if (grids.empty()) throw InputError(fileMessage(path, "no grid to write"));
    openvdb::GridPtrVec out;
    for (const VdbGrid& g : grids) {
        if (g.coords.size() != g.values.size()) throw InputError(fileMessage(path, "grid " + g.name + ": coordinates and values differ in number"));
        openvdb::FloatGrid::Ptr grid = makeGrid(path, g.name, g.voxelSize, g.origin, g.background);
        auto acc = grid->getAccessor();
        for (std::size_t i = 0; i < g.coords.size(); ++i)
            acc.setValueOn(openvdb::Coord(g.coords[i][0], g.coords[i][1], g.coords[i][2]), g.values[i]);
        for (const auto& m : g.intMeta) grid->insertMeta(m.first, openvdb::Int64Metadata(m.second));
        for (const auto& m : g.stringMeta) grid->insertMeta(m.first, openvdb::StringMetadata(m.second));
        out.push_back(grid);
    }
    writeGrids(path, out, options);
}

std::int64_t vdbTreeBytes(std::int64_t leaves, std::int64_t lower, std::int64_t upper) {
    using Tree = openvdb::FloatTree;
    using Leaf = Tree::LeafNodeType;
    using Upper = Tree::RootNodeType::ChildNodeType;
    using Mid = Upper::ChildNodeType;
    // A leaf's voxel values live in a separate buffer; the root keeps one map entry per upper node.
    constexpr std::int64_t kRootEntry = 64;
    return leaves * std::int64_t(sizeof(Leaf) + Leaf::SIZE * sizeof(float)) + lower * std::int64_t(sizeof(Mid)) +
           upper * (std::int64_t(sizeof(Upper)) + kRootEntry);
}

std::int64_t writeVdbWorkBytes(const std::vector<VdbGrid>& grids) {
    std::int64_t bytes = 0;
    for (const VdbGrid& g : grids) {
        std::int64_t counts[3] = {0, 0, 0};
        const int shifts[3] = {3, 7, 12};
        for (int s = 0; s < 3; ++s) {
            std::vector<std::uint64_t> keys(g.coords.size());
            for (std::size_t i = 0; i < g.coords.size(); ++i) {
                const auto& c = g.coords[i];
                keys[i] = (std::uint64_t(std::uint32_t(c[0] >> shifts[s])) << 42) ^ (std::uint64_t(std::uint32_t(c[1] >> shifts[s])) << 21) ^
                          std::uint64_t(std::uint32_t(c[2] >> shifts[s]));
            }
            std::sort(keys.begin(), keys.end());
            counts[s] = std::int64_t(std::unique(keys.begin(), keys.end()) - keys.begin());
        }
        bytes += vdbTreeBytes(counts[0], counts[1], counts[2]);
    }
    return bytes;
}

}  // namespace wavamr
