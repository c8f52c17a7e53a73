#pragma once
/// @file check.h
/// Mesh checks (STYLE.md 6): conformity (no cracks) and quality of simplex
/// meshes. Used by the tests and by `wavamr check`.
///
/// Conformity. Faces (triangles of tetrahedra; edges of triangles in 2-D) are
/// matched by their vertex ids, after merging points with identical
/// coordinates. A face used by one cell is a boundary face if it lies in one
/// of the planes of the domain box (all its vertices share that coordinate),
/// else it is an unmatched interior face: a crack, as left by a T-junction.
/// A face used by more than two cells, or by two cells on the same side
/// (folded), is also a defect. A mesh is conforming when it has no unmatched
/// interior face, no overused or folded face, no inverted cell, and its cells'
/// volume equals the domain box's.
///
/// Quality (tetrahedra): dihedral angles, and the radius ratio
/// aspect = R / (3 r) (circumradius over three inradii: 1 for the regular
/// tetrahedron, growing without bound as a cell flattens).

#include <array>
#include <cstdint>
#include <string>

#include "wavamr/amr/mesh.h"
#include "wavamr/parallel.h"

namespace wavamr {

/// Options of checkMesh().
struct MeshCheckOptions {
    /// Domain box in world coordinates; when useDomain is false (the default) it
    /// is the bounding box of the points.
    bool useDomain = false;
    std::array<double, 3> domainLo{0, 0, 0}, domainHi{0, 0, 0};
    /// Relative tolerance of the volume comparison in isConforming(). Default 1e-6
    /// (points are float32).
    double volumeTolerance = 1e-6;
    ProgressCallback progress;  ///< optional progress / interrupt. Default none.
};

/// Figures of checkMesh(). Volumes are areas for triangle meshes.
struct MeshCheck {
    int dimension = 3;                       ///< 3: tetrahedra, 2: triangles
    std::int64_t cells = 0, points = 0;
    std::int64_t usedPoints = 0;             ///< points referenced by a cell
    std::int64_t duplicatePoints = 0;        ///< points merged with an earlier one at the same coordinates
    std::int64_t faces = 0;                  ///< distinct faces
    std::int64_t boundaryFaces = 0;          ///< used once, on the domain box
    std::int64_t unmatchedInteriorFaces = 0; ///< used once, not on the domain box (cracks)
    std::int64_t overusedFaces = 0;          ///< used by more than two cells
    std::int64_t foldedFaces = 0;            ///< used by two cells on the same side
    std::int64_t inverted = 0;               ///< cells of non-positive volume
    double volume = 0.0;                     ///< sum of the cells' signed volumes
    double domainVolume = 0.0;               ///< the domain box's volume
    double minCellVolume = 0.0, maxCellVolume = 0.0;
    double minDihedralDeg = 0.0, maxDihedralDeg = 0.0;  ///< tetrahedra: over all cells; triangles: angles
    double maxAspect = 0.0, meanAspect = 0.0;           ///< radius ratio R/(3r) (triangles: R/(2r))
    /// Cells whose smallest dihedral angle (triangles: angle) is below 10, 20 and 30 degrees.
    std::array<std::int64_t, 3> cellsBelowDeg{0, 0, 0};
    std::array<double, 3> domainLo{0, 0, 0}, domainHi{0, 0, 0};
    /// The verdict of isConforming() for the tolerance used.
    bool conforming = false;
};

/// Checks a mesh of tetrahedra or triangles.
/// @param mesh [in] cellType Tetra or Triangle.
/// @param options [in] see MeshCheckOptions.
/// @throws InputError for another cell type or a cell referencing a missing point;
///         RuntimeError if the progress callback asks to stop.
MeshCheck checkMesh(const CellMesh& mesh, const MeshCheckOptions& options = {});

/// Validator: true if @p mesh is conforming (see the file comment).
/// @param why [out] if not null and the check fails, what failed.
/// @param options [in] see MeshCheckOptions.
bool isConforming(const CellMesh& mesh, std::string* why = nullptr, const MeshCheckOptions& options = {});

/// The same verdict from figures already computed by checkMesh().
/// @param volumeTolerance [in] relative tolerance of the volume comparison.
bool isConforming(const MeshCheck& figures, std::string* why = nullptr, double volumeTolerance = 1e-6);

}  // namespace wavamr
