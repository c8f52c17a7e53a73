// OpenVDB writer (kept apart: OpenVDB's headers are slow to compile).
#include <openvdb/openvdb.h>

#include <algorithm>
#include <mutex>

#include "wavamr/error.h"
#include "wavamr/io/atomic_file.h"
#include "wavamr/io/vdb.h"

namespace wavamr {

void writeVdb(const std::string& path, const std::vector<VdbGrid>& grids, const VdbOptions& options) {
    static std::once_flag once;
    std::call_once(once, [] { openvdb::initialize(); });
    if (grids.empty()) throw InputError(fileMessage(path, "no grid to write"));
    openvdb::GridPtrVec out;
    for (const VdbGrid& g : grids) {
        if (g.coords.size() != g.values.size()) throw InputError(fileMessage(path, "grid " + g.name + ": coordinates and values differ in number"));
        if (!(g.voxelSize > 0)) throw InputError(fileMessage(path, "grid " + g.name + ": voxel size must be positive"));
        openvdb::FloatGrid::Ptr grid = openvdb::FloatGrid::create(g.background);
        grid->setName(g.name);
        grid->setGridClass(openvdb::GRID_FOG_VOLUME);
        openvdb::math::Transform::Ptr xf = openvdb::math::Transform::createLinearTransform(g.voxelSize);
        xf->postTranslate(openvdb::Vec3d(g.origin[0], g.origin[1], g.origin[2]));
        grid->setTransform(xf);
        auto acc = grid->getAccessor();
        for (std::size_t i = 0; i < g.coords.size(); ++i)
            acc.setValueOn(openvdb::Coord(g.coords[i][0], g.coords[i][1], g.coords[i][2]), g.values[i]);
        for (const auto& m : g.intMeta) grid->insertMeta(m.first, openvdb::Int64Metadata(m.second));
        for (const auto& m : g.stringMeta) grid->insertMeta(m.first, openvdb::StringMetadata(m.second));
        out.push_back(grid);
    }
    AtomicOutput tmp(path);
    try {
        openvdb::io::File file(tmp.tempPath());
        file.setCompression(options.blosc ? openvdb::io::COMPRESS_BLOSC : openvdb::io::COMPRESS_ZIP);
        file.write(out);
        file.close();
    } catch (const openvdb::Exception& e) {
        throw RuntimeError(fileMessage(path, std::string("OpenVDB: ") + e.what()));
    }
    tmp.commit();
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
