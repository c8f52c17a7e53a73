#include "wavamr/amr/evaluate.h"

#include <algorithm>

#include "wavamr/error.h"
#include "wavamr/wavelet/lifting.h"
#include "wavamr/wavelet/sparse.h"
#include "wavamr/wavelet/transform.h"

namespace wavamr {
namespace {

/// Node coordinates with the periodic duplicate plane folded back onto 0.
std::array<int, 3> wrapped(const AmrNodes& nodes, const GridHierarchy& g, std::int64_t n) {
    std::array<int, 3> c = nodes.coord(n);
    for (int a = 0; a < 3; ++a)
        if (g.axis(a).periodic && c[a] == g.axis(a).paddedSize) c[a] = 0;
    return c;
}

bool onLevelGrid(const GridHierarchy& g, int j, const std::array<int, 3>& c) {
    for (int a = 0; a < 3; ++a)
        if (c[a] % g.stride(a, j) != 0) return false;
    return true;
}

/// The plan: dense compact inverse up to level `last`, then (when last < J)
/// the level-J nodes one by one. Point-wise costs order^k multiply-adds for a
/// point odd along k axes; the dense last level about 2*order per fine point.
struct Plan {
    int last = 0;
    std::int64_t pointWiseTerms = 0;
};

Plan plan(const AmrNodes& nodes, const GridHierarchy& g, NodeValueOptions::Finest finest) {
    const int J = g.maxLevel();
    Plan p;
    p.last = J;
    if (J == 0 || finest == NodeValueOptions::Finest::Dense) return p;
    if (finest == NodeValueOptions::Finest::PointWise) {
        p.last = J - 1;
        return p;
    }
    const std::int64_t chunk = 1 << 14;
    const std::int64_t nChunks = (nodes.count() + chunk - 1) / chunk;
    std::vector<std::int64_t> part(static_cast<std::size_t>(nChunks), 0);
    parallelFor(0, nChunks, [&](std::int64_t ci) {
        std::int64_t terms = 0;
        for (std::int64_t n = ci * chunk; n < std::min(nodes.count(), (ci + 1) * chunk); ++n) {
            const std::array<int, 3> c = wrapped(nodes, g, n);
            if (onLevelGrid(g, J - 1, c)) continue;
            std::int64_t t = 1;
            for (int a = 0; a < 3; ++a)
                if (c[a] % g.stride(a, J - 1) != 0) t *= g.order();
            terms += t;
        }
        part[std::size_t(ci)] = terms;
    });
    std::int64_t terms = 0;
    for (std::int64_t t : part) terms += t;
    p.pointWiseTerms = terms;
    if (terms < 2 * g.order() * g.levelCount(J)) p.last = J - 1;
    return p;
}

/// Values on the compact level-j grid from those of level j-1: scatter, the
/// transform's own subdivision (subdivideLevel), plus the level's details.
std::vector<double> refineLevel(const WaveletField& f, int j, const std::vector<double>& prev) {
    const GridHierarchy& g = f.grid;
    const int n[3] = {g.count(0, j), g.count(1, j), g.count(2, j)};
    const int m[3] = {g.count(0, j - 1), g.count(1, j - 1), g.count(2, j - 1)};
    const bool r[3] = {g.refines(0, j), g.refines(1, j), g.refines(2, j)};
    std::vector<double> next(std::size_t(g.levelCount(j)));
    parallelFor(0, std::int64_t(m[1]) * m[2], [&](std::int64_t row) {
        const int y = int(row % m[1]), z = int(row / m[1]);
        const int Y = r[1] ? 2 * y : y, Z = r[2] ? 2 * z : z;
        const double* src = prev.data() + row * m[0];
        double* dst = next.data() + std::int64_t(n[0]) * (Y + std::int64_t(n[1]) * Z);
        if (r[0]) {
            for (int x = 0; x < m[0]; ++x) dst[2 * x] = src[x];
        } else {
            std::copy_n(src, m[0], dst);
        }
    }, 16);
    subdivideLevel(g, j, next);
    const int s[3] = {g.stride(0, j), g.stride(1, j), g.stride(2, j)};
    const std::int64_t b = f.groupOffset[std::size_t(j * 8)], e = f.groupOffset[std::size_t(j * 8 + 8)];
    parallelFor(b, e, [&](std::int64_t t) {
        int x, y, z;
        g.unlinear(std::int64_t(f.index[std::size_t(t)]), x, y, z);
        next[std::size_t(x / s[0] + std::int64_t(n[0]) * (y / s[1] + std::int64_t(n[1]) * (z / s[2])))] += f.value[std::size_t(t)];
    }, 4096);
    return next;
}

/// Detail kept at padded linear index @p idx of level j and family fam, or 0.
double detailAt(const WaveletField& f, int j, int fam, std::uint64_t idx) {
    const auto b = f.index.begin() + f.groupOffset[std::size_t(j * 8 + fam)];
    const auto e = f.index.begin() + f.groupOffset[std::size_t(j * 8 + fam + 1)];
    const auto it = std::lower_bound(b, e, idx);
    return it != e && *it == idx ? f.value[std::size_t(it - f.index.begin())] : 0.0;
}

}  // namespace

std::vector<std::uint64_t> nodeFinePoints(const AmrNodes& nodes, const GridHierarchy& g) {
    std::vector<std::uint64_t> pts(static_cast<std::size_t>(nodes.count()));
    parallelForRange(0, nodes.count(), [&](std::int64_t b, std::int64_t e) {
        for (std::int64_t n = b; n < e; ++n) {
            const std::array<int, 3> c = wrapped(nodes, g, n);
            pts[std::size_t(n)] = std::uint64_t(g.linear(c[0], c[1], c[2]));
        }
    }, 1 << 14);
    return pts;
}

std::vector<double> nodeValues(const AmrNodes& nodes, const WaveletField& field, const NodeValueOptions& options) {
    if (options.finest == NodeValueOptions::Finest::Sparse) {
        SparseInverseOptions so;
        so.progress = options.progress;
        return valuesAt(field, nodeFinePoints(nodes, field.grid), so);
    }
    const GridHierarchy& g = field.grid;
    const int J = g.maxLevel();
    auto report = [&](double pct) {
        reportProgress(options.progress, pct);
    };
    report(0.0);
    const Plan p = plan(nodes, g, options.finest);
    std::vector<double> w = field.coarse;
    for (int j = 1; j <= p.last; ++j) {
        w = refineLevel(field, j, w);
        report(80.0 * j / std::max(p.last, 1));
    }
    const int L = p.last;
    const int nL[3] = {g.count(0, L), g.count(1, L), g.count(2, L)};
    const int sL[3] = {g.stride(0, L), g.stride(1, L), g.stride(2, L)};
    const int order = g.order();
    std::vector<double> out(std::size_t(nodes.count()));
    // Nodes in key order visit the fine grid in linear order (except those on a
    // periodic duplicate plane), as do the details of each family: one cursor
    // per family per chunk finds a node's detail without searching.
    const std::int64_t chunk = 4096;
    parallelFor(0, (nodes.count() + chunk - 1) / chunk, [&](std::int64_t ci) {
        const std::int64_t nb = ci * chunk, ne = std::min(nodes.count(), nb + chunk);
        std::int64_t cursor[8];
        bool started[8] = {false, false, false, false, false, false, false, false};
        for (std::int64_t n = nb; n < ne; ++n) {
            std::array<int, 3> c = nodes.coord(n);
            bool seam = false;
            for (int a = 0; a < 3; ++a)
                if (g.axis(a).periodic && c[a] == g.axis(a).paddedSize) {
                    c[a] = 0;
                    seam = true;
                }
            if (onLevelGrid(g, L, c)) {
                out[std::size_t(n)] = w[std::size_t(c[0] / sL[0] + std::int64_t(nL[0]) * (c[1] / sL[1] + std::int64_t(nL[1]) * (c[2] / sL[2])))];
                continue;
            }
            // A level-J point (L == J-1): the tensor prediction from the level
            // J-1 values summed in the transform's order (x innermost, then y,
            // then z, each from q = 0 up), plus its detail if kept.
            int idx[3][6], len[3];
            const double* wt[3];
            static const double one = 1.0;
            int fam = 0;
            for (int a = 0; a < 3; ++a) {
                const int k = c[a] / sL[a];
                if (c[a] % sL[a] == 0) {
                    idx[a][0] = k;
                    len[a] = 1;
                    wt[a] = &one;
                    continue;
                }
                fam |= 1 << a;
                const Stencil st = predictionStencil(order, nL[a], k, g.axis(a).periodic);
                len[a] = st.size;
                wt[a] = st.weights;
                for (int q = 0; q < st.size; ++q) {
                    int i = st.start + q;
                    if (g.axis(a).periodic) i = ((i % nL[a]) + nL[a]) % nL[a];
                    idx[a][q] = i;
                }
            }
            double sz = 0.0;
            for (int qz = 0; qz < len[2]; ++qz) {
                double sy = 0.0;
                for (int qy = 0; qy < len[1]; ++qy) {
                    const double* row = w.data() + std::int64_t(nL[0]) * (idx[1][qy] + std::int64_t(nL[1]) * idx[2][qz]);
                    double sx = 0.0;
                    for (int qx = 0; qx < len[0]; ++qx) sx += wt[0][qx] * row[idx[0][qx]];
                    sy += wt[1][qy] * sx;
                }
                sz += wt[2][qz] * sy;
            }
            const std::uint64_t lin = std::uint64_t(g.linear(c[0], c[1], c[2]));
            const std::int64_t gb = field.groupOffset[std::size_t(J * 8 + fam)], ge = field.groupOffset[std::size_t(J * 8 + fam + 1)];
            double d = 0.0;
            if (seam) {
                d = detailAt(field, J, fam, lin);
            } else {
                std::int64_t& at = cursor[fam];
                if (!started[fam]) {
                    at = std::int64_t(std::lower_bound(field.index.begin() + gb, field.index.begin() + ge, lin) - field.index.begin());
                    started[fam] = true;
                }
                while (at < ge && field.index[std::size_t(at)] < lin) ++at;
                if (at < ge && field.index[std::size_t(at)] == lin) d = field.value[std::size_t(at)];
            }
            out[std::size_t(n)] = sz + d;
        }
    });
    report(100.0);
    return out;
}

std::vector<double> nodeValues(const AmrTree& tree, const WaveletField& field) {
    return nodeValues(amrNodes(tree), field);
}

std::int64_t nodeValuesWorkBytes(const AmrNodes& nodes, const GridHierarchy& grid, NodeValueOptions::Finest finest) {
    if (finest == NodeValueOptions::Finest::Sparse)
        return 8 * nodes.count() + valuesAtWorkBytes(grid, nodeFinePoints(nodes, grid));
    const int L = plan(nodes, grid, finest).last;
    return 8 * (grid.levelCount(L) + (L > 0 ? grid.levelCount(L - 1) : 0)) + 8 * nodes.count();
}

}  // namespace wavamr
