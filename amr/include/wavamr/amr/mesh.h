#pragma once
/// @file mesh.h
/// CellMesh: an unstructured mesh of one cell type over the AMR nodes, laid out
/// the way VTK holds it so that writers wrap the arrays without copying them.
/// Built here from the leaves (voxel or six-tetra split); other producers (a
/// conforming tetrahedralisation) fill the same struct.
///
/// Cell types are VTK's ids. A 3-D leaf is a VTK_VOXEL (corners numbered with
/// bit 0 = x, bit 1 = y, bit 2 = z) or six VTK_TETRA in voxel numbering 0125,
/// 1325, 0245, 2645, 3725, 7625 (the seed paper's split, Figure 4): every one
/// is positively oriented as listed (det(p1-p0, p2-p0, p3-p0) > 0 on a box with
/// positive extents), so no vertex is reordered. 2-D grids give VTK_PIXEL or two
/// VTK_TRIANGLE per leaf (0,1,3) and (0,3,2), counter-clockwise in the plane of
/// the two used axes; 1-D grids give VTK_LINE in both modes.

#include <cstdint>
#include <string>
#include <vector>

#include "wavamr/amr/nodes.h"
#include "wavamr/amr/tree.h"
#include "wavamr/parallel.h"
#include "wavamr/wavelet/field.h"

namespace wavamr {

/// VTK cell type ids (vtkCellType.h), repeated so that amr/ needs no VTK.
enum class CellType : int {
    Line = 3,
    Triangle = 5,
    Pixel = 8,
    Tetra = 10,
    Voxel = 11,
};
/// VTK's name of a cell type ("VTK_TETRA", ...).
const char* cellTypeName(CellType t);
/// Nodes of one cell of a type (2, 3, 4, 4, 8).
int nodesOfCellType(CellType t);
/// The one rule for connectivity ids in every mesh wavamr builds or reads:
/// 64-bit where a node id or a position in the connectivity reaches 2^31 - 1,
/// else 32-bit (CellMesh::conn32 / conn64).
/// @param nodes number of points; @param connLength cells x nodes per cell.
inline bool needsWideIds(std::int64_t nodes, std::int64_t connLength) {
    const std::int64_t lim = 2147483647;  // INT32_MAX
    return nodes >= lim || connLength >= lim;
}

/// How leaves become cells.
enum class LeafCells {
    Box,      ///< one voxel / pixel / line per leaf
    SixTetra, ///< six tetrahedra (3-D) / two triangles (2-D) / one line (1-D) per leaf
};

/// Options of buildCellMesh().
struct MeshOptions {
    LeafCells cells = LeafCells::Box;  ///< Default Box.
    ProgressCallback progress;         ///< optional progress / interrupt. Default none.
};

/// An unstructured mesh of one cell type.
struct CellMesh {
    CellType cellType = CellType::Voxel;
    int nodesPerCell = 8;
    std::string fieldName = "u";
    std::vector<float> points;            ///< x, y, z per node, world coordinates
    std::vector<double> values;           ///< field value per node
    std::vector<std::uint8_t> nodeLevel;  ///< level of each node
    /// Node ids, nodesPerCell per cell: 32-bit when the node count and the
    /// connectivity length fit (conn64 empty), else 64-bit (conn32 empty).
    std::vector<std::int32_t> conn32;
    std::vector<long long> conn64;
    std::vector<std::uint8_t> cellLevel;  ///< level of the leaf each cell comes from

    std::int64_t nodeCount() const { return std::int64_t(values.size()); }
    std::int64_t cellCount() const { return std::int64_t(cellLevel.size()); }
    bool wideIds() const { return !conn64.empty(); }
    /// Bytes held by the arrays.
    std::int64_t bytes() const;
};

/// Cells per leaf for a grid of @p dimension (1..3) and a leaf mode.
int cellsPerLeaf(LeafCells mode, int dimension);
/// Cell type for a grid of @p dimension and a leaf mode.
CellType leafCellType(LeafCells mode, int dimension);

/// Bytes a CellMesh of @p nodes nodes and @p cells cells of @p type will hold,
/// plus the arrays VTK adds when it wraps it (offsets, cell types).
std::int64_t predictMeshBytes(std::int64_t nodes, std::int64_t cells, CellType type);

/// Builds the mesh of the cropped leaves of @p tree (nodes.h), in tree order.
/// @param tree [in] leaves.
/// @param nodes [in] amrNodes(tree).
/// @param values [in] nodeValues(nodes, field); moved into the mesh.
/// @param field [in] gives origin, spacing (points = origin + spacing * index) and the name.
/// @throws RuntimeError if the progress callback asks to stop.
CellMesh buildCellMesh(const AmrTree& tree, const AmrNodes& nodes, std::vector<double> values,
                       const WaveletField& field, const MeshOptions& options = {});

/// Figures of a tree: leaves surviving cropping, per level.
std::vector<std::int64_t> croppedLeavesPerLevel(const AmrTree& tree);

}  // namespace wavamr
