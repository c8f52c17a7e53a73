#pragma once
// Helpers of the tetra tests: the pipeline up to the meshes, and an
// independent brute-force crack detector.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <set>
#include <vector>

#include "../amr/amr_test_util.h"
#include "wavamr/amr/complete.h"
#include "wavamr/amr/evaluate.h"
#include "wavamr/amr/mesh.h"
#include "wavamr/amr/nodes.h"
#include "wavamr/tetra/check.h"
#include "wavamr/tetra/conforming.h"
#include "wavamr/wavelet/field.h"

namespace tetratest {

using namespace wavamr;

struct Pipeline {
    AmrTree tree;
    AmrNodes nodes;
    std::vector<double> values;
};

inline Pipeline pipeline(const WaveletField& f) {
    Pipeline p;
    p.tree = completeByBisection(f);
    p.nodes = amrNodes(p.tree);
    p.values = nodeValues(p.nodes, f);
    return p;
}

inline CellMesh sixTetra(const Pipeline& p, const WaveletField& f) {
    MeshOptions o;
    o.cells = LeafCells::SixTetra;
    return buildCellMesh(p.tree, p.nodes, p.values, f, o);
}

inline CellMesh conforming(const Pipeline& p, const WaveletField& f, ConformingStats* st = nullptr) {
    return buildConformingMesh(p.tree, p.nodes, p.values, f, {}, st);
}

inline std::int64_t connAt(const CellMesh& m, std::int64_t k) {
    return m.wideIds() ? m.conn64[std::size_t(k)] : m.conn32[std::size_t(k)];
}

/// Brute force, independent of the face matching in check.cpp: the number of
/// (face triangle, point) pairs where a mesh point lies in the closed triangle
/// of a tetrahedron's face without being one of its vertices (a T-junction).
/// Coordinates are compared exactly after doubling (points are integers or
/// half-integers for spacing 1, origin 0). O(faces x points): small meshes only.
inline std::int64_t tJunctions(const CellMesh& m) {
    using P = std::array<long long, 3>;
    const std::int64_t n = std::int64_t(m.points.size() / 3);
    std::vector<P> pts(static_cast<std::size_t>(n));
    for (std::int64_t i = 0; i < n; ++i)
        for (int a = 0; a < 3; ++a) pts[std::size_t(i)][std::size_t(a)] = std::llround(2.0 * m.points[std::size_t(3 * i + a)]);
    std::set<std::array<std::int64_t, 3>> faces;
    const std::int64_t cells = m.cellCount();
    for (std::int64_t e = 0; e < cells; ++e) {
        std::int64_t v[4];
        for (int k = 0; k < 4; ++k) v[k] = connAt(m, 4 * e + k);
        const int f[4][3] = {{1, 2, 3}, {0, 2, 3}, {0, 1, 3}, {0, 1, 2}};
        for (const auto& t : f) {
            std::array<std::int64_t, 3> key = {v[t[0]], v[t[1]], v[t[2]]};
            std::sort(key.begin(), key.end());
            faces.insert(key);
        }
    }
    auto sub = [](const P& a, const P& b) { return P{a[0] - b[0], a[1] - b[1], a[2] - b[2]}; };
    auto cross = [](const P& a, const P& b) { return P{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}; };
    auto dot = [](const P& a, const P& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; };
    std::int64_t bad = 0;
    for (const auto& fc : faces) {
        const P& A = pts[std::size_t(fc[0])];
        const P& B = pts[std::size_t(fc[1])];
        const P& C = pts[std::size_t(fc[2])];
        const P nrm = cross(sub(B, A), sub(C, A));
        P lo = A, hi = A;
        for (int a = 0; a < 3; ++a) {
            lo[std::size_t(a)] = std::min({A[std::size_t(a)], B[std::size_t(a)], C[std::size_t(a)]});
            hi[std::size_t(a)] = std::max({A[std::size_t(a)], B[std::size_t(a)], C[std::size_t(a)]});
        }
        for (std::int64_t i = 0; i < n; ++i) {
            if (i == fc[0] || i == fc[1] || i == fc[2]) continue;
            const P& X = pts[std::size_t(i)];
            bool inBox = true;
            for (int a = 0; a < 3; ++a) inBox &= X[std::size_t(a)] >= lo[std::size_t(a)] && X[std::size_t(a)] <= hi[std::size_t(a)];
            if (!inBox || dot(nrm, sub(X, A)) != 0) continue;
            // inside the closed triangle: same side of all three edges
            const P c0 = cross(sub(B, A), sub(X, A)), c1 = cross(sub(C, B), sub(X, B)), c2 = cross(sub(A, C), sub(X, C));
            if (dot(c0, nrm) >= 0 && dot(c1, nrm) >= 0 && dot(c2, nrm) >= 0) ++bad;
        }
    }
    return bad;
}

/// Trilinear interpolation of decode(field) at fine coordinates (x, y, z),
/// wrapping periodic axes: the value the exact evaluator must give.
inline double trilinearOfDecode(const WaveletField& f, const std::vector<double>& dec, double x, double y, double z) {
    const GridHierarchy& g = f.grid;
    const std::array<int, 3> n = g.dims();
    const double pos[3] = {x, y, z};
    int i0[3], i1[3];
    double w[3];
    for (int a = 0; a < 3; ++a) {
        const int fl = int(std::floor(pos[a]));
        w[a] = pos[a] - fl;
        i0[a] = fl;
        i1[a] = w[a] > 0 ? fl + 1 : fl;
        if (g.axis(a).periodic) {
            i0[a] %= n[std::size_t(a)];
            i1[a] %= n[std::size_t(a)];
        }
    }
    auto at = [&](int i, int j, int k) { return dec[std::size_t(i + std::int64_t(n[0]) * (j + std::int64_t(n[1]) * k))]; };
    double s = 0;
    for (int c = 0; c < 8; ++c) {
        const int i = c & 1 ? i1[0] : i0[0], j = c & 2 ? i1[1] : i0[1], k = c & 4 ? i1[2] : i0[2];
        const double wt = (c & 1 ? w[0] : 1 - w[0]) * (c & 2 ? w[1] : 1 - w[1]) * (c & 4 ? w[2] : 1 - w[2]);
        if (wt != 0) s += wt * at(i, j, k);
    }
    return s;
}

}  // namespace tetratest
