#include "wavamr/wavelet/evaluate.h"

#include <algorithm>
#include <cmath>

#include "wavamr/error.h"
#include "wavamr/wavelet/transform.h"

namespace wavamr {

std::vector<double> partialInverse(const WaveletField& field, int level) {
    const GridHierarchy& g = field.grid;
    if (level < 0 || level > g.maxLevel()) throw InputError("level " + std::to_string(level) + " is not in 0.." + std::to_string(g.maxLevel()));
    // Level by level on compact arrays of the level grids (never the fine grid):
    // the level-(j-1) values go to their positions on the level-j grid, the
    // subdivision predicts the others, and the level-j details are added. The
    // same operations as inverseTransform, so the same values.
    std::vector<double> prev = field.coarse;
    for (int j = 1; j <= level; ++j) {
        const int n[3] = {g.count(0, j), g.count(1, j), g.count(2, j)};
        const int np[3] = {g.count(0, j - 1), g.count(1, j - 1), g.count(2, j - 1)};
        int r[3];  // 2 where the axis is refined from j-1 to j, else 1
        for (int a = 0; a < 3; ++a) r[a] = g.refines(a, j) ? 2 : 1;
        std::vector<double> cur(std::size_t(g.levelCount(j)), 0.0);
        for (int k = 0; k < np[2]; ++k)
            for (int jj = 0; jj < np[1]; ++jj)
                for (int i = 0; i < np[0]; ++i)
                    cur[std::size_t(i * r[0] + std::int64_t(n[0]) * (jj * r[1] + std::int64_t(n[1]) * (k * r[2])))] =
                        prev[std::size_t(i + std::int64_t(np[0]) * (jj + std::int64_t(np[1]) * k))];
        subdivideLevel(g, j, cur);
        const int s[3] = {g.stride(0, j), g.stride(1, j), g.stride(2, j)};
        for (std::int64_t t = field.groupOffset[std::size_t(j * 8)]; t < field.groupOffset[std::size_t(j * 8 + 8)]; ++t) {
            int x, y, z;
            g.unlinear(std::int64_t(field.index[std::size_t(t)]), x, y, z);
            double& c = cur[std::size_t(x / s[0] + std::int64_t(n[0]) * (y / s[1] + std::int64_t(n[1]) * (z / s[2])))];
            c = field.value[std::size_t(t)] + c;
        }
        prev.swap(cur);
    }
    return prev;
}

FieldEvaluator::FieldEvaluator(const WaveletField& field, EvaluateOptions options)
    : field_(field), opt_(options) {
    const GridHierarchy& g = field.grid;
    coarseLevel_ = options.coarseLevel < 0 ? 0 : std::min(options.coarseLevel, g.maxLevel());
    for (int a = 0; a < 3; ++a) basis_[a] = AxisBasis(g, a);
    coarseValues_ = coarseLevel_ == 0 ? field.coarse : partialInverse(field, coarseLevel_);
    // Details finer than the coarse level, by index.
    const std::int64_t first = field.groupOffset[std::size_t((coarseLevel_ + 1) * 8)];
    details_.reserve(std::size_t(field.detailCount() - first));
    for (std::int64_t t = first; t < field.detailCount(); ++t)
        details_.emplace(field.index[std::size_t(t)], field.value[std::size_t(t)]);
}

namespace {
struct Candidate {
    int k;        ///< index on the level's grid along the axis
    int fine;     ///< fine coordinate
    bool odd;     ///< odd on a refined axis (not on the next coarser grid)
    double w;
};
}  // namespace

double FieldEvaluator::at(double x, double y, double z, std::int64_t* terms) const {
    const GridHierarchy& g = field_.grid;
    const double pos[3] = {x, y, z};
    Candidate cand[3][64];
    int nc[3];
    std::int64_t nterms = 0;

    auto collect = [&](int j, double cutoff) {
        for (int a = 0; a < 3; ++a) {
            const AxisBasis& b = basis_[a];
            const int la = g.axisLevel(a, j);
            const int s = b.stride(la);
            const int count = b.count(la);
            const bool refined = g.refines(a, j);
            nc[a] = 0;
            if (b.fineSize() == 1) {
                cand[a][nc[a]++] = {0, 0, false, 1.0};
                continue;
            }
            const int reach = b.reach(la) + 1;
            int k0 = int(std::floor((pos[a] - reach) / s));
            int k1 = int(std::ceil((pos[a] + reach) / s));
            if (!b.periodic()) {
                k0 = std::max(k0, 0);
                k1 = std::min(k1, count - 1);
            } else if (k1 - k0 + 1 > count) {
                k0 = 0;
                k1 = count - 1;
            }
            for (int kk = k0; kk <= k1 && nc[a] < 64; ++kk) {
                const int k = b.periodic() ? ((kk % count) + count) % count : kk;
                if (cutoff > 0) {
                    double d = std::abs(pos[a] - double(k) * s);
                    if (b.periodic()) d = std::min(d, b.fineSize() - d);
                    if (d > cutoff * s) continue;
                }
                const double w = b.value(la, k, pos[a]);
                if (w == 0.0) continue;
                cand[a][nc[a]++] = {k, k * s, refined && (k & 1), w};
            }
        }
    };

    // Scaling functions of the coarse level.
    const int L = coarseLevel_;
    collect(L, opt_.scalingCutoff);
    const std::int64_t cx = g.count(0, L), cy = g.count(1, L);
    double sum = 0.0;
    for (int qz = 0; qz < nc[2]; ++qz)
        for (int qy = 0; qy < nc[1]; ++qy) {
            const double wyz = cand[2][qz].w * cand[1][qy].w;
            const std::int64_t rowBase = cx * (cand[1][qy].k + cy * cand[2][qz].k);
            for (int qx = 0; qx < nc[0]; ++qx) {
                sum += coarseValues_[std::size_t(rowBase + cand[0][qx].k)] * wyz * cand[0][qx].w;
                ++nterms;
            }
        }
    // Wavelets of the finer levels.
    for (int j = L + 1; j <= g.maxLevel(); ++j) {
        collect(j, opt_.waveletCutoff);
        for (int qz = 0; qz < nc[2]; ++qz)
            for (int qy = 0; qy < nc[1]; ++qy)
                for (int qx = 0; qx < nc[0]; ++qx) {
                    if (!(cand[0][qx].odd || cand[1][qy].odd || cand[2][qz].odd)) continue;
                    const auto it = details_.find(
                        std::uint64_t(g.linear(cand[0][qx].fine, cand[1][qy].fine, cand[2][qz].fine)));
                    if (it == details_.end()) continue;
                    sum += it->second * cand[0][qx].w * cand[1][qy].w * cand[2][qz].w;
                    ++nterms;
                }
    }
    if (terms) *terms = nterms;
    return sum;
}

double FieldEvaluator::atWorld(double x, double y, double z) const {
    return at((x - field_.origin[0]) / field_.spacing[0], (y - field_.origin[1]) / field_.spacing[1],
              (z - field_.origin[2]) / field_.spacing[2]);
}

}  // namespace wavamr
