// CGAL backend of buildDelaunayMesh() (its headers are costly: one file).
#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include <algorithm>
#include <array>
#include <limits>
#include <tbb/parallel_sort.h>

#include "wavamr/error.h"
#include "wavamr/tetra/delaunay.h"

namespace wavamr {

namespace {
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb3 = CGAL::Triangulation_vertex_base_with_info_3<std::int64_t, Kernel>;
using Tds3 = CGAL::Triangulation_data_structure_3<Vb3>;
using Delaunay3 = CGAL::Delaunay_triangulation_3<Kernel, Tds3>;
using Vb2 = CGAL::Triangulation_vertex_base_with_info_2<std::int64_t, Kernel>;
using Tds2 = CGAL::Triangulation_data_structure_2<Vb2>;
using Delaunay2 = CGAL::Delaunay_triangulation_2<Kernel, Tds2>;

/// Rotates a tetrahedron by an even permutation (orientation kept) so that its
/// smallest id comes first and the next is the smallest of the other three.
std::array<std::int64_t, 4> canonicalTet(std::array<std::int64_t, 4> t) {
    static constexpr int kEven[12][4] = {{0, 1, 2, 3}, {0, 2, 3, 1}, {0, 3, 1, 2}, {1, 0, 3, 2}, {1, 2, 0, 3}, {1, 3, 2, 0},
                                         {2, 0, 1, 3}, {2, 1, 3, 0}, {2, 3, 0, 1}, {3, 0, 2, 1}, {3, 1, 0, 2}, {3, 2, 1, 0}};
    std::array<std::int64_t, 4> best = t;
    for (const auto& p : kEven) {
        const std::array<std::int64_t, 4> c = {t[std::size_t(p[0])], t[std::size_t(p[1])], t[std::size_t(p[2])], t[std::size_t(p[3])]};
        if (c < best) best = c;
    }
    return best;
}

std::array<std::int64_t, 3> canonicalTri(std::array<std::int64_t, 3> t) {
    std::array<std::int64_t, 3> best = t;
    for (int r = 1; r < 3; ++r) {
        const std::array<std::int64_t, 3> c = {t[std::size_t(r)], t[std::size_t((r + 1) % 3)], t[std::size_t((r + 2) % 3)]};
        if (c < best) best = c;
    }
    return best;
}


/// Connectivity (32- or 64-bit ids) and per-cell level (the finest of its
/// nodes) of sorted cells of K nodes.
template <std::size_t K>
void fillCells(CellMesh& m, const std::vector<std::array<std::int64_t, K>>& cells, std::int64_t n, CellType type) {
    m.cellType = type;
    m.nodesPerCell = int(K);
    const bool wide = needsWideIds(n, std::int64_t(cells.size()) * std::int64_t(K));
    m.cellLevel.resize(cells.size());
    for (std::size_t k = 0; k < cells.size(); ++k) {
        std::uint8_t lv = 0;
        for (std::int64_t v : cells[k]) {
            if (wide) m.conn64.push_back(v);
            else m.conn32.push_back(std::int32_t(v));
            lv = std::max(lv, m.nodeLevel[std::size_t(v)]);
        }
        m.cellLevel[k] = lv;
    }
}

}  // namespace

bool delaunayAvailable() { return true; }

CellMesh buildDelaunayMesh(const AmrNodes& nodes, std::vector<double> values, const WaveletField& field,
                           const DelaunayOptions& options, DelaunayStats* stats) {
    const GridHierarchy& g = field.grid;
    if (std::int64_t(values.size()) != nodes.count())
        throw InputError("buildDelaunayMesh: " + std::to_string(values.size()) + " values for " + std::to_string(nodes.count()) + " nodes");
    auto report = [&](double pct) {
        reportProgress(options.progress, pct);
    };
    report(0.0);
    int used[3] = {0, 1, 2}, d = 0;
    for (int a = 0; a < 3; ++a)
        if (g.axis(a).size > 1) used[d++] = a;
    const std::int64_t n = nodes.count();
    auto world = [&](std::int64_t i, int a) {
        const std::array<int, 3> c = nodes.coord(i);
        return field.origin[std::size_t(a)] + field.spacing[std::size_t(a)] * double(c[std::size_t(a)]);
    };

    CellMesh m;
    m.fieldName = field.name;
    m.nodeLevel = nodeLevels(nodes, g);
    DelaunayStats st;
    if (d == 3) {
        std::vector<std::pair<Kernel::Point_3, std::int64_t>> pts(static_cast<std::size_t>(n));
        for (std::int64_t i = 0; i < n; ++i) pts[std::size_t(i)] = {Kernel::Point_3(world(i, 0), world(i, 1), world(i, 2)), i};
        Delaunay3 dt(pts.begin(), pts.end());
        pts.clear();
        pts.shrink_to_fit();
        report(60.0);
        std::vector<std::array<std::int64_t, 4>> cells;
        cells.reserve(dt.number_of_finite_cells());
        const auto orientation = Kernel().orientation_3_object();
        for (auto c = dt.finite_cells_begin(); c != dt.finite_cells_end(); ++c) {
            if (orientation(c->vertex(0)->point(), c->vertex(1)->point(), c->vertex(2)->point(), c->vertex(3)->point()) != CGAL::POSITIVE) {
                ++st.flatDropped;
                continue;
            }
            cells.push_back(canonicalTet({c->vertex(0)->info(), c->vertex(1)->info(), c->vertex(2)->info(), c->vertex(3)->info()}));
        }
        dt.clear();
        tbb::parallel_sort(cells.begin(), cells.end());
        report(80.0);
        fillCells(m, cells, n, CellType::Tetra);
    } else if (d == 2) {
        const int a = used[0], b = used[1];
        std::vector<std::pair<Kernel::Point_2, std::int64_t>> pts(static_cast<std::size_t>(n));
        for (std::int64_t i = 0; i < n; ++i) pts[std::size_t(i)] = {Kernel::Point_2(world(i, a), world(i, b)), i};
        Delaunay2 dt(pts.begin(), pts.end());
        pts.clear();
        report(60.0);
        std::vector<std::array<std::int64_t, 3>> cells;
        const auto orientation = Kernel().orientation_2_object();
        for (auto f = dt.finite_faces_begin(); f != dt.finite_faces_end(); ++f) {
            if (orientation(f->vertex(0)->point(), f->vertex(1)->point(), f->vertex(2)->point()) != CGAL::POSITIVE) {
                ++st.flatDropped;
                continue;
            }
            cells.push_back(canonicalTri({f->vertex(0)->info(), f->vertex(1)->info(), f->vertex(2)->info()}));
        }
        std::sort(cells.begin(), cells.end());
        fillCells(m, cells, n, CellType::Triangle);
    } else {
        // 1-D: consecutive nodes along the used axis (already sorted by key).
        m.cellType = CellType::Line;
        m.nodesPerCell = 2;
        for (std::int64_t i = 0; i + 1 < n; ++i) {
            m.conn32.push_back(std::int32_t(i));
            m.conn32.push_back(std::int32_t(i + 1));
            m.cellLevel.push_back(std::max(m.nodeLevel[std::size_t(i)], m.nodeLevel[std::size_t(i + 1)]));
        }
    }
    st.cells = m.cellCount();
    m.values = std::move(values);
    m.points.resize(std::size_t(3 * n));
    for (std::int64_t i = 0; i < n; ++i)
        for (int a = 0; a < 3; ++a) m.points[std::size_t(3 * i + a)] = float(world(i, a));
    report(100.0);
    if (stats) *stats = st;
    return m;
}

}  // namespace wavamr
