// The sparse inverse transform (valuesAt in sparse.h): bricks per level,
// computed coarse to fine by the same separable sums as subdivideKernel
// (transform.cpp), so values are bit-identical to the dense inverse.
#include <algorithm>
#include <atomic>
#include <climits>
#include <cstring>
#include <memory>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/task_arena.h>

#include "sparse_util.h"
#include "wavamr/error.h"
#include "wavamr/wavelet/lifting.h"
#include "wavamr/wavelet/sparse.h"

namespace wavamr {

using namespace sparse_detail;

namespace {

struct Range {
    int lo = 0, hi = -1;
    int size() const { return hi - lo + 1; }
};

/// Brick layout of one level's grid and the bricks the plan needs there.
struct LevelPlan {
    int n[3] = {1, 1, 1};   ///< level-grid points per axis
    int lg[3] = {0, 0, 0};  ///< log2 of the brick edge per axis
    int T[3] = {1, 1, 1};   ///< brick edge per axis
    int sh[3] = {0, 0, 0};  ///< log2 of the level's stride per axis
    std::uint64_t nb[3] = {1, 1, 1};  ///< bricks per axis
    std::vector<std::uint64_t> keys;   ///< sorted brick keys
    std::vector<std::int64_t> store;   ///< per brick: its place among the kept bricks, or -1
    std::int64_t storedCount = 0;
    KeyIndex index;

    std::int64_t volume() const { return std::int64_t(T[0]) * T[1] * T[2]; }
    std::uint64_t key(std::uint64_t bx, std::uint64_t by, std::uint64_t bz) const { return bx + nb[0] * (by + nb[1] * bz); }
    void coords(std::uint64_t k, int b[3]) const {
        b[0] = int(k % nb[0]);
        k /= nb[0];
        b[1] = int(k % nb[1]);
        b[2] = int(k / nb[1]);
    }
    std::int64_t bytes() const {
        return std::int64_t(keys.size() * 8 + store.size() * 8) + (keys.empty() ? 0 : KeyIndex::bytesFor(keys.size()));
    }
};

struct Plan {
    std::vector<LevelPlan> level;     ///< 0..J (level 0: the coarse grid, no bricks)
    std::int64_t buildPeak = 0;       ///< bytes held at once while building
    std::int64_t finePoints = 0;      ///< requested points of level >= 1
    std::int64_t bytes() const {
        std::int64_t b = 0;
        for (const LevelPlan& l : level) b += l.bytes();
        return b;
    }
};

LevelPlan levelGeometry(const GridHierarchy& g, int j, int log2) {
    LevelPlan L;
    for (int a = 0; a < 3; ++a) {
        L.n[a] = g.count(a, j);
        L.sh[a] = strideShift(g, a, j);
        L.lg[a] = j == 0 ? 0 : (L.n[a] > 1 ? log2 : 0);
        L.T[a] = j == 0 ? L.n[a] : 1 << L.lg[a];
        L.nb[a] = std::uint64_t((L.n[a] + L.T[a] - 1) / L.T[a]);
    }
    return L;
}

inline int wrapIndex(int i, int n) {
    i %= n;
    return i < 0 ? i + n : i;
}

/// Level-(j-1) indices (unwrapped on periodic axes) that the level-j points
/// lo..hi along axis a read: the coarse points among them and the stencils of
/// the odd ones. The plan and the evaluation both use this one function.
Range sourceRange(const GridHierarchy& g, int j, int a, int lo, int hi) {
    if (!g.refines(a, j)) return {lo, hi};
    const int P = g.order(), nc = g.count(a, j - 1);
    const bool per = g.axis(a).periodic;
    Range r{INT_MAX, INT_MIN};
    const int e0 = (lo & 1) ? lo + 1 : lo, e1 = (hi & 1) ? hi - 1 : hi;
    if (e0 <= hi) r.lo = e0 / 2;
    if (e1 >= lo) r.hi = e1 / 2;
    const int o0 = lo | 1, o1 = (hi & 1) ? hi : hi - 1;
    if (o0 <= hi) r.lo = std::min(r.lo, predictionStencil(P, nc, o0 >> 1, per).start);
    if (o1 >= lo) r.hi = std::max(r.hi, predictionStencil(P, nc, o1 >> 1, per).start + P - 1);
    return r;
}

/// Brick coordinates (at level j-1) that an unwrapped index range touches.
void bricksOfRange(const LevelPlan& L, const GridHierarchy& g, int a, Range r, std::vector<int>& out) {
    out.clear();
    const int n = L.n[a];
    if (!g.axis(a).periodic) {
        for (int b = r.lo >> L.lg[a]; b <= (r.hi >> L.lg[a]); ++b) out.push_back(b);
        return;
    }
    if (r.size() >= n) {
        for (int b = 0; b < int(L.nb[a]); ++b) out.push_back(b);
        return;
    }
    const int w = wrapIndex(r.lo, n), e = w + r.size() - 1;
    for (int b = w >> L.lg[a]; b <= (std::min(e, n - 1) >> L.lg[a]); ++b) out.push_back(b);
    if (e >= n)
        for (int b = 0; b <= ((e - n) >> L.lg[a]); ++b) out.push_back(b);
}

void sortUnique(std::vector<std::uint64_t>& v) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
}

inline std::int64_t vecBytes(const std::vector<std::uint64_t>& v) { return std::int64_t(v.capacity() * 8); }

/// Level-j brick range along each axis.
void brickRanges(const LevelPlan& L, const int b[3], Range out[3]) {
    for (int a = 0; a < 3; ++a) {
        out[a].lo = b[a] << L.lg[a];
        out[a].hi = std::min(out[a].lo + L.T[a], L.n[a]) - 1;
    }
}

Plan buildPlan(const GridHierarchy& g, const std::vector<std::uint64_t>& points, int log2) {
    if (log2 < 1 || log2 > 6) throw InputError("brickLog2 must be in 1..6 (got " + std::to_string(log2) + ")");
    const int J = g.maxLevel();
    Plan plan;
    for (int j = 0; j <= J; ++j) plan.level.push_back(levelGeometry(g, j, log2));
    const std::uint64_t total = std::uint64_t(g.paddedCount());

    // Bricks holding requested points, per level.
    const std::int64_t chunk = 1 << 15;
    const std::int64_t nChunks = (std::int64_t(points.size()) + chunk - 1) / chunk;
    std::vector<std::vector<std::vector<std::uint64_t>>> parts(static_cast<std::size_t>(nChunks));
    std::vector<std::int64_t> fine(static_cast<std::size_t>(nChunks), 0);
    std::atomic<bool> outside{false};
    const Unlinear unlinear(g);
    parallelFor(0, nChunks, [&](std::int64_t ci) {
        auto& byLevel = parts[std::size_t(ci)];
        byLevel.assign(std::size_t(J + 1), {});
        std::vector<std::uint64_t> last(std::size_t(J + 1), kEmptyKey);
        const std::size_t b = std::size_t(ci * chunk), e = std::min(points.size(), std::size_t((ci + 1) * chunk));
        std::int64_t nf = 0;
        for (std::size_t t = b; t < e; ++t) {
            if (points[t] >= total) {
                outside = true;
                return;
            }
            int c[3];
            unlinear(points[t], c);
            const int l = pointLevelOf(g, c[0], c[1], c[2]);
            if (l == 0) continue;
            ++nf;
            const LevelPlan& L = plan.level[std::size_t(l)];
            const std::uint64_t k = L.key(std::uint64_t(c[0] >> (L.sh[0] + L.lg[0])), std::uint64_t(c[1] >> (L.sh[1] + L.lg[1])),
                                          std::uint64_t(c[2] >> (L.sh[2] + L.lg[2])));
            if (k != last[std::size_t(l)]) byLevel[std::size_t(l)].push_back(k);
            last[std::size_t(l)] = k;
        }
        for (auto& v : byLevel) sortUnique(v);
        fine[std::size_t(ci)] = nf;
    });
    if (outside) throw InputError("a point lies outside the padded grid (" + g.describe() + ")");
    for (std::int64_t nf : fine) plan.finePoints += nf;
    std::int64_t held = 0;
    for (const auto& p : parts)
        for (const auto& v : p) held += vecBytes(v);
    std::vector<std::vector<std::uint64_t>> req(std::size_t(J + 1));
    for (int j = 1; j <= J; ++j) {
        std::size_t n = 0;
        for (const auto& p : parts) n += p[std::size_t(j)].size();
        auto& r = req[std::size_t(j)];
        r.reserve(n);
        for (auto& p : parts) {
            r.insert(r.end(), p[std::size_t(j)].begin(), p[std::size_t(j)].end());
            std::vector<std::uint64_t>().swap(p[std::size_t(j)]);
        }
        held += vecBytes(r);
        plan.buildPeak = std::max(plan.buildPeak, held);
        sortUnique(r);
    }
    parts.clear();

    // Fine to coarse: a level's bricks are those of its requested points plus
    // those that the finer level's bricks read.
    std::vector<std::uint64_t> need;  // bricks of level j read by level j+1
    std::int64_t planHeld = 0;
    for (int j = J; j >= 1; --j) {
        LevelPlan& L = plan.level[std::size_t(j)];
        const auto& r = req[std::size_t(j)];
        L.keys.reserve(r.size() + need.size());
        L.store.reserve(r.size() + need.size());
        std::size_t a = 0, b = 0;
        while (a < r.size() || b < need.size()) {
            if (b == need.size() || (a < r.size() && r[a] < need[b])) {
                L.keys.push_back(r[a++]);
                L.store.push_back(-1);
            } else {
                if (a < r.size() && r[a] == need[b]) ++a;
                L.keys.push_back(need[b++]);
                L.store.push_back(L.storedCount++);
            }
        }
        std::vector<std::uint64_t>().swap(req[std::size_t(j)]);
        std::vector<std::uint64_t>().swap(need);
        L.index = KeyIndex(L.keys);
        planHeld += L.bytes();
        if (j == 1) break;
        const LevelPlan& C = plan.level[std::size_t(j - 1)];
        std::vector<int> lists[3];
        for (std::uint64_t k : L.keys) {
            int bc[3];
            L.coords(k, bc);
            Range br[3];
            brickRanges(L, bc, br);
            for (int ax = 0; ax < 3; ++ax) bricksOfRange(C, g, ax, sourceRange(g, j, ax, br[ax].lo, br[ax].hi), lists[ax]);
            for (int z : lists[2])
                for (int y : lists[1])
                    for (int x : lists[0]) need.push_back(C.key(std::uint64_t(x), std::uint64_t(y), std::uint64_t(z)));
        }
        std::int64_t reqHeld = 0;
        for (int i = 1; i < j; ++i) reqHeld += vecBytes(req[std::size_t(i)]);
        plan.buildPeak = std::max(plan.buildPeak, planHeld + reqHeld + vecBytes(need));
        sortUnique(need);
    }
    return plan;
}

/// Per-thread buffers of the brick evaluation.
struct Scratch {
    std::vector<double> src, work, brick;
    std::vector<int> seg[3];
};

/// Scratch doubles one brick of level j needs at most (source box, work array, brick).
std::int64_t scratchDoubles(const GridHierarchy& g, const LevelPlan& L, int j) {
    std::int64_t s = 1, w = 1;
    for (int a = 0; a < 3; ++a) {
        const int T = std::min(L.T[a], L.n[a]);
        if (g.refines(a, j)) {
            const int sd = T / 2 + g.order() + 1;
            s *= sd;
            w *= (a == 0 ? T : 2 * sd - 1);
        } else {
            s *= T;
            w *= T;
        }
    }
    return s + w + L.volume();
}

/// Everything the evaluation of one level reads.
struct LevelContext {
    const GridHierarchy* g;
    const Unlinear* unlinear;
    const WaveletField* field;
    int j;
    const LevelPlan* L;     // level j
    const LevelPlan* C;     // level j-1
    const double* coarseStore;  // level j-1's kept bricks (unused at j == 1)
    double* store;              // level j's kept bricks
    const std::vector<std::uint64_t>* points;
    const std::uint32_t* listBegin;          // requested points by brick
    const std::uint32_t* offsets;            // per brick of level j
    double* out;
};

/// Copies the level-(j-1) values of the box into a dense array (x fastest).
void gatherSource(const LevelContext& cx, const Range box[3], Scratch& s) {
    const GridHierarchy& g = *cx.g;
    const LevelPlan& C = *cx.C;
    int sd[3];
    for (int a = 0; a < 3; ++a) sd[a] = box[a].size();
    s.src.resize(std::size_t(sd[0]) * sd[1] * sd[2]);
    // Runs of consecutive indices inside one brick, per axis: (offset in box, length, brick, first local index).
    for (int a = 0; a < 3; ++a) {
        auto& sg = s.seg[a];
        sg.clear();
        const bool per = g.axis(a).periodic;
        int prev = -2;
        for (int i = box[a].lo; i <= box[a].hi; ++i) {
            const int w = per ? wrapIndex(i, C.n[a]) : i;
            const int bc = w / C.T[a], lc = w % C.T[a];
            if (!sg.empty() && w == prev + 1 && bc == sg[sg.size() - 2]) {
                ++sg[sg.size() - 3];
            } else {
                sg.insert(sg.end(), {i - box[a].lo, 1, bc, lc});
            }
            prev = w;
        }
    }
    const std::int64_t vol = C.volume();
    for (std::size_t z = 0; z < s.seg[2].size(); z += 4)
        for (std::size_t y = 0; y < s.seg[1].size(); y += 4)
            for (std::size_t x = 0; x < s.seg[0].size(); x += 4) {
                const int* sx = &s.seg[0][x];
                const int* sy = &s.seg[1][y];
                const int* sz = &s.seg[2][z];
                const double* base;
                if (cx.j == 1) {
                    base = cx.field->coarse.data();
                } else {
                    const std::int64_t r = C.index.find(C.key(std::uint64_t(sx[2]), std::uint64_t(sy[2]), std::uint64_t(sz[2])));
                    WAVAMR_ASSERT(r >= 0 && C.store[std::size_t(r)] >= 0);
                    base = cx.coarseStore + C.store[std::size_t(r)] * vol;
                }
                for (int zz = 0; zz < sz[1]; ++zz)
                    for (int yy = 0; yy < sy[1]; ++yy)
                        std::memcpy(s.src.data() + sx[0] + std::int64_t(sd[0]) * ((sy[0] + yy) + std::int64_t(sd[1]) * (sz[0] + zz)),
                                    base + sx[3] + std::int64_t(C.T[0]) * ((sy[3] + yy) + std::int64_t(C.T[1]) * (sz[3] + zz)),
                                    std::size_t(sx[1]) * sizeof(double));
            }
}

/// First position in [at, end) of index >= target, searching forward from at.
inline std::int64_t gallop(const std::uint64_t* idx, std::int64_t at, std::int64_t end, std::uint64_t target) {
    if (at >= end || idx[at] >= target) return at;
    std::int64_t step = 1, lo = at;
    while (lo + step < end && idx[lo + step] < target) {
        lo += step;
        step *= 2;
    }
    const std::int64_t hi = std::min(lo + step, end);
    return std::int64_t(std::lower_bound(idx + lo + 1, idx + hi, target) - idx);
}

/// Detail kept at linear index @p lin in group (j, fam), or 0.
double detailAt(const WaveletField& f, int j, int fam, std::uint64_t lin) {
    const auto b = f.index.begin() + f.groupOffset[std::size_t(j * 8 + fam)];
    const auto e = f.index.begin() + f.groupOffset[std::size_t(j * 8 + fam + 1)];
    const auto it = std::lower_bound(b, e, lin);
    return it != e && *it == lin ? f.value[std::size_t(it - f.index.begin())] : 0.0;
}

template <int P>
void evaluateBrick(const LevelContext& cx, std::int64_t slot, Scratch& s) {
    const GridHierarchy& g = *cx.g;
    const WaveletField& f = *cx.field;
    const LevelPlan& L = *cx.L;
    const int j = cx.j;
    int bc[3];
    L.coords(L.keys[std::size_t(slot)], bc);
    Range br[3], box[3];
    brickRanges(L, bc, br);
    bool r[3], per[3];
    int nc[3], sj[3];
    for (int a = 0; a < 3; ++a) {
        box[a] = sourceRange(g, j, a, br[a].lo, br[a].hi);
        r[a] = g.refines(a, j);
        per[a] = g.axis(a).periodic;
        nc[a] = g.count(a, j - 1);
        sj[a] = g.stride(a, j);
    }
    gatherSource(cx, box, s);
    const int sd[3] = {box[0].size(), box[1].size(), box[2].size()};
    const std::uint32_t* req = cx.listBegin + cx.offsets[slot];
    const std::int64_t nreq = std::int64_t(cx.offsets[slot + 1] - cx.offsets[slot]);
    const bool kept = L.store[std::size_t(slot)] >= 0;

    auto oddCount = [&](int a) { return r[a] ? (br[a].hi + 1) / 2 - br[a].lo / 2 : 0; };
    const int w0 = br[0].size();
    const int wn1 = r[1] ? 2 * sd[1] - 1 : sd[1], wn2 = r[2] ? 2 * sd[2] - 1 : sd[2];
    if (!kept) {
        // Few requested points: their tensor predictions one by one are cheaper
        // than the brick's three passes.
        const std::int64_t full = std::int64_t(sd[1]) * sd[2] * (oddCount(0) * P + w0) +
                                  std::int64_t(sd[2]) * oddCount(1) * w0 * P +
                                  std::int64_t(oddCount(2)) * br[1].size() * w0 * P + 4 * L.volume();
        std::int64_t pointWise = 0;
        for (std::int64_t t = 0; t < nreq && pointWise < full; ++t) {
            int c[3];
            (*cx.unlinear)((*cx.points)[req[t]], c);
            std::int64_t len = 1, cost = 40;
            for (int a = 2; a >= 0; --a) {
                if (r[a] && ((c[a] >> L.sh[a]) & 1)) len *= P;
                cost += len;
            }
            pointWise += cost;
        }
        if (pointWise < full) {
            static const double one = 1.0;
            for (std::int64_t t = 0; t < nreq; ++t) {
                const std::uint64_t lin = (*cx.points)[req[t]];
                int c[3];
                (*cx.unlinear)(lin, c);
                int off[3], len[3], fam = 0;
                const double* wt[3];
                for (int a = 0; a < 3; ++a) {
                    const int k = c[a] >> L.sh[a];
                    if (r[a] && (k & 1)) {
                        const Stencil st = predictionStencil(P, nc[a], k >> 1, per[a]);
                        off[a] = st.start - box[a].lo;
                        len[a] = P;
                        wt[a] = st.weights;
                        fam |= 1 << a;
                    } else {
                        off[a] = (r[a] ? k >> 1 : k) - box[a].lo;
                        len[a] = 1;
                        wt[a] = &one;
                    }
                }
                // The transform's order: x innermost, then y, then z, each from q = 0 up.
                double sz = 0.0;
                for (int qz = 0; qz < len[2]; ++qz) {
                    double sy = 0.0;
                    for (int qy = 0; qy < len[1]; ++qy) {
                        const double* row = s.src.data() + off[0] + std::int64_t(sd[0]) * ((off[1] + qy) + std::int64_t(sd[1]) * (off[2] + qz));
                        double sx = 0.0;
                        for (int qx = 0; qx < len[0]; ++qx) sx += wt[0][qx] * row[qx];
                        sy += wt[1][qy] * sx;
                    }
                    sz += wt[2][qz] * sy;
                }
                cx.out[req[t]] = sz + detailAt(f, j, fam, lin);
            }
            return;
        }
    }

    // The brick's three passes on a work array over the brick's x range and the
    // y, z ranges its stencils reach (level-j indices, from 2*box.lo).
    s.work.resize(std::size_t(w0) * wn1 * wn2);
    double* W = s.work.data();
    const double* S = s.src.data();
    int xoff[64];
    const double* xw[64];
    for (int x = br[0].lo; x <= br[0].hi; ++x) {
        const int xi = x - br[0].lo;
        if (r[0] && (x & 1)) {
            const Stencil st = predictionStencil(P, nc[0], x >> 1, per[0]);
            xoff[xi] = st.start - box[0].lo;
            xw[xi] = st.weights;
        } else {
            xoff[xi] = (r[0] ? x >> 1 : x) - box[0].lo;
            xw[xi] = nullptr;
        }
    }
    // x pass (and the coarse points), on the rows whose y and z are coarse.
    for (int zi = 0; zi < sd[2]; ++zi)
        for (int yi = 0; yi < sd[1]; ++yi) {
            const double* srow = S + std::int64_t(sd[0]) * (yi + std::int64_t(sd[1]) * zi);
            double* wrow = W + std::int64_t(w0) * ((r[1] ? 2 * yi : yi) + std::int64_t(wn1) * (r[2] ? 2 * zi : zi));
            for (int xi = 0; xi < w0; ++xi) {
                const double* wt = xw[xi];
                const double* in = srow + xoff[xi];
                if (!wt) {
                    wrow[xi] = *in;
                    continue;
                }
                double acc = 0.0;
                for (int q = 0; q < P; ++q) acc += wt[q] * in[q];
                wrow[xi] = acc;
            }
        }
    const int ylo = r[1] ? 2 * box[1].lo : br[1].lo;
    const int zlo = r[2] ? 2 * box[2].lo : br[2].lo;
    // y pass: planes of coarse z, odd y of the brick, every x.
    if (r[1])
        for (int zi = 0; zi < sd[2]; ++zi) {
            double* plane = W + std::int64_t(w0) * wn1 * (r[2] ? 2 * zi : zi);
            for (int y = br[1].lo | 1; y <= br[1].hi; y += 2) {
                const Stencil st = predictionStencil(P, nc[1], y >> 1, per[1]);
                double* o = plane + std::int64_t(w0) * (y - ylo);
                const double* in[P];
                for (int q = 0; q < P; ++q) in[q] = plane + std::int64_t(w0) * (2 * (st.start + q) - ylo);
                for (int xi = 0; xi < w0; ++xi) {
                    double acc = 0.0;
                    for (int q = 0; q < P; ++q) acc += st.weights[q] * in[q][xi];
                    o[xi] = acc;
                }
            }
        }
    // z pass: odd z of the brick, every x and y of the brick.
    if (r[2])
        for (int z = br[2].lo | 1; z <= br[2].hi; z += 2) {
            const Stencil st = predictionStencil(P, nc[2], z >> 1, per[2]);
            for (int y = br[1].lo; y <= br[1].hi; ++y) {
                const std::int64_t yo = std::int64_t(w0) * (y - ylo);
                double* o = W + yo + std::int64_t(w0) * wn1 * (z - zlo);
                const double* in[P];
                for (int q = 0; q < P; ++q) in[q] = W + yo + std::int64_t(w0) * wn1 * (2 * (st.start + q) - zlo);
                for (int xi = 0; xi < w0; ++xi) {
                    double acc = 0.0;
                    for (int q = 0; q < P; ++q) acc += st.weights[q] * in[q][xi];
                    o[xi] = acc;
                }
            }
        }
    // The brick: predictions (and coarse values), then the level's details.
    double* B;
    if (kept) {
        B = cx.store + L.store[std::size_t(slot)] * L.volume();
    } else {
        s.brick.resize(std::size_t(L.volume()));
        B = s.brick.data();
    }
    for (int z = br[2].lo; z <= br[2].hi; ++z)
        for (int y = br[1].lo; y <= br[1].hi; ++y)
            std::memcpy(B + std::int64_t(L.T[0]) * ((y - br[1].lo) + std::int64_t(L.T[1]) * (z - br[2].lo)),
                        W + std::int64_t(w0) * ((y - ylo) + std::int64_t(wn1) * (z - zlo)), std::size_t(w0) * sizeof(double));
    const std::uint64_t* idx = f.index.data();
    const int s0 = sj[0];
    for (int fam = 1; fam < 8; ++fam) {
        std::int64_t at = f.groupOffset[std::size_t(j * 8 + fam)];
        const std::int64_t ge = f.groupOffset[std::size_t(j * 8 + fam + 1)];
        if (at == ge) continue;
        const std::uint64_t first = std::uint64_t(g.linear(br[0].lo * s0, br[1].lo * sj[1], br[2].lo * sj[2]));
        const std::uint64_t last = std::uint64_t(g.linear(br[0].hi * s0, br[1].hi * sj[1], br[2].hi * sj[2]));
        at = std::int64_t(std::lower_bound(idx + at, idx + ge, first) - idx);
        if (at == ge || idx[at] > last) continue;
        // Rows of this family: odd y (z) where its bit is set, even where not.
        const int y0 = r[1] ? ((fam & 2) ? br[1].lo | 1 : (br[1].lo + 1) & ~1) : br[1].lo;
        const int z0 = r[2] ? ((fam & 4) ? br[2].lo | 1 : (br[2].lo + 1) & ~1) : br[2].lo;
        const int dy = r[1] ? 2 : 1, dz = r[2] ? 2 : 1;
        for (int z = z0; z <= br[2].hi && at < ge; z += dz)
            for (int y = y0; y <= br[1].hi && at < ge; y += dy) {
                const std::uint64_t rowStart = std::uint64_t(g.linear(br[0].lo * s0, y * sj[1], z * sj[2]));
                const std::uint64_t rowEnd = rowStart + std::uint64_t(br[0].hi - br[0].lo) * std::uint64_t(s0);
                at = gallop(idx, at, ge, rowStart);
                double* row = B + std::int64_t(L.T[0]) * ((y - br[1].lo) + std::int64_t(L.T[1]) * (z - br[2].lo));
                for (; at < ge && idx[at] <= rowEnd; ++at) {
                    double& v = row[(idx[at] - rowStart) >> L.sh[0]];
                    v = v + f.value[std::size_t(at)];
                }
            }
    }
    for (std::int64_t t = 0; t < nreq; ++t) {
        int c[3];
        (*cx.unlinear)((*cx.points)[req[t]], c);
        cx.out[req[t]] = B[((c[0] >> L.sh[0]) - br[0].lo) +
                           std::int64_t(L.T[0]) * (((c[1] >> L.sh[1]) - br[1].lo) + std::int64_t(L.T[1]) * ((c[2] >> L.sh[2]) - br[2].lo))];
    }
}

std::int64_t concurrency() { return std::max(1, tbb::this_task_arena::max_concurrency()); }

std::int64_t workBytes(const GridHierarchy& g, const Plan& plan, std::int64_t npts) {
    const int J = g.maxLevel();
    std::int64_t bricks = 0, stores = 0, scratch = 0;
    for (int j = 1; j <= J; ++j) {
        const LevelPlan& L = plan.level[std::size_t(j)];
        bricks += std::int64_t(L.keys.size());
        std::int64_t s = L.storedCount * L.volume();
        if (j > 1) s += plan.level[std::size_t(j - 1)].storedCount * plan.level[std::size_t(j - 1)].volume();
        stores = std::max(stores, 8 * s);
        if (!L.keys.empty()) scratch = std::max(scratch, 8 * scratchDoubles(g, L, j));
    }
    const std::int64_t index = 4 * (bricks + 1) + 4 * plan.finePoints;  // offsets + list
    const std::int64_t result = 8 * npts;
    const std::int64_t p = plan.bytes();
    // The point-to-brick array (4 bytes a point) is freed before the levels
    // run, but the allocator seldom returns a block from the middle of the
    // heap: count it as held throughout, as resident memory shows.
    return std::max(plan.buildPeak, p + result + index + 4 * npts + stores + concurrency() * scratch);
}

}  // namespace

std::int64_t valuesAtWorkBytes(const GridHierarchy& grid, const std::vector<std::uint64_t>& points,
                               const SparseInverseOptions& options) {
    if (points.empty()) return 0;
    return workBytes(grid, buildPlan(grid, points, options.brickLog2), std::int64_t(points.size()));
}

std::int64_t valuesAtWorkBytes(const WaveletField& field, const std::vector<std::uint64_t>& points,
                               const SparseInverseOptions& options) {
    return valuesAtWorkBytes(field.grid, points, options);
}

std::vector<double> valuesAt(const WaveletField& field, const std::vector<std::uint64_t>& points,
                             const SparseInverseOptions& options) {
    const GridHierarchy& g = field.grid;
    const int J = g.maxLevel();
    auto report = [&](double pct) {
        reportProgress(options.progress, pct);
    };
    report(0.0);
    if (points.size() >= std::size_t(UINT32_MAX)) throw InputError("valuesAt: too many points (2^32 at most)");
    const Plan plan = buildPlan(g, points, options.brickLog2);
    const std::int64_t npts = std::int64_t(points.size());
    const Unlinear unlinear(g);
    std::vector<double> out(static_cast<std::size_t>(npts));

    // Requested points by brick (CSR over the bricks of all levels); level-0
    // points are read from the coarse grid at once.
    std::vector<std::uint32_t> base(std::size_t(J + 2), 0);
    for (int j = 1; j <= J; ++j) base[std::size_t(j + 1)] = base[std::size_t(j)] + std::uint32_t(plan.level[std::size_t(j)].keys.size());
    const std::uint32_t nBricks = base[std::size_t(J + 1)];
    std::vector<std::uint32_t> offsets(std::size_t(nBricks) + 1, 0), list;
    {
        std::unique_ptr<std::uint32_t[]> brickOf(new std::uint32_t[std::size_t(npts)]);
        const LevelPlan& C = plan.level[0];
        parallelForRange(0, npts, [&](std::int64_t b, std::int64_t e) {
            std::vector<std::uint64_t> lastKey(std::size_t(J + 1), kEmptyKey);
            std::vector<std::uint32_t> lastBrick(std::size_t(J + 1), 0);
            for (std::int64_t t = b; t < e; ++t) {
                int c[3];
                unlinear(points[std::size_t(t)], c);
                const int l = pointLevelOf(g, c[0], c[1], c[2]);
                if (l == 0) {
                    out[std::size_t(t)] = field.coarse[std::size_t((c[0] >> C.sh[0]) + std::int64_t(C.n[0]) * ((c[1] >> C.sh[1]) + std::int64_t(C.n[1]) * (c[2] >> C.sh[2])))];
                    brickOf[std::size_t(t)] = UINT32_MAX;
                    continue;
                }
                const LevelPlan& L = plan.level[std::size_t(l)];
                const std::uint64_t k = L.key(std::uint64_t(c[0] >> (L.sh[0] + L.lg[0])), std::uint64_t(c[1] >> (L.sh[1] + L.lg[1])),
                                              std::uint64_t(c[2] >> (L.sh[2] + L.lg[2])));
                if (k != lastKey[std::size_t(l)]) {
                    const std::int64_t r = L.index.find(k);
                    WAVAMR_ASSERT(r >= 0);
                    lastBrick[std::size_t(l)] = base[std::size_t(l)] + std::uint32_t(r);
                    lastKey[std::size_t(l)] = k;
                }
                brickOf[std::size_t(t)] = lastBrick[std::size_t(l)];
            }
        }, 1 << 14);
        for (std::int64_t t = 0; t < npts; ++t)
            if (brickOf[std::size_t(t)] != UINT32_MAX) ++offsets[std::size_t(brickOf[std::size_t(t)]) + 1];
        for (std::uint32_t b = 0; b < nBricks; ++b) offsets[std::size_t(b) + 1] += offsets[b];
        list.resize(offsets.back());
        std::vector<std::uint32_t> at(offsets.begin(), offsets.end() - 1);
        for (std::int64_t t = 0; t < npts; ++t) {
            const std::uint32_t b = brickOf[std::size_t(t)];
            if (b != UINT32_MAX) list[at[b]++] = std::uint32_t(t);
        }
    }

    // Kept bricks of two consecutive levels (not zeroed: every value read is written first).
    std::unique_ptr<double[]> prev, cur;
    tbb::enumerable_thread_specific<Scratch> scratch;
    for (int j = 1; j <= J; ++j) {
        const LevelPlan& L = plan.level[std::size_t(j)];
        if (L.keys.empty()) break;  // no brick here, none finer either
        cur.reset(new double[std::size_t(L.storedCount * L.volume())]);
        LevelContext cx{&g, &unlinear, &field, j, &L, &plan.level[std::size_t(j - 1)], prev.get(), cur.get(), &points,
                        list.data(), offsets.data() + base[std::size_t(j)], out.data()};
        parallelForRange(0, std::int64_t(L.keys.size()), [&](std::int64_t b, std::int64_t e) {
            Scratch& s = scratch.local();
            for (std::int64_t slot = b; slot < e; ++slot) {
                switch (g.order()) {
                    case 2: evaluateBrick<2>(cx, slot, s); break;
                    case 4: evaluateBrick<4>(cx, slot, s); break;
                    default: evaluateBrick<6>(cx, slot, s); break;
                }
            }
        }, 4);
        prev = std::move(cur);
        report(100.0 * j / J);
    }
    report(100.0);
    return out;
}

}  // namespace wavamr
