#include "wavamr/amr/mesh.h"

#include <limits>

#include "wavamr/error.h"

namespace wavamr {

const char* cellTypeName(CellType t) {
    switch (t) {
        case CellType::Line: return "VTK_LINE";
        case CellType::Triangle: return "VTK_TRIANGLE";
        case CellType::Pixel: return "VTK_PIXEL";
        case CellType::Tetra: return "VTK_TETRA";
        case CellType::Voxel: return "VTK_VOXEL";
    }
    return "?";
}

int nodesOfCellType(CellType t) {
    switch (t) {
        case CellType::Line: return 2;
        case CellType::Triangle: return 3;
        case CellType::Pixel: return 4;
        case CellType::Tetra: return 4;
        case CellType::Voxel: return 8;
    }
    return 0;
}

namespace {

// The seed paper's split of a voxel (Figure 4), corners in VTK_VOXEL numbering.
constexpr int kSixTetra[6][4] = {{0, 1, 2, 5}, {1, 3, 2, 5}, {0, 2, 4, 5}, {2, 6, 4, 5}, {3, 7, 2, 5}, {7, 6, 2, 5}};
// Two counter-clockwise triangles of a pixel.
constexpr int kTwoTriangles[2][3] = {{0, 1, 3}, {0, 3, 2}};

}  // namespace

std::int64_t CellMesh::bytes() const {
    return std::int64_t(points.size() * 4 + values.size() * 8 + nodeLevel.size() + conn32.size() * 4 + conn64.size() * 8 +
                        cellLevel.size());
}

int cellsPerLeaf(LeafCells mode, int dimension) {
    if (mode == LeafCells::Box || dimension <= 1) return 1;
    return dimension == 2 ? 2 : 6;
}

CellType leafCellType(LeafCells mode, int dimension) {
    if (dimension <= 1) return CellType::Line;
    if (dimension == 2) return mode == LeafCells::Box ? CellType::Pixel : CellType::Triangle;
    return mode == LeafCells::Box ? CellType::Voxel : CellType::Tetra;
}

std::int64_t predictMeshBytes(std::int64_t nodes, std::int64_t cells, CellType type) {
    const std::int64_t conn = cells * nodesOfCellType(type);
    const std::int64_t idBytes = needsWideIds(nodes, conn) ? 8 : 4;
    const std::int64_t nodeBytes = nodes * (3 * 4 + 8 + 1);
    const std::int64_t cellBytes = conn * idBytes + cells * 1 /*level*/;
    const std::int64_t vtkBytes = (cells + 1) * idBytes /*offsets*/ + cells /*types*/;
    return nodeBytes + cellBytes + vtkBytes;
}

std::vector<std::int64_t> croppedLeavesPerLevel(const AmrTree& tree) {
    const int J = tree.grid.maxLevel();
    std::vector<std::int64_t> per(std::size_t(J + 1), 0);
    if (!tree.grid.padded()) {
        for (int j = 0; j <= J; ++j) per[std::size_t(j)] = tree.levelLeafCount(j);
        return per;
    }
    CellBox box;
    for (int j = 0; j <= J; ++j)
        for (std::int64_t t = tree.levelOffset[std::size_t(j)]; t < tree.levelOffset[std::size_t(j + 1)]; ++t)
            per[std::size_t(j)] += croppedLeafBox(tree, t, box);
    return per;
}

CellMesh buildCellMesh(const AmrTree& tree, const AmrNodes& nodes, std::vector<double> values, const WaveletField& field,
                       const MeshOptions& options) {
    const GridHierarchy& g = tree.grid;
    if (std::int64_t(values.size()) != nodes.count())
        throw InputError("buildCellMesh: " + std::to_string(values.size()) + " values for " + std::to_string(nodes.count()) + " nodes");
    auto report = [&](double pct) {
        reportProgress(options.progress, pct);
    };
    report(0.0);
    int used[3], d = 0;
    for (int a = 0; a < 3; ++a)
        if (g.axis(a).size > 1) used[d++] = a;

    CellMesh m;
    m.cellType = leafCellType(options.cells, d);
    m.nodesPerCell = nodesOfCellType(m.cellType);
    m.fieldName = field.name;
    m.values = std::move(values);
    m.nodeLevel = nodeLevels(nodes, g);

    // Points: origin + spacing * fine index.
    m.points.resize(std::size_t(3 * nodes.count()));
    parallelFor(0, nodes.count(), [&](std::int64_t n) {
        const std::array<int, 3> c = nodes.coord(n);
        for (int a = 0; a < 3; ++a)
            m.points[std::size_t(3 * n + a)] = float(field.origin[a] + field.spacing[a] * double(c[a]));
    }, 4096);
    report(20.0);

    const std::vector<std::int64_t> leaves = croppedLeaves(tree);
    const int perLeaf = cellsPerLeaf(options.cells, d);
    const int npc = m.nodesPerCell;
    const std::int64_t cells = std::int64_t(leaves.size()) * perLeaf;
    const bool wide = needsWideIds(nodes.count(), cells * npc);
    if (wide) m.conn64.resize(std::size_t(cells * npc));
    else m.conn32.resize(std::size_t(cells * npc));
    m.cellLevel.resize(std::size_t(cells));
    const int corners = 1 << d;
    const bool box = options.cells == LeafCells::Box || d <= 1;

    parallelForRange(0, std::int64_t(leaves.size()), [&](std::int64_t b, std::int64_t e) {
        CellBox cb;
        std::int64_t id[8];
        for (std::int64_t i = b; i < e; ++i) {
            const std::int64_t t = leaves[std::size_t(i)];
            croppedLeafBox(tree, t, cb);
            const std::uint8_t level = std::uint8_t(tree.leafLevel(t));
            for (int c = 0; c < corners; ++c) {
                int p[3] = {cb.lo[0], cb.lo[1], cb.lo[2]};
                for (int q = 0; q < d; ++q)
                    if ((c >> q) & 1) p[used[q]] = cb.hi[used[q]];
                id[c] = nodes.indexOf(nodes.key(p[0], p[1], p[2]));
            }
            std::int64_t at = i * perLeaf * npc;
            auto put = [&](std::int64_t v) {
                if (wide) m.conn64[std::size_t(at++)] = v;
                else m.conn32[std::size_t(at++)] = std::int32_t(v);
            };
            if (box) {
                for (int c = 0; c < corners; ++c) put(id[c]);
            } else if (d == 2) {
                for (const auto& tri : kTwoTriangles)
                    for (int v : tri) put(id[v]);
            } else {
                for (const auto& tet : kSixTetra)
                    for (int v : tet) put(id[v]);
            }
            for (int k = 0; k < perLeaf; ++k) m.cellLevel[std::size_t(i * perLeaf + k)] = level;
        }
    }, 2048);
    report(100.0);
    return m;
}

}  // namespace wavamr
