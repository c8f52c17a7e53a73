#include "wavamr/render/wavelet_sampler.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <string>

#include "wavamr/error.h"
#include "wavamr/wavelet/basis.h"
#include "wavamr/wavelet/evaluate.h"

namespace wavamr {

namespace {
// floor and ceil of doubles in int range, without relying on SSE4.1's roundsd
// (the baseline x86-64 build would call libm for std::floor).
inline int fastFloor(double x) {
    const int i = int(x);
    return i - (x < double(i));
}
inline int fastCeil(double x) {
    const int i = int(x);
    return i + (x > double(i));
}
int mod(int a, int b) {
    const int r = a % b;
    return r < 0 ? r + b : r;
}
}  // namespace

int chooseCoarseLevel(const GridHierarchy& grid, int n) {
    if (n < 2) throw InputError("--coarse must be at least 2");
    int best = 0;
    double bestScore = INFINITY;
    for (int j = 0; j <= grid.maxLevel(); ++j) {
        double score = 0;
        for (int a = 0; a < 3; ++a)
            if (grid.axis(a).size > 1) score += std::abs(std::log(double(grid.count(a, j)) / n));
        if (score <= bestScore + 1e-12) {
            best = j;
            bestScore = score;
        }
    }
    return best;
}

inline double WaveletSampler::LevelTable::lookup(int kw, double offset) const {
    int i = fastFloor(offset);
    if (i < -halfWidth) i = -halfWidth;
    if (i > halfWidth - 1) i = halfWidth - 1;
    const double f = offset - i;
    const double* v = values.data() + std::size_t(kw) * std::size_t(2 * halfWidth + 1) + std::size_t(halfWidth + i);
    return v[0] + f * (v[1] - v[0]);
}

WaveletSampler::WaveletSampler(const WaveletField& field, const WaveletSamplerOptions& options)
    : field_(field), opt_(options) {
    const GridHierarchy& g = field.grid;
    for (int a = 0; a < 3; ++a)
        if (g.axis(a).size < 2)
            throw InputError("the wavelet renderer needs a 3-D field (at least 2 points per axis); this one is " +
                             std::to_string(g.axis(0).size) + "x" + std::to_string(g.axis(1).size) + "x" +
                             std::to_string(g.axis(2).size));
    if (!(opt_.scalingCutoff >= 0 && std::isfinite(opt_.scalingCutoff))) throw InputError("--scaling-cutoff must be >= 0");
    if (!(opt_.waveletCutoff >= 0 && std::isfinite(opt_.waveletCutoff))) throw InputError("--wavelet-cutoff must be >= 0");
    if (!(opt_.screenSpacePixels >= 0 && std::isfinite(opt_.screenSpacePixels))) throw InputError("--screen-space must be >= 0");
    J_ = g.maxLevel();
    if (opt_.coarseLevel > J_)
        throw InputError("coarse level " + std::to_string(opt_.coarseLevel) + " is past the finest level " + std::to_string(J_));
    L_ = opt_.coarseLevel >= 0 ? opt_.coarseLevel : chooseCoarseLevel(g, opt_.coarseSize);
    auto progress = [&](double p) {
        if (opt_.progress) opt_.progress(p);
    };

    // Per-axis geometry and the 1-D function tables.
    for (int a = 0; a < 3; ++a) {
        const AxisLayout& ax = g.axis(a);
        periodic_[a] = ax.periodic;
        fineSize_[a] = ax.paddedSize;
        blockSize_[a] = g.stride(a, L_);
        coarseCount_[a] = g.count(a, L_);
        nb_[a] = std::max(1, (ax.size - 1 + blockSize_[a] - 1) / blockSize_[a]);
        const AxisBasis basis(g, a);
        tables_[a].resize(std::size_t(basis.levels() + 1));
        for (int la = 0; la <= basis.levels(); ++la) {
            LevelTable& T = tables_[a][std::size_t(la)];
            T.stride = basis.stride(la);
            T.inverseStride = 1.0 / T.stride;
            T.count = basis.count(la);
            T.radius = basis.reach(la) + 1;
            T.halfWidth = basis.reach(la) + 1;
            if (ax.periodic && 2 * (basis.reach(la) + 1) + blockSize_[a] + 2 >= ax.paddedSize) {
                T.halfWidth = ax.paddedSize;
                T.wrapCheck = true;
            }
            const int w = 2 * T.halfWidth + 1;
            T.values.assign(std::size_t(T.count) * std::size_t(w), 0.0);
            T.nonzeroLo.assign(std::size_t(T.count), 0);
            T.nonzeroHi.assign(std::size_t(T.count), 0);
            for (int k = 0; k < T.count; ++k) {
                int lo = T.halfWidth, hi = -T.halfWidth;
                for (int o = -T.halfWidth; o <= T.halfWidth; ++o) {
                    const double v = basis.sample(la, k, k * T.stride + o);
                    T.values[std::size_t(k) * std::size_t(w) + std::size_t(o + T.halfWidth)] = v;
                    if (v != 0.0) {
                        lo = std::min(lo, o);
                        hi = std::max(hi, o);
                    }
                }
                T.nonzeroLo[std::size_t(k)] = std::min(lo, 0);
                T.nonzeroHi[std::size_t(k)] = std::max(hi, 0);
            }
            const int cand = T.wrapCheck ? T.count : int(std::floor(2 * T.radius / T.stride)) + 2;
            maxCandidates_ = std::max(maxCandidates_, cand);
        }
    }
    for (int a = 0; a < 3; ++a) {
        bounds_.lo[a] = field.origin[std::size_t(a)];
        bounds_.hi[a] = field.origin[std::size_t(a)] + field.spacing[std::size_t(a)] * (g.axis(a).size - 1);
    }
    // Per-level world step and wavelet support width.
    levelStep_.assign(std::size_t(J_ + 1), 0.0);
    levelSupport_.assign(std::size_t(J_ + 1), 0.0);
    for (int j = 0; j <= J_; ++j) {
        double step = INFINITY, support = 0;
        for (int a = 0; a < 3; ++a) {
            const LevelTable& T = tables_[a][std::size_t(g.axisLevel(a, j))];
            step = std::min(step, T.stride * field.spacing[std::size_t(a)]);
            double r = T.radius;
            if (opt_.waveletCutoff > 0) r = std::min(r, opt_.waveletCutoff * T.stride);
            support = std::max(support, 2 * r * field.spacing[std::size_t(a)]);
        }
        levelStep_[std::size_t(j)] = step;
        levelSupport_[std::size_t(j)] = support;
    }
    finestStep_ = levelStep_[std::size_t(J_)];
    progress(5);

    // Coarse mesh: partial inverse to level L, corner coefficients per block.
    coarse_ = L_ == 0 ? field.coarse : partialInverse(field, L_);
    progress(40);
    const std::int64_t nblocks = std::int64_t(nb_[0]) * nb_[1] * nb_[2];
    blocks_.resize(std::size_t(nblocks));
    const std::int64_t cx = coarseCount_[0], cy = coarseCount_[1];
    for (int bz = 0; bz < nb_[2]; ++bz)
        for (int by = 0; by < nb_[1]; ++by)
            for (int bx = 0; bx < nb_[0]; ++bx) {
                CoarseMeshNode& node = blocks_[std::size_t(bx + nb_[0] * (by + std::int64_t(nb_[1]) * bz))];
                for (int c = 0; c < 8; ++c) {
                    int k[3] = {bx + (c & 1), by + ((c >> 1) & 1), bz + (c >> 2)};
                    for (int a = 0; a < 3; ++a)
                        if (periodic_[a]) k[a] = mod(k[a], coarseCount_[a]);
                    node.scaling[c] = coarse_[std::size_t(k[0] + cx * (k[1] + cy * k[2]))];
                }
                node.firstNode = 0;
                node.finestLevel = L_;
            }

    // Wavelet nodes: every detail above L, in every block its support overlaps.
    const int nfl = J_ - L_;
    levelStart_.assign(std::size_t(nblocks) * std::size_t(nfl + 1), 0);
    const std::int64_t first = field.groupOffset[std::size_t((L_ + 1) * 8)];
    details_ = field.detailCount() - first;
    struct AxisHit {
        int b, k;
    };
    std::vector<AxisHit> hits[3];
    // For detail t of level j: the blocks (and the centre's image) per axis.
    auto axisHits = [&](int a, int j, int x) {
        hits[a].clear();
        const LevelTable& T = tables_[a][std::size_t(g.axisLevel(a, j))];
        const int s = T.stride, B = blockSize_[a];
        const int k = x / s;
        // Where the function can be nonzero: the open interval between the
        // zero samples next to its nonzero ones, cut to the closed cutoff
        // interval. A block [bB, (b+1)B] is hit if a point of it is inside.
        const double openLo = x + T.nonzeroLo[std::size_t(k)] - 1, openHi = x + T.nonzeroHi[std::size_t(k)] + 1;
        int blo = int(std::floor(openLo / B)), bhi = int(std::ceil(openHi / B)) - 1;
        if (opt_.waveletCutoff > 0) {
            const double r = opt_.waveletCutoff * s;
            if (x - r > openLo) blo = int(std::ceil((x - r) / B)) - 1;
            if (x + r < openHi) bhi = int(std::floor((x + r) / B));
        }
        if (!periodic_[a]) {
            for (int b = std::max(blo, 0); b <= std::min(bhi, nb_[a] - 1); ++b) hits[a].push_back({b, k});
            return;
        }
        const int n = fineSize_[a], perLevel = n / s;
        if (bhi - blo + 1 >= coarseCount_[a]) {
            for (int b = 0; b < nb_[a]; ++b) {
                const double centre = (b + 0.5) * B;
                const int m = int(std::lround((centre - x) / n));
                hits[a].push_back({b, k + m * perLevel});
            }
            return;
        }
        for (int bu = blo; bu <= bhi; ++bu) {
            const int b = mod(bu, coarseCount_[a]);
            if (b >= nb_[a]) continue;
            const int shift = (b - bu) / coarseCount_[a];  // periods between the unwrapped and the stored block
            hits[a].push_back({b, k + shift * perLevel});
        }
    };
    std::vector<std::int64_t> counts(std::size_t(nblocks) * std::size_t(std::max(nfl, 1)), 0);
    for (int pass = 0; pass < 2; ++pass) {
        for (int j = L_ + 1; j <= J_; ++j) {
            const std::int64_t b0 = field.groupOffset[std::size_t(j * 8 + 1)], b1 = field.groupOffset[std::size_t(j * 8 + 8)];
            for (std::int64_t t = b0; t < b1; ++t) {
                int xyz[3];
                g.unlinear(std::int64_t(field.index[std::size_t(t)]), xyz[0], xyz[1], xyz[2]);
                for (int a = 0; a < 3; ++a) axisHits(a, j, xyz[a]);
                int family = 0;
                for (int a = 0; a < 3; ++a)
                    if (g.refines(a, j) && ((xyz[a] / tables_[a][std::size_t(g.axisLevel(a, j))].stride) & 1)) family |= 1 << a;
                for (const AxisHit& hz : hits[2])
                    for (const AxisHit& hy : hits[1])
                        for (const AxisHit& hx : hits[0]) {
                            const std::int64_t b = hx.b + nb_[0] * (hy.b + std::int64_t(nb_[1]) * hz.b);
                            std::int64_t& slot = counts[std::size_t(b * nfl + (j - L_ - 1))];
                            if (pass == 0) {
                                ++slot;
                            } else {
                                WaveletNode& w = nodes_[std::size_t(slot++)];
                                w.coefficient = field.value[std::size_t(t)];
                                w.k[0] = hx.k;
                                w.k[1] = hy.k;
                                w.k[2] = hz.k;
                                w.level = std::uint8_t(j);
                                w.family = std::uint8_t(family);
                            }
                        }
            }
            progress(40 + 30 * pass + 30.0 * (j - L_) / std::max(1, nfl));
        }
        if (pass == 0) {
            // Offsets: blocks in order, levels in order within a block.
            std::int64_t total = 0;
            for (std::int64_t b = 0; b < nblocks; ++b) {
                blocks_[std::size_t(b)].firstNode = total;
                for (int l = 0; l < nfl; ++l) {
                    levelStart_[std::size_t(b * (nfl + 1) + l)] = total;
                    const std::int64_t c = counts[std::size_t(b * nfl + l)];
                    if (c > 0) blocks_[std::size_t(b)].finestLevel = L_ + 1 + l;
                    counts[std::size_t(b * nfl + l)] = total;  // becomes the fill cursor
                    total += c;
                }
                levelStart_[std::size_t(b * (nfl + 1) + nfl)] = total;
            }
            nodes_.resize(std::size_t(total));
        }
    }
    // Macro cells.
    for (int a = 0; a < 3; ++a) {
        nm_[a] = (nb_[a] + kMacro - 1) / kMacro;
        inverseBlock_[a] = 1.0 / blockSize_[a];
    }
    buildStepLevels();
    macroMin_.assign(std::size_t(nm_[0]) * nm_[1] * nm_[2], J_ + 1);
    macroMax_.assign(macroMin_.size(), -1);
    for (int bz = 0; bz < nb_[2]; ++bz)
        for (int by = 0; by < nb_[1]; ++by)
            for (int bx = 0; bx < nb_[0]; ++bx) {
                const int lev = stepLevel_[std::size_t(bx + nb_[0] * (by + std::int64_t(nb_[1]) * bz))];
                const std::size_t m = std::size_t(bx / kMacro + nm_[0] * (by / kMacro + std::int64_t(nm_[1]) * (bz / kMacro)));
                macroMin_[m] = std::min(macroMin_[m], lev);
                macroMax_[m] = std::max(macroMax_[m], lev);
            }
    buildBlockBounds();
    // Cache cells: cubes of C = min(B, kCacheCell) fine cells per axis (B and
    // C powers of two, so C divides B) tiling each block.
    useCache_ = opt_.cellCache && opt_.scalingCutoff == 0 && opt_.waveletCutoff == 0;
    cellPoints_ = 1;
    for (int a = 0; a < 3; ++a) {
        cellSize_[a] = std::min(blockSize_[a], kCacheCell);
        cellsPerBlock_[a] = (blockSize_[a] + cellSize_[a] - 1) / cellSize_[a];
        cellPoints_ *= cellSize_[a] + 1;
        cellCount_[a] = nb_[a] * cellsPerBlock_[a];
        inverseCell_[a] = 1.0 / cellSize_[a];
    }
    static std::atomic<std::uint64_t> nextSerial{1};
    serial_ = nextSerial++;
    progress(100);
}

/// Per-thread direct-mapped cache of cell values (one per thread, reset when a
/// thread meets another sampler). What it holds never changes a value: a miss
/// recomputes the same numbers.
/// Per-thread direct-mapped cache of cell values (one per thread, reset when a
/// thread meets another sampler). What it holds never changes a value: a miss
/// recomputes the same numbers.
struct WaveletSampler::CellCache {
    std::uint64_t serial = 0;
    int points = 0, bits = 0;
    std::vector<std::uint64_t> keys;  ///< global cell id * 64 + level; ~0: empty
    std::vector<std::int32_t> terms;
    std::vector<double> values;       ///< entries x points
    void reset(std::uint64_t s, int p, int b) {
        serial = s;
        points = p;
        bits = b;
        const std::size_t entries = std::size_t(1) << b;
        keys.assign(entries, ~std::uint64_t(0));
        terms.assign(entries, 0);
        values.assign(entries * std::size_t(p), 0.0);
    }
};

namespace {
/// Entries of the cell cache: a power of two, about 1 MB of values (the
/// cells a tile's rays revisit stay in a core's L2), 256..4096.
int cacheBits(int points) {
    int bits = 8;
    while (bits < 12 && (std::int64_t(1) << (bits + 1)) * points * 8 <= (1 << 20)) ++bits;
    return bits;
}
}  // namespace

std::int64_t WaveletSampler::cellCacheWorkBytesPerThread() const {
    if (!useCache_) return 0;
    // Entries, plus the fill scratch: per axis (C+1) candidate lists and the
    // window weights, and the two partial-sum arrays (bounded by the window).
    std::int64_t w = 0;
    for (int a = 0; a < 3; ++a) w = std::max<std::int64_t>(w, maxCandidates_ + cellSize_[a] + 1);
    const std::int64_t entries = (std::int64_t(1) << cacheBits(cellPoints_)) * (std::int64_t(cellPoints_) * 8 + 8 + 4);
    const std::int64_t scratch = 3 * (kCacheCell + 1) * (w * 8 + 2 * maxCandidates_ * 12) + 3 * w * w * w * 8;
    return entries + scratch;
}

void WaveletSampler::buildStepLevels() {
    const GridHierarchy& g = field_.grid;
    stepLevel_.resize(blocks_.size());
    for (std::size_t b = 0; b < blocks_.size(); ++b) stepLevel_[b] = std::int8_t(blocks_[b].finestLevel);
    if (!opt_.coarseSteps || L_ == 0) return;
    // A block without wavelets above L holds the level-j* interpolant, j* the
    // finest level <= L of a detail whose support reaches the block (0 if
    // none): its steps follow level j*. Per level j <= L, on the level-j grid
    // (at most the coarse grid's size): mark the details' points, dilate by
    // their support's reach (R level-j spacings per axis, rounded up: a
    // superset, so steps are never coarser than the field's level), and
    // read the mark of the level-j cell that holds each block.
    std::vector<std::int8_t> level(blocks_.size(), 0);
    for (int j = 1; j <= L_; ++j) {
        const std::int64_t t0 = field_.groupOffset[std::size_t(j * 8 + 1)], t1 = field_.groupOffset[std::size_t(j * 8 + 8)];
        if (t0 == t1) continue;
        int n[3], s[3], R[3];
        for (int a = 0; a < 3; ++a) {
            n[a] = g.count(a, j);
            s[a] = g.stride(a, j);
            R[a] = int(std::ceil(tables_[a][std::size_t(g.axisLevel(a, j))].radius / s[a]));
        }
        const std::size_t cells = std::size_t(n[0]) * n[1] * n[2];
        std::vector<std::uint8_t> mark(cells, 0), next(cells, 0);
        for (std::int64_t t = t0; t < t1; ++t) {
            int x[3];
            g.unlinear(std::int64_t(field_.index[std::size_t(t)]), x[0], x[1], x[2]);
            mark[std::size_t(x[0] / s[0] + n[0] * (x[1] / s[1] + std::int64_t(n[1]) * (x[2] / s[2])))] = 1;
        }
        // Cell c (points c..c+1) meets a support [k - R, k + R] iff k in [c - R, c + 1 + R].
        for (int a = 0; a < 3; ++a) {
            const std::int64_t stride = a == 0 ? 1 : a == 1 ? n[0] : std::int64_t(n[0]) * n[1];
            std::fill(next.begin(), next.end(), 0);
            for (std::size_t i = 0; i < cells; ++i) {
                if (!mark[i]) continue;
                const int k = int((std::int64_t(i) / stride) % n[a]);
                const std::int64_t rowBase = std::int64_t(i) - std::int64_t(k) * stride;
                for (int c = k - R[a] - 1; c <= k + R[a]; ++c) {
                    int cc = c;
                    if (periodic_[a]) cc = mod(c, n[a]);
                    else if (c < 0 || c >= n[a]) continue;
                    next[std::size_t(rowBase + std::int64_t(cc) * stride)] = 1;
                }
            }
            mark.swap(next);
        }
        for (int bz = 0; bz < nb_[2]; ++bz)
            for (int by = 0; by < nb_[1]; ++by)
                for (int bx = 0; bx < nb_[0]; ++bx) {
                    const int c[3] = {std::min(bx * blockSize_[0] / s[0], n[0] - 1), std::min(by * blockSize_[1] / s[1], n[1] - 1),
                                      std::min(bz * blockSize_[2] / s[2], n[2] - 1)};
                    if (mark[std::size_t(c[0] + n[0] * (c[1] + std::int64_t(n[1]) * c[2]))])
                        level[std::size_t(bx + nb_[0] * (by + std::int64_t(nb_[1]) * bz))] = std::int8_t(j);
                }
    }
    for (std::size_t b = 0; b < blocks_.size(); ++b)
        if (blocks_[b].finestLevel == L_) stepLevel_[b] = level[b];
}

void WaveletSampler::buildBlockBounds() {
    if (opt_.scalingCutoff > 0 || opt_.waveletCutoff > 0) return;  // the partition of unity needs exact supports
    const GridHierarchy& g = field_.grid;
    std::vector<double> scratch(static_cast<std::size_t>(maxCandidates_));
    std::vector<int> iscratch(static_cast<std::size_t>(maxCandidates_));
    // Per axis: Lambda_a = max over fine points of sum_k |phi_k| (linear in
    // between: the largest is at a fine point), and the functions' sum (1).
    double lambda = 1.0;
    for (int a = 0; a < 3; ++a) {
        double la = 0.0;
        for (int u = 0; u < g.axis(a).size; ++u) {
            Candidates c;
            c.kw = iscratch.data();
            c.v = scratch.data();
            candidates(a, L_, double(u), 0.0, c);
            double sum = 0.0, abs = 0.0;
            for (int i = 0; i < c.n; ++i) {
                sum += c.v[i];
                abs += std::abs(c.v[i]);
            }
            if (!(std::abs(sum - 1.0) < 1e-9)) return;  // not a partition of unity here: no bounds
            la = std::max(la, abs);
        }
        lambda *= la;
    }
    // Per axis and block: the level-L indices whose functions reach the block.
    std::array<std::vector<std::vector<int>>, 3> window;
    for (int a = 0; a < 3; ++a) {
        const LevelTable& T = tables_[a][std::size_t(g.axisLevel(a, L_))];
        const int sL = T.stride, B = blockSize_[a];
        window[a].resize(std::size_t(nb_[a]));
        for (int b = 0; b < nb_[a]; ++b) {
            std::vector<int>& w = window[a][std::size_t(b)];
            if (periodic_[a] && 2 * T.radius >= fineSize_[a] - sL) {
                for (int k = 0; k < T.count; ++k) w.push_back(k);
                continue;
            }
            const int k0 = fastCeil((double(b) * B - T.radius) / sL), k1 = fastFloor((double(b + 1) * B + T.radius) / sL);
            for (int k = k0; k <= k1; ++k) {
                if (periodic_[a]) w.push_back(mod(k, T.count));
                else if (k >= 0 && k < T.count) w.push_back(k);
            }
            std::sort(w.begin(), w.end());
            w.erase(std::unique(w.begin(), w.end()), w.end());
        }
    }
    // Separable min/max of the level-L values over the windows: x, then y, then z.
    const int c0 = coarseCount_[0], c1 = coarseCount_[1], c2 = coarseCount_[2];
    std::vector<double> mnX(std::size_t(nb_[0]) * c1 * c2), mxX(mnX.size());
    parallelFor(0, std::int64_t(c1) * c2, [&](std::int64_t row) {
        const double* r = coarse_.data() + row * c0;
        for (int b = 0; b < nb_[0]; ++b) {
            double mn = INFINITY, mx = -INFINITY;
            for (int k : window[0][std::size_t(b)]) {
                mn = std::min(mn, r[k]);
                mx = std::max(mx, r[k]);
            }
            mnX[std::size_t(row * nb_[0] + b)] = mn;
            mxX[std::size_t(row * nb_[0] + b)] = mx;
        }
    }, 64);
    std::vector<double> mnY(std::size_t(nb_[0]) * nb_[1] * c2), mxY(mnY.size());
    parallelFor(0, c2, [&](std::int64_t z) {
        for (int by = 0; by < nb_[1]; ++by)
            for (int bx = 0; bx < nb_[0]; ++bx) {
                double mn = INFINITY, mx = -INFINITY;
                for (int k : window[1][std::size_t(by)]) {
                    const std::size_t i = std::size_t((z * c1 + k) * nb_[0] + bx);
                    mn = std::min(mn, mnX[i]);
                    mx = std::max(mx, mxX[i]);
                }
                mnY[std::size_t((z * nb_[1] + by) * nb_[0] + bx)] = mn;
                mxY[std::size_t((z * nb_[1] + by) * nb_[0] + bx)] = mx;
            }
    }, 1);
    // Largest |psi| per level: the product of the axes' largest table values.
    std::vector<double> psiMax(std::size_t(J_ + 1), 0.0);
    for (int j = L_ + 1; j <= J_; ++j) {
        double m = 1.0;
        for (int a = 0; a < 3; ++a) {
            double ma = 0.0;
            for (double v : tables_[a][std::size_t(g.axisLevel(a, j))].values) ma = std::max(ma, std::abs(v));
            m *= ma;
        }
        psiMax[std::size_t(j)] = m;
    }
    const int nfl = J_ - L_;
    blockBounds_.resize(blocks_.size());
    parallelFor(0, std::int64_t(blocks_.size()), [&](std::int64_t b) {
        const int bx = int(b % nb_[0]), by = int((b / nb_[0]) % nb_[1]), bz = int(b / (std::int64_t(nb_[0]) * nb_[1]));
        double mn = INFINITY, mx = -INFINITY;
        for (int k : window[2][std::size_t(bz)]) {
            const std::size_t i = std::size_t((std::int64_t(k) * nb_[1] + by) * nb_[0] + bx);
            mn = std::min(mn, mnY[i]);
            mx = std::max(mx, mxY[i]);
        }
        const double mid = 0.5 * (mn + mx), half = 0.5 * (mx - mn);
        double w = 0.0;
        const std::int64_t* starts = levelStart_.data() + b * (nfl + 1);
        for (int j = L_ + 1; j <= J_; ++j)
            for (std::int64_t t = starts[j - L_ - 1]; t < starts[j - L_]; ++t)
                w += std::abs(nodes_[std::size_t(t)].coefficient) * psiMax[std::size_t(j)];
        const double r = half * lambda + w;
        blockBounds_[std::size_t(b)] = {mid - r, mid + r};
    }, 256);
    macroBounds_.assign(macroMin_.size(), {INFINITY, -INFINITY});
    for (int bz = 0; bz < nb_[2]; ++bz)
        for (int by = 0; by < nb_[1]; ++by)
            for (int bx = 0; bx < nb_[0]; ++bx) {
                const auto& bb = blockBounds_[std::size_t(bx + nb_[0] * (by + std::int64_t(nb_[1]) * bz))];
                auto& mb = macroBounds_[std::size_t(bx / kMacro + nm_[0] * (by / kMacro + std::int64_t(nm_[1]) * (bz / kMacro)))];
                mb[0] = std::min(mb[0], bb[0]);
                mb[1] = std::max(mb[1], bb[1]);
            }
}

void WaveletSampler::blockBounds(std::int64_t b, double& lo, double& hi) const {
    if (blockBounds_.empty()) {
        lo = -INFINITY;
        hi = INFINITY;
        return;
    }
    lo = blockBounds_[std::size_t(b)][0];
    hi = blockBounds_[std::size_t(b)][1];
}

bool WaveletSampler::valueRegion(const RayContext& ctx, double t, const TransferLookup& tf, ValueRegion& reg) const {
    if (blockBounds_.empty()) return false;
    const Vec3 p = ctx.ray.at(t);
    const GridHierarchy& g = field_.grid;
    double u[3];
    for (int a = 0; a < 3; ++a) {
        u[a] = (p[a] - field_.origin[std::size_t(a)]) / field_.spacing[std::size_t(a)];
        if (!(u[a] > 0 && u[a] < double(g.axis(a).size - 1))) return false;
    }
    const std::int64_t b = blockOf(u);
    int bi[3] = {int(b % nb_[0]), int((b / nb_[0]) % nb_[1]), int(b / (std::int64_t(nb_[0]) * nb_[1]))};
    // An empty macro cell of kMacro^3 blocks at once, else the block.
    const std::size_t m = std::size_t(bi[0] / kMacro + nm_[0] * (bi[1] / kMacro + std::int64_t(nm_[1]) * (bi[2] / kMacro)));
    const bool macro = tf.zeroOver(macroBounds_[m][0], macroBounds_[m][1]);
    const int cells = macro ? kMacro : 1;
    if (macro)
        for (int a = 0; a < 3; ++a) bi[a] = bi[a] / kMacro * kMacro;
    double enter = -INFINITY, exit = INFINITY;
    for (int a = 0; a < 3; ++a) {
        const double lo = field_.origin[std::size_t(a)] + field_.spacing[std::size_t(a)] * double(bi[a]) * blockSize_[a];
        const double hi = field_.origin[std::size_t(a)] +
                          field_.spacing[std::size_t(a)] * std::min(double(bi[a] + cells) * blockSize_[a], double(g.axis(a).size - 1));
        const double d = ctx.ray.direction[a];
        if (d == 0) {
            if (!(p[a] > lo && p[a] < hi)) return false;
            continue;
        }
        const double ta = (lo - ctx.ray.origin[a]) / d, tb = (hi - ctx.ray.origin[a]) / d;
        enter = std::max(enter, std::min(ta, tb));
        exit = std::min(exit, std::max(ta, tb));
    }
    const double margin = 1e-7 * finestStep_;
    enter += margin;
    exit -= margin;
    if (!(enter < t && t < exit)) return false;
    reg.enter = enter;
    reg.exit = exit;
    reg.lo = macro ? macroBounds_[m][0] : blockBounds_[std::size_t(b)][0];
    reg.hi = macro ? macroBounds_[m][1] : blockBounds_[std::size_t(b)][1];
    return true;
}

void WaveletSampler::levelRange(std::int64_t b, int j, std::int64_t& first, std::int64_t& last) const {
    const int nfl = J_ - L_;
    if (j <= L_ || j > J_) {
        first = last = 0;
        return;
    }
    first = levelStart_[std::size_t(b * (nfl + 1) + (j - L_ - 1))];
    last = levelStart_[std::size_t(b * (nfl + 1) + (j - L_))];
}

std::int64_t WaveletSampler::bytes() const {
    std::int64_t t = std::int64_t(blocks_.size() * sizeof(CoarseMeshNode) + nodes_.size() * sizeof(WaveletNode) +
                                  levelStart_.size() * sizeof(std::int64_t) + coarse_.size() * sizeof(double) +
                                  (blockBounds_.size() + macroBounds_.size()) * sizeof(std::array<double, 2>));
    for (const auto& axis : tables_)
        for (const auto& T : axis) t += std::int64_t(T.values.size() * sizeof(double));
    return t;
}

std::int64_t WaveletSampler::blockOf(const double u[3]) const {
    int b[3];
    for (int a = 0; a < 3; ++a) b[a] = std::min(int(u[a] * inverseBlock_[a]), nb_[a] - 1);  // u >= 0
    return b[0] + nb_[0] * (b[1] + std::int64_t(nb_[1]) * b[2]);
}

int WaveletSampler::allowedLevel(double footprint) const {
    if (opt_.screenSpacePixels <= 0) return J_;
    const double limit = opt_.screenSpacePixels * footprint;
    int j = J_;
    while (j > L_ && levelSupport_[std::size_t(j)] < limit) --j;
    return j;
}

__attribute__((always_inline)) inline void WaveletSampler::candidates(int a, int j, double u, double cutoff, Candidates& c) const {
    const LevelTable& T = tables_[a][std::size_t(field_.grid.axisLevel(a, j))];
    const int s = T.stride;
    double rc = T.radius;
    if (cutoff > 0) rc = std::min(rc, cutoff * s);
    int kmin, kmax;
    if (periodic_[a] && 2 * rc >= fineSize_[a] - s) {
        // The support spans the period: every function once, nearest image.
        kmin = fastCeil((u - 0.5 * fineSize_[a]) * T.inverseStride);
        kmax = kmin + T.count - 1;
    } else {
        kmin = fastCeil((u - rc) * T.inverseStride);
        kmax = fastFloor((u + rc) * T.inverseStride);
        if (!periodic_[a]) {
            kmin = std::max(kmin, 0);
            kmax = std::min(kmax, T.count - 1);
        }
    }
    // Values, then the zeros at both ends trimmed (they add nothing). All
    // candidates share the fine cell of u: offset u - k s has integer part
    // i0 - k s and fraction f.
    const int i0 = fastFloor(u);
    const double f = u - i0;
    const int w = 2 * T.halfWidth + 1;
    const double* base = T.values.data() + T.halfWidth + i0;
    const double cut = cutoff > 0 ? cutoff * s : INFINITY;
    int kw = periodic_[a] ? mod(kmin, T.count) : kmin;
    int n = 0, first = kmin;
    bool found = false;
    for (int k = kmin; k <= kmax; ++k, ++kw) {
        if (kw == T.count) kw = 0;
        const int oi = i0 - k * s;
        double v = 0.0;
        if (std::abs(u - double(k) * s) <= cut && oi >= -T.halfWidth && oi < T.halfWidth) {
            const double* p = base + std::ptrdiff_t(kw) * w - std::ptrdiff_t(k) * s;
            v = p[0] + f * (p[1] - p[0]);
        }
        if (!found) {
            if (v == 0.0) continue;
            found = true;
            first = k;
        }
        c.kw[n] = kw;
        c.v[n] = v;
        ++n;
    }
    while (n > 0 && c.v[n - 1] == 0.0) --n;
    c.kmin = first;
    c.n = n;
}

double WaveletSampler::evaluate(const double u[3], int jmax, double* scratch, int* iscratch, SampleCounters& sc) const {
    const GridHierarchy& g = field_.grid;
    const std::int64_t b = blockOf(u);
    const CoarseMeshNode& node = blocks_[std::size_t(b)];
    Candidates cand[3];
    for (int a = 0; a < 3; ++a) {
        cand[a].kw = iscratch + a * maxCandidates_;
        cand[a].v = scratch + a * maxCandidates_;
    }
    double sum = 0.0;
    const double sc0 = opt_.scalingCutoff;
    if (sc0 > 0 && sc0 <= 1) {
        // Only the 8 corners can be within the cutoff: the paper's coarse mesh node.
        double w[3][2];
        const std::int64_t bi[3] = {b % nb_[0], (b / nb_[0]) % nb_[1], b / (std::int64_t(nb_[0]) * nb_[1])};
        for (int a = 0; a < 3; ++a) {
            const LevelTable& T = tables_[a][std::size_t(g.axisLevel(a, L_))];
            const int B = blockSize_[a];
            for (int d = 0; d < 2; ++d) {
                const int k = int(bi[a]) + d;
                const double o = u[a] - double(k) * B;
                const int kw = periodic_[a] ? mod(k, T.count) : k;
                w[a][d] = std::abs(o) > sc0 * B ? 0.0 : T.lookup(kw, o);
            }
        }
        for (int c = 0; c < 8; ++c) sum += node.scaling[c] * (w[0][c & 1] * w[1][(c >> 1) & 1] * w[2][c >> 2]);
    } else {
        for (int a = 0; a < 3; ++a) candidates(a, L_, u[a], sc0, cand[a]);
        const std::int64_t cx = coarseCount_[0], cy = coarseCount_[1];
        // Rows along x are contiguous unless they wrap around a periodic axis.
        const bool contiguous = cand[0].n == 0 || cand[0].kw[cand[0].n - 1] - cand[0].kw[0] == cand[0].n - 1;
        const int nx = cand[0].n;
        const double* vx = cand[0].v;
        for (int iz = 0; iz < cand[2].n; ++iz) {
            double sy = 0.0;
            for (int iy = 0; iy < cand[1].n; ++iy) {
                const double* row = coarse_.data() + cx * (cand[1].kw[iy] + cy * cand[2].kw[iz]);
                double sx = 0.0;
                if (contiguous) {
                    const double* r0 = row + cand[0].kw[0];
                    for (int ix = 0; ix < nx; ++ix) sx += r0[ix] * vx[ix];
                } else {
                    for (int ix = 0; ix < nx; ++ix) sx += row[cand[0].kw[ix]] * vx[ix];
                }
                sy += sx * cand[1].v[iy];
            }
            sum += sy * cand[2].v[iz];
        }
    }
    // Wavelets of the finer levels, level by level from the block's array.
    const int jtop = std::min(jmax, int(node.finestLevel));
    const int nfl = J_ - L_;
    const std::int64_t* starts = levelStart_.data() + b * (nfl + 1);
    for (int j = L_ + 1; j <= jtop; ++j) {
        const std::int64_t n0 = starts[j - L_ - 1], n1 = starts[j - L_];
        if (n0 == n1) continue;
        bool wrap[3];
        for (int a = 0; a < 3; ++a) {
            candidates(a, j, u[a], opt_.waveletCutoff, cand[a]);
            wrap[a] = tables_[a][std::size_t(g.axisLevel(a, j))].wrapCheck;
        }
        if (cand[0].n == 0 || cand[1].n == 0 || cand[2].n == 0) continue;
        const int cnt[3] = {tables_[0][std::size_t(g.axisLevel(0, j))].count, tables_[1][std::size_t(g.axisLevel(1, j))].count,
                            tables_[2][std::size_t(g.axisLevel(2, j))].count};
        double acc = 0.0;
        std::int64_t terms = 0;
        for (std::int64_t t = n0; t < n1; ++t) {
            const WaveletNode& w = nodes_[std::size_t(t)];
            int i0 = w.k[0] - cand[0].kmin, i1 = w.k[1] - cand[1].kmin, i2 = w.k[2] - cand[2].kmin;
            if (wrap[0]) i0 = mod(i0, cnt[0]);
            if (wrap[1]) i1 = mod(i1, cnt[1]);
            if (wrap[2]) i2 = mod(i2, cnt[2]);
            if (unsigned(i0) >= unsigned(cand[0].n) || unsigned(i1) >= unsigned(cand[1].n) || unsigned(i2) >= unsigned(cand[2].n))
                continue;
            acc += w.coefficient * (cand[0].v[i0] * cand[1].v[i1] * cand[2].v[i2]);
            ++terms;
        }
        sum += acc;
        sc.termsSummed += terms;
        sc.termsVisited += n1 - n0;
    }
    for (int j = jtop + 1; j <= int(node.finestLevel); ++j) sc.termsSkipped += starts[j - L_] - starts[j - L_ - 1];
    return sum;
}

void WaveletSampler::fillCell(std::int64_t b, const int origin[3], int jtop, double* out, std::int32_t& terms) const {
    const GridHierarchy& g = field_.grid;
    const int P[3] = {cellSize_[0] + 1, cellSize_[1] + 1, cellSize_[2] + 1};
    // Level L: per axis the weights of the window of functions reaching the
    // cell's points (candidates() at each point, zeros elsewhere), then the
    // tensor sum x, then y, then z, in the order evaluate() sums (the added
    // zero terms change nothing).
    thread_local std::vector<double> cv, wt[3], G, X, Y;
    thread_local std::vector<int> ck, kwin[3];
    const std::size_t mc = std::size_t(maxCandidates_);
    if (cv.size() < mc) {
        cv.resize(mc);
        ck.resize(mc);
    }
    int W[3];
    for (int a = 0; a < 3; ++a) {
        int kLo = 0, kHi = -1;
        int kmin[kCacheCell + 1], n[kCacheCell + 1];
        thread_local std::vector<double> vals[kCacheCell + 1];
        for (int p = 0; p < P[a]; ++p) {
            Candidates c;
            c.kw = ck.data();
            c.v = cv.data();
            candidates(a, L_, double(origin[a] + p), 0.0, c);
            kmin[p] = c.kmin;
            n[p] = c.n;
            vals[p].assign(c.v, c.v + c.n);
            if (c.n > 0) {
                if (kHi < kLo) {
                    kLo = c.kmin;
                    kHi = c.kmin + c.n - 1;
                } else {
                    kLo = std::min(kLo, c.kmin);
                    kHi = std::max(kHi, c.kmin + c.n - 1);
                }
            }
        }
        W[a] = std::max(0, kHi - kLo + 1);
        wt[a].assign(std::size_t(P[a]) * std::size_t(W[a]), 0.0);
        kwin[a].resize(std::size_t(W[a]));
        const int count = coarseCount_[a];
        for (int k = 0; k < W[a]; ++k) kwin[a][std::size_t(k)] = periodic_[a] ? mod(kLo + k, count) : kLo + k;
        for (int p = 0; p < P[a]; ++p)
            for (int i = 0; i < n[p]; ++i) wt[a][std::size_t(p * W[a] + kmin[p] - kLo + i)] = vals[p][std::size_t(i)];
    }
    const int npts = P[0] * P[1] * P[2];
    if (W[0] == 0 || W[1] == 0 || W[2] == 0) {
        std::fill(out, out + npts, 0.0);
    } else {
        const std::int64_t cx = coarseCount_[0], cy = coarseCount_[1];
        X.resize(std::size_t(W[2]) * W[1] * P[0]);
        for (int kz = 0; kz < W[2]; ++kz)
            for (int ky = 0; ky < W[1]; ++ky) {
                const double* row = coarse_.data() + cx * (kwin[1][std::size_t(ky)] + cy * kwin[2][std::size_t(kz)]);
                G.resize(std::size_t(W[0]));
                for (int kx = 0; kx < W[0]; ++kx) G[std::size_t(kx)] = row[kwin[0][std::size_t(kx)]];
                double* x = X.data() + std::size_t(kz * W[1] + ky) * P[0];
                for (int px = 0; px < P[0]; ++px) {
                    const double* w = wt[0].data() + std::size_t(px) * W[0];
                    double sx = 0.0;
                    for (int kx = 0; kx < W[0]; ++kx) sx += G[std::size_t(kx)] * w[kx];
                    x[px] = sx;
                }
            }
        Y.assign(std::size_t(W[2]) * P[1] * P[0], 0.0);
        for (int kz = 0; kz < W[2]; ++kz)
            for (int py = 0; py < P[1]; ++py) {
                double* y = Y.data() + std::size_t(kz * P[1] + py) * P[0];
                const double* w = wt[1].data() + std::size_t(py) * W[1];
                for (int ky = 0; ky < W[1]; ++ky) {
                    const double* x = X.data() + std::size_t(kz * W[1] + ky) * P[0];
                    for (int px = 0; px < P[0]; ++px) y[px] += x[px] * w[ky];
                }
            }
        std::fill(out, out + npts, 0.0);
        for (int pz = 0; pz < P[2]; ++pz) {
            const double* w = wt[2].data() + std::size_t(pz) * W[2];
            for (int kz = 0; kz < W[2]; ++kz)
                for (int py = 0; py < P[1]; ++py) {
                    const double* y = Y.data() + std::size_t(kz * P[1] + py) * P[0];
                    double* o = out + std::size_t(pz * P[1] + py) * P[0];
                    for (int px = 0; px < P[0]; ++px) o[px] += y[px] * w[kz];
                }
        }
    }
    // Wavelets of the finer levels: each node's three 1-D factors at the
    // cell's points (table entries: the points are fine points), added as a
    // tensor product over their nonzero ranges.
    terms = 0;
    const int nfl = J_ - L_;
    const std::int64_t* starts = levelStart_.data() + b * (nfl + 1);
    for (int j = L_ + 1; j <= jtop; ++j) {
        const std::int64_t n0 = starts[j - L_ - 1], n1 = starts[j - L_];
        if (n0 == n1) continue;
        const LevelTable* T[3];
        for (int a = 0; a < 3; ++a) T[a] = &tables_[a][std::size_t(g.axisLevel(a, j))];
        for (std::int64_t t = n0; t < n1; ++t) {
            const WaveletNode& node = nodes_[std::size_t(t)];
            double f[3][kCacheCell + 1];
            int first[3], last[3];
            bool empty = false;
            for (int a = 0; a < 3 && !empty; ++a) {
                const LevelTable& L = *T[a];
                const int k = node.k[a];
                const int kw = periodic_[a] ? mod(k, L.count) : k;
                const int w = 2 * L.halfWidth + 1;
                const double* row = L.values.data() + std::size_t(kw) * std::size_t(w) + std::size_t(L.halfWidth);
                first[a] = P[a];
                last[a] = -1;
                for (int p = 0; p < P[a]; ++p) {
                    const int oi = origin[a] + p - k * L.stride;
                    const double v = (oi >= -L.halfWidth && oi < L.halfWidth) ? row[oi] : 0.0;
                    f[a][p] = v;
                    if (v != 0.0) {
                        first[a] = std::min(first[a], p);
                        last[a] = p;
                    }
                }
                empty = last[a] < 0;
            }
            if (empty) continue;
            ++terms;
            const double d = node.coefficient;
            for (int pz = first[2]; pz <= last[2]; ++pz)
                for (int py = first[1]; py <= last[1]; ++py) {
                    const double c = d * (f[1][py] * f[2][pz]);
                    double* o = out + std::size_t(pz * P[1] + py) * P[0];
                    for (int px = first[0]; px <= last[0]; ++px) o[px] += c * f[0][px];
                }
        }
    }
}

double WaveletSampler::cachedSample(const double u[3], int jmax, CellCache& cache, CellCursor& cur, SampleCounters& sc) const {
    // The cell along each axis: min(floor(u / C), cells - 1) over the whole
    // axis (C divides the block size, so this is the cell inside blockOf()'s block).
    int gc[3];
    for (int a = 0; a < 3; ++a) gc[a] = std::min(int(u[a] * inverseCell_[a]), cellCount_[a] - 1);  // u >= 0
    if (!(gc[0] == cur.gc[0] && gc[1] == cur.gc[1] && gc[2] == cur.gc[2] && jmax == cur.jmax)) {
        int bi[3], origin[3];
        for (int a = 0; a < 3; ++a) {
            bi[a] = gc[a] / cellsPerBlock_[a];
            origin[a] = gc[a] * cellSize_[a];
            cur.gc[a] = gc[a];
            cur.origin[a] = origin[a];
        }
        cur.jmax = jmax;
        const std::int64_t b = bi[0] + nb_[0] * (bi[1] + std::int64_t(nb_[1]) * bi[2]);
        const CoarseMeshNode& node = blocks_[std::size_t(b)];
        const int jtop = std::min(jmax, int(node.finestLevel));
        const std::uint64_t cell = std::uint64_t(gc[0] + std::int64_t(cellCount_[0]) * (gc[1] + std::int64_t(cellCount_[1]) * gc[2]));
        const std::uint64_t key = cell * 64 + std::uint64_t(jtop);
        const std::size_t slot = std::size_t((key * 0x9E3779B97F4A7C15ull) >> (64 - cache.bits));
        double* v = cache.values.data() + slot * std::size_t(cellPoints_);
        cur.values = v;
        if (cache.keys[slot] != key) {
            fillCell(b, origin, jtop, v, cache.terms[slot]);
            cache.keys[slot] = key;
        }
        const int nfl = J_ - L_;
        const std::int64_t* starts = levelStart_.data() + b * (nfl + 1);
        cur.terms = cache.terms[slot];
        cur.visited = starts[std::max(jtop - L_, 0)] - starts[0];
        cur.skipped = starts[int(node.finestLevel) - L_] - starts[std::max(jtop - L_, 0)];
    }
    sc.termsSummed += cur.terms;
    sc.termsVisited += cur.visited;
    sc.termsSkipped += cur.skipped;
    // Trilinear in the sample's fine cell (i0, i1, i2) of the cell's points.
    const int P0 = cellSize_[0] + 1, P1 = cellSize_[1] + 1;
    int i[3];
    double fr[3];
    for (int a = 0; a < 3; ++a) {
        const double l = u[a] - cur.origin[a];
        i[a] = std::min(int(l), cellSize_[a] - 1);
        fr[a] = l - i[a];
    }
    const double* c = cur.values + std::size_t((i[2] * P1 + i[1]) * P0 + i[0]);
    const double* c1 = c + std::size_t(P0 * P1);
    const double x00 = c[0] + fr[0] * (c[1] - c[0]), x10 = c[P0] + fr[0] * (c[P0 + 1] - c[P0]);
    const double x01 = c1[0] + fr[0] * (c1[1] - c1[0]), x11 = c1[P0] + fr[0] * (c1[P0 + 1] - c1[P0]);
    const double y0 = x00 + fr[1] * (x10 - x00), y1 = x01 + fr[1] * (x11 - x01);
    return y0 + fr[2] * (y1 - y0);
}

WaveletSampler::CellCache& WaveletSampler::threadCache() const {
    thread_local CellCache cache;
    if (cache.serial != serial_ || cache.points != cellPoints_) cache.reset(serial_, cellPoints_, cacheBits(cellPoints_));
    return cache;
}

double WaveletSampler::cachedValue(double x, double y, double z, int jmax) const {
    CellCache& cache = threadCache();
    const double u[3] = {std::clamp(x, 0.0, double(field_.grid.axis(0).size - 1)),
                         std::clamp(y, 0.0, double(field_.grid.axis(1).size - 1)),
                         std::clamp(z, 0.0, double(field_.grid.axis(2).size - 1))};
    SampleCounters local;
    CellCursor cur;
    return cachedSample(u, jmax, cache, cur, local);
}

double WaveletSampler::value(double x, double y, double z, SampleCounters* counters, int jmax) const {
    std::vector<double> scratch(std::size_t(3 * maxCandidates_));
    std::vector<int> iscratch(std::size_t(3 * maxCandidates_));
    const double u[3] = {std::clamp(x, 0.0, double(field_.grid.axis(0).size - 1)),
                         std::clamp(y, 0.0, double(field_.grid.axis(1).size - 1)),
                         std::clamp(z, 0.0, double(field_.grid.axis(2).size - 1))};
    SampleCounters local;
    const double v = evaluate(u, jmax < 0 ? J_ : std::min(jmax, J_), scratch.data(), iscratch.data(), counters ? *counters : local);
    if (counters) ++counters->samples;
    return v;
}

Span WaveletSampler::span(const RayContext& ctx, double t) const {
    const Ray& r = ctx.ray;
    const Vec3 p = r.at(t + 1e-6 * finestStep_);  // just past t: the region the ray enters
    int bidx[3], midx[3];
    for (int a = 0; a < 3; ++a) {
        const double u = (p[a] - field_.origin[std::size_t(a)]) / field_.spacing[std::size_t(a)];
        bidx[a] = std::clamp(fastFloor(u * inverseBlock_[a]), 0, nb_[a] - 1);
        midx[a] = bidx[a] / kMacro;
    }
    const std::size_t m = std::size_t(midx[0] + nm_[0] * (midx[1] + std::int64_t(nm_[1]) * midx[2]));
    const int allowed = allowedLevel(ctx.footprint(t));
    // A macro cell whose blocks all have the same finest level is one region.
    // Also one where no block has wavelets above L: its finest step level
    // throughout (below L with coarseSteps), so that coarse space costs one span.
    const bool macro = macroMin_[m] == macroMax_[m] || macroMax_[m] <= L_ || allowed <= std::min(macroMin_[m], macroMax_[m]);
    const int cells = macro ? kMacro : 1;
    double end = INFINITY;
    for (int a = 0; a < 3; ++a) {
        const double d = r.direction[a];
        if (d == 0) continue;
        const int c = (macro ? midx[a] : bidx[a]) + (d > 0 ? 1 : 0);
        const int face = c * cells;  // in blocks
        if (face <= 0 || face >= nb_[a]) continue;  // the box's own faces clip the ray anyway
        const double world = field_.origin[std::size_t(a)] + field_.spacing[std::size_t(a)] * double(face) * blockSize_[a];
        end = std::min(end, (world - r.origin[a]) / d);
    }
    const int finest = macro ? macroMax_[m] : stepLevel_[std::size_t(bidx[0] + nb_[0] * (bidx[1] + std::int64_t(nb_[1]) * bidx[2]))];
    const int level = std::min(finest, allowed);
    return {end, levelStep_[std::size_t(level)]};
}

void WaveletSampler::sample(const RayContext& ctx, double t0, double dt, std::int64_t first, int n, double* values,
                            SampleCounters& counters) const {
    // Per-thread scratch: runs are short where empty-space skipping cuts them.
    thread_local std::vector<double> scratch;
    thread_local std::vector<int> iscratch;
    if (scratch.size() < std::size_t(3 * maxCandidates_)) {
        scratch.resize(std::size_t(3 * maxCandidates_));
        iscratch.resize(std::size_t(3 * maxCandidates_));
    }
    const GridHierarchy& g = field_.grid;
    if (useCache_) {
        CellCache& cache = threadCache();
        CellCursor cur;  // the cell of the previous sample: runs stay in a cell for a few samples
        for (int i = 0; i < n; ++i) {
            const double t = t0 + double(first + i) * dt;
            const Vec3 p = ctx.ray.at(t);
            double u[3];
            for (int a = 0; a < 3; ++a)
                u[a] = std::clamp((p[a] - field_.origin[std::size_t(a)]) / field_.spacing[std::size_t(a)], 0.0,
                                  double(g.axis(a).size - 1));
            values[i] = cachedSample(u, allowedLevel(ctx.footprint(t)), cache, cur, counters);
        }
        counters.samples += n;
        return;
    }
    for (int i = 0; i < n; ++i) {
        const double t = t0 + double(first + i) * dt;
        const Vec3 p = ctx.ray.at(t);
        double u[3];
        for (int a = 0; a < 3; ++a)
            u[a] = std::clamp((p[a] - field_.origin[std::size_t(a)]) / field_.spacing[std::size_t(a)], 0.0,
                              double(g.axis(a).size - 1));
        values[i] = evaluate(u, allowedLevel(ctx.footprint(t)), scratch.data(), iscratch.data(), counters);
    }
    counters.samples += n;
}

}  // namespace wavamr
