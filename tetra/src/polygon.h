#pragma once
// Internal: triangulations of a rectangle whose boundary carries extra points
// (corners and nodes on its sides, none inside), without adding points.
#include <array>
#include <cstdint>
#include <vector>

namespace wavamr::tetra_detail {

/// A rectangle's boundary points, counter-clockwise in its own (u, v) axes,
/// starting at the corner (u0, v0); side bits per point: 1 bottom (v = v0),
/// 2 right (u = u1), 4 top (v = v1), 8 left (u = u0); corners have two.
struct RectPolygon {
    std::vector<std::array<std::int64_t, 2>> q;  ///< (u, v) of each point
    std::vector<std::uint8_t> sides;
    std::array<int, 4> corner{0, 0, 0, 0};       ///< indices of (u0,v0), (u1,v0), (u1,v1), (u0,v1)

    void clear() {
        q.clear();
        sides.clear();
    }
    int size() const { return int(q.size()); }
};

/// Fan from polygon point @p apex: triangles (apex, i, i+1) around the
/// polygon, counter-clockwise. @pre no other point lies on the two sides at
/// @p apex (the fan would then leave a T-junction).
void fanTriangulation(const RectPolygon& poly, int apex, std::vector<std::array<int, 3>>& out);

/// Triangulation of the whole polygon by recursive splitting: on each chord,
/// the apex maximising the angle opposite the chord among those that leave no
/// degenerate triangle and no collinear chain to close (Delaunay-like; the
/// first such apex on ties). Counter-clockwise triangles. Deterministic: it
/// depends only on the polygon.
void splitTriangulation(const RectPolygon& poly, std::vector<std::array<int, 3>>& out);

}  // namespace wavamr::tetra_detail
