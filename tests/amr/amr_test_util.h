#pragma once
// Helpers shared by the amr tests: hand-made kept sets, and an independent
// brute-force completion written from the geometric definition.
#include <algorithm>
#include <array>
#include <cstdint>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "wavamr/amr/tree.h"
#include "wavamr/wavelet/field.h"

namespace amrtest {

using namespace wavamr;

/// A field whose kept details are exactly @p points (fine coordinates; level-0
/// points are always kept). Values are arbitrary (completion ignores them).
inline WaveletField fieldWithKept(const GridHierarchy& g, const std::vector<std::array<int, 3>>& points) {
    std::vector<double> dense(std::size_t(g.paddedCount()), 0.5);
    std::vector<std::uint8_t> keep(std::size_t(g.paddedCount()), 0);
    for (const auto& p : points) keep[std::size_t(g.linear(p[0], p[1], p[2]))] = 1;
    return fieldFromDense(g, dense, keep);
}

/// A field keeping each non-coarse point with probability @p prob.
inline WaveletField randomField(const GridHierarchy& g, double prob, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<double> dense(std::size_t(g.paddedCount()));
    std::vector<std::uint8_t> keep(std::size_t(g.paddedCount()));
    for (std::size_t t = 0; t < dense.size(); ++t) {
        dense[t] = u(rng) - 0.5;
        keep[t] = u(rng) < prob;
    }
    return fieldFromDense(g, dense, keep);
}

/// A field built without anything sized by the fine grid: zero coarse values
/// and one detail per distinct point of @p points (fine coordinates, none on
/// the level-0 grid), each with value @p value. For grids too large for
/// fieldWithKept (16385^3).
inline WaveletField sparseField(const GridHierarchy& g, std::vector<std::array<int, 3>> points, double value = 1.0) {
    WaveletField f;
    f.grid = g;
    f.coarse.assign(std::size_t(g.levelCount(0)), 0.0);
    std::vector<std::array<std::int64_t, 3>> order;  // (level, family, linear)
    for (const auto& p : points) {
        const int l = g.pointLevel(p[0], p[1], p[2]);
        if (l == 0) continue;
        order.push_back({l, g.family(p[0], p[1], p[2]), g.linear(p[0], p[1], p[2])});
    }
    std::sort(order.begin(), order.end());
    order.erase(std::unique(order.begin(), order.end()), order.end());
    const int J = g.maxLevel();
    f.groupOffset.assign(std::size_t((J + 1) * 8 + 1), 0);
    for (const auto& o : order) {
        f.index.push_back(std::uint64_t(o[2]));
        f.value.push_back(value);
        ++f.groupOffset[std::size_t(o[0] * 8 + o[1] + 1)];
    }
    for (std::size_t i = 1; i < f.groupOffset.size(); ++i) f.groupOffset[i] += f.groupOffset[i - 1];
    f.validate("sparseField");
    return f;
}

/// Points around @p centre down to the finest level: per level j >= 1, the
/// level-j points of the 3x3x3 block of level-j spacings around it (clamped
/// to the padded grid) — a few hundred details at most.
inline std::vector<std::array<int, 3>> spotPoints(const GridHierarchy& g, std::array<int, 3> centre) {
    std::vector<std::array<int, 3>> pts;
    for (int j = 1; j <= g.maxLevel(); ++j) {
        int s[3], c[3];
        for (int a = 0; a < 3; ++a) {
            s[a] = g.axis(a).size > 1 ? g.stride(a, j) : 0;
            c[a] = s[a] ? centre[a] / s[a] * s[a] : 0;
        }
        for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    std::array<int, 3> p{c[0] + dx * s[0], c[1] + dy * s[1], c[2] + dz * s[2]};
                    bool ok = true;
                    for (int a = 0; a < 3; ++a) ok &= p[a] >= 0 && p[a] < g.axis(a).paddedSize;
                    if (ok && g.pointLevel(p[0], p[1], p[2]) == j) pts.push_back(p);
                }
    }
    return pts;
}

/// (level, lower corner fine coordinates) of each leaf, as a sorted set.
using LeafSet = std::set<std::pair<int, std::array<int, 3>>>;

inline LeafSet leafSet(const AmrTree& t) {
    LeafSet s;
    for (std::int64_t i = 0; i < t.leafCount(); ++i) s.insert({t.leafLevel(i), t.leafLower(i)});
    return s;
}

/// Brute force: a level-l cell is split iff its closed box holds a kept point
/// of a finer level (tested coordinate-wise, with periodic wrap); a leaf is an
/// unsplit cell whose parent is split (or a root). O(cells x kept points).
inline LeafSet bruteForceLeaves(const WaveletField& f) {
    const GridHierarchy& g = f.grid;
    const int J = g.maxLevel();
    std::vector<std::pair<int, std::array<int, 3>>> kept;  // (level, point)
    for (std::size_t t = 0; t < f.index.size(); ++t) {
        int x, y, z;
        g.unlinear(std::int64_t(f.index[t]), x, y, z);
        kept.push_back({g.pointLevel(x, y, z), {x, y, z}});
    }
    auto inClosure = [&](int l, const std::array<int, 3>& lo, const std::array<int, 3>& p) {
        for (int a = 0; a < 3; ++a) {
            const AxisLayout& ax = g.axis(a);
            if (ax.size <= 1) continue;
            const int ext = g.stride(a, l);
            int d = p[a] - lo[a];
            if (ax.periodic) d = ((d % ax.paddedSize) + ax.paddedSize) % ax.paddedSize;
            if (d < 0 || d > ext) return false;
        }
        return true;
    };
    auto split = [&](int l, const std::array<int, 3>& lo) {
        for (const auto& k : kept)
            if (k.first > l && inClosure(l, lo, k.second)) return true;
        return false;
    };
    auto cellsOf = [&](int l) {
        std::vector<std::array<int, 3>> cells;
        int n[3], s[3];
        for (int a = 0; a < 3; ++a) {
            const AxisLayout& ax = g.axis(a);
            s[a] = g.stride(a, l);
            if (ax.size <= 1) n[a] = 1;
            else if (ax.periodic) n[a] = ax.paddedSize / s[a];
            else n[a] = (ax.paddedSize - 1) / s[a];
        }
        for (int z = 0; z < n[2]; ++z)
            for (int y = 0; y < n[1]; ++y)
                for (int x = 0; x < n[0]; ++x) cells.push_back({x * s[0], y * s[1], z * s[2]});
        return cells;
    };
    LeafSet leaves;
    for (int l = 0; l <= J; ++l)
        for (const auto& lo : cellsOf(l)) {
            if (l < J && split(l, lo)) continue;
            if (l > 0) {
                std::array<int, 3> plo;
                for (int a = 0; a < 3; ++a) {
                    const int s = g.axis(a).size <= 1 ? 1 : g.stride(a, l - 1);
                    plo[a] = lo[a] / s * s;
                }
                if (!split(l - 1, plo)) continue;
            }
            leaves.insert({l, lo});
        }
    return leaves;
}

}  // namespace amrtest
