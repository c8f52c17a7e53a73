// Top-down sparse sampling (topdown.h): details level by level from the
// analytic function, only where the coarser level asks for them.
#include "wavamr/samples/topdown.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "wavamr/error.h"
#include "wavamr/wavelet/lifting.h"

namespace wavamr::samples {

namespace {

constexpr std::uint64_t kEmpty = ~std::uint64_t(0);
constexpr std::size_t kMinCapacity = 1024;
constexpr std::int64_t kChunk = 4096;  ///< candidates per evaluation batch (fixed: results do not depend on threads)

/// Slots of a SampleCache holding n keys: the smallest power of two >= 2 n.
std::size_t cacheCapacity(std::size_t n) {
    std::size_t cap = kMinCapacity;
    while (cap < 2 * n) cap *= 2;
    return cap;
}

/// Open-addressing hash map from linear fine index to sample value: 16 bytes a
/// slot, at most half full.
class SampleCache {
public:
    SampleCache() : slots_(kMinCapacity, Slot{kEmpty, 0.0}) {}
    const double* find(std::uint64_t key) const {
        for (std::size_t s = slotOf(key);; s = (s + 1) & (slots_.size() - 1)) {
            const Slot& sl = slots_[s];
            if (sl.key == key) return &sl.value;
            if (sl.key == kEmpty) return nullptr;
        }
    }
    /// @pre key is not in the cache.
    void insert(std::uint64_t key, double value) {
        if (2 * (size_ + 1) > slots_.size()) grow();
        place(key, value);
        ++size_;
    }
    std::size_t size() const { return size_; }

private:
    struct Slot {
        std::uint64_t key;
        double value;
    };
    std::size_t slotOf(std::uint64_t key) const {
        return std::size_t((key * 0x9E3779B97F4A7C15ull) >> 17) & (slots_.size() - 1);
    }
    void place(std::uint64_t key, double value) {
        std::size_t s = slotOf(key);
        while (slots_[s].key != kEmpty) s = (s + 1) & (slots_.size() - 1);
        slots_[s] = Slot{key, value};
    }
    void grow() {
        std::vector<Slot> old(slots_.size() * 2, Slot{kEmpty, 0.0});
        old.swap(slots_);
        for (const Slot& sl : old)
            if (sl.key != kEmpty) place(sl.key, sl.value);
    }
    std::vector<Slot> slots_;
    std::size_t size_ = 0;
};

/// Stencil of one axis: the fine coordinates of the level-(j-1) points a
/// level-j point is predicted from, and their weights (odd), or the point's
/// own coordinate (not odd: no prediction along this axis).
struct AxisList {
    bool odd = false;
    int len = 1;
    int pos[6] = {0, 0, 0, 0, 0, 0};
    const double* w = nullptr;
};

inline int wrap(int c, int n) {
    c %= n;
    return c < 0 ? c + n : c;
}

/// Appends the (sorted, unique) parts to the sorted unique @p all, a few at a
/// time, freeing each part as it goes: neighbouring parts share many keys, so
/// the peak stays near the result's size rather than the parts' sum.
void mergeUnique(std::vector<std::uint64_t>& all, std::vector<std::vector<std::uint64_t>>& parts) {
    for (std::size_t p0 = 0; p0 < parts.size(); p0 += 16) {
        const std::size_t before = all.size();
        for (std::size_t p = p0; p < std::min(parts.size(), p0 + 16); ++p) {
            all.insert(all.end(), parts[p].begin(), parts[p].end());
            std::vector<std::uint64_t>().swap(parts[p]);
        }
        std::sort(all.begin() + std::ptrdiff_t(before), all.end());
        std::inplace_merge(all.begin(), all.begin() + std::ptrdiff_t(before), all.end());
        all.erase(std::unique(all.begin(), all.end()), all.end());
    }
}

class TopDown {
public:
    TopDown(const AnalyticSample& s, const TopDownOptions& o, const GridHierarchy& g) : s_(s), o_(o), g_(g) {}

    WaveletField run(TopDownStats* stats);

private:
    std::array<int, 3> coords(std::uint64_t key) const {
        int x, y, z;
        g_.unlinear(std::int64_t(key), x, y, z);
        return {x, y, z};
    }
    std::uint64_t key(const std::array<int, 3>& c) const { return std::uint64_t(g_.linear(c[0], c[1], c[2])); }

    void stencil(int j, const std::array<int, 3>& c, AxisList L[3]) const {
        for (int a = 0; a < 3; ++a) {
            AxisList& l = L[a];
            const int ci = c[std::size_t(a)] / g_.stride(a, j);
            l.odd = g_.refines(a, j) && (ci & 1);
            if (!l.odd) {
                l.len = 1;
                l.pos[0] = c[std::size_t(a)];
                continue;
            }
            const bool per = g_.axis(a).periodic;
            const int nc = g_.count(a, j - 1), sc = g_.stride(a, j - 1);
            const Stencil st = predictionStencil(g_.order(), nc, ci / 2, per);
            l.len = st.size;
            l.w = st.weights;
            for (int q = 0; q < st.size; ++q) l.pos[q] = (per ? wrap(st.start + q, nc) : st.start + q) * sc;
        }
    }

    double sampleAt(const std::array<int, 3>& c) const {
        const double v = s_.at(c[0], c[1], c[2]);
        return o_.float32 ? double(float(v)) : v;
    }
    double cached(const std::array<int, 3>& c) const {
        const double* v = cache_.find(key(c));
        WAVAMR_ASSERT(v != nullptr);
        return *v;
    }

    /// The prediction of a level-j point from cached samples: the dense
    /// transform's separable sums (x innermost, then y, then z), each started
    /// at 0.0 and accumulated in stencil order, so the result is the same double.
    double predict(const AxisList L[3]) const {
        auto alongY = [&](int qz) {
            auto alongX = [&](int qy) {
                std::array<int, 3> c{L[0].pos[0], L[1].pos[qy], L[2].pos[qz]};
                if (!L[0].odd) return cached(c);
                double acc = 0.0;
                for (int q = 0; q < L[0].len; ++q) {
                    c[0] = L[0].pos[q];
                    acc += L[0].w[q] * cached(c);
                }
                return acc;
            };
            if (!L[1].odd) return alongX(0);
            double acc = 0.0;
            for (int q = 0; q < L[1].len; ++q) acc += L[1].w[q] * alongX(q);
            return acc;
        };
        if (!L[2].odd) return alongY(0);
        double acc = 0.0;
        for (int q = 0; q < L[2].len; ++q) acc += L[2].w[q] * alongY(q);
        return acc;
    }

    /// Evaluates f at every key not yet cached (sorted, unique), in parallel;
    /// inserts them in key order and updates ||u|| and the range.
    void evaluate(std::vector<std::uint64_t>& keys) {
        keys.erase(std::remove_if(keys.begin(), keys.end(), [&](std::uint64_t k) { return cache_.find(k) != nullptr; }), keys.end());
        if (std::int64_t(cache_.size() + keys.size()) > o_.maxSamples)
            throw RuntimeError("top-down sampling of '" + s_.name + "': more than " + std::to_string(o_.maxSamples) +
                               " samples needed (the field is not sparse at this size and eps; raise eps or use a smaller --n)");
        std::vector<double> vals(keys.size());
        parallelFor(0, std::int64_t(keys.size()), [&](std::int64_t t) { vals[std::size_t(t)] = sampleAt(coords(keys[std::size_t(t)])); }, 64);
        const auto dims = g_.dims();
        for (std::size_t t = 0; t < keys.size(); ++t) {
            const double v = vals[t];
            if (!std::isfinite(v)) throw InputError("sample '" + s_.name + "' is not finite at a grid point");
            cache_.insert(keys[t], v);
            const auto c = coords(keys[t]);
            if (c[0] < dims[0] && c[1] < dims[1] && c[2] < dims[2]) {
                if (!haveRange_) lo_ = hi_ = v, haveRange_ = true;
                lo_ = std::min(lo_, v);
                hi_ = std::max(hi_, v);
                norm_ = std::max(norm_, std::abs(v));
            }
        }
    }

    /// Details of level-j points @p pts (sorted, unique), in batches of kChunk.
    std::vector<double> details(int j, const std::vector<std::uint64_t>& pts) {
        std::vector<double> d(pts.size());
        for (std::size_t b = 0; b < pts.size(); b += kChunk) {
            const std::size_t e = std::min(pts.size(), b + std::size_t(kChunk));
            const std::int64_t sub = 256, nsub = std::int64_t((e - b + sub - 1) / sub);
            std::vector<std::vector<std::uint64_t>> parts(static_cast<std::size_t>(nsub));
            parallelFor(0, nsub, [&](std::int64_t p) {
                auto& out = parts[std::size_t(p)];
                const std::size_t pb = b + std::size_t(p * sub), pe = std::min(e, pb + std::size_t(sub));
                AxisList L[3];
                for (std::size_t t = pb; t < pe; ++t) {
                    const auto c = coords(pts[t]);
                    out.push_back(pts[t]);
                    stencil(j, c, L);
                    for (int qz = 0; qz < L[2].len; ++qz)
                        for (int qy = 0; qy < L[1].len; ++qy)
                            for (int qx = 0; qx < L[0].len; ++qx) out.push_back(key({L[0].pos[qx], L[1].pos[qy], L[2].pos[qz]}));
                }
                std::sort(out.begin(), out.end());
                out.erase(std::unique(out.begin(), out.end()), out.end());
            });
            std::vector<std::uint64_t> keys;
            mergeUnique(keys, parts);
            evaluate(keys);
            parallelFor(0, std::int64_t(e - b), [&](std::int64_t t) {
                const std::size_t i = b + std::size_t(t);
                const auto c = coords(pts[i]);
                AxisList L[3];
                stencil(j, c, L);
                d[i] = cached(c) - predict(L);
            }, 64);
        }
        computed_ += std::int64_t(pts.size());
        return d;
    }

    bool onLevel(int j, const std::array<int, 3>& c) const {
        for (int a = 0; a < 3; ++a)
            if (g_.refines(a, j) && ((c[std::size_t(a)] / g_.stride(a, j)) & 1)) return true;
        return false;
    }

    /// Every point of level j, in linear order.
    std::vector<std::uint64_t> wholeLevel(int j) const {
        const int n0 = g_.count(0, j), n1 = g_.count(1, j), n2 = g_.count(2, j);
        std::vector<std::uint64_t> out;
        for (int k = 0; k < n2; ++k)
            for (int y = 0; y < n1; ++y)
                for (int x = 0; x < n0; ++x) {
                    const std::array<int, 3> c{x * g_.stride(0, j), y * g_.stride(1, j), k * g_.stride(2, j)};
                    if (onLevel(j, c)) out.push_back(key(c));
                }
        return out;
    }

    /// Level-j points within `margin` level-(j-1) cells of each parent (sorted, unique).
    std::vector<std::uint64_t> children(int j, const std::vector<std::uint64_t>& parents) const {
        const int reach = 2 * o_.margin - 1;  // in level-j spacings
        // Parts of 512 parents, 32 parts at a time, merged as they come.
        const std::int64_t sub = 512, nsub = (std::int64_t(parents.size()) + sub - 1) / sub;
        std::vector<std::uint64_t> all;
        for (std::int64_t p0 = 0; p0 < nsub; p0 += 32) {
            const std::int64_t p1 = std::min(nsub, p0 + 32);
            std::vector<std::vector<std::uint64_t>> parts(static_cast<std::size_t>(p1 - p0));
            parallelFor(p0, p1, [&](std::int64_t p) {
                auto& out = parts[std::size_t(p - p0)];
                const std::size_t pb = std::size_t(p * sub), pe = std::min(parents.size(), pb + std::size_t(sub));
                for (std::size_t t = pb; t < pe; ++t) {
                    const auto c = coords(parents[t]);
                    int list[3][64];
                    int len[3];
                    for (int a = 0; a < 3; ++a) {
                        len[a] = 0;
                        const AxisLayout& ax = g_.axis(a);
                        if (ax.paddedSize == 1) {
                            list[a][len[a]++] = 0;
                            continue;
                        }
                        const int s = g_.stride(a, j);
                        for (int dlt = -reach; dlt <= reach; ++dlt) {
                            int x = c[std::size_t(a)] + dlt * s;
                            if (ax.periodic) x = wrap(x, ax.paddedSize);
                            else if (x < 0 || x > ax.paddedSize - 1) continue;
                            list[a][len[a]++] = x;
                        }
                    }
                    for (int qz = 0; qz < len[2]; ++qz)
                        for (int qy = 0; qy < len[1]; ++qy)
                            for (int qx = 0; qx < len[0]; ++qx) {
                                const std::array<int, 3> q{list[0][qx], list[1][qy], list[2][qz]};
                                if (onLevel(j, q)) out.push_back(key(q));
                            }
                }
                std::sort(out.begin(), out.end());
                out.erase(std::unique(out.begin(), out.end()), out.end());
            });
            mergeUnique(all, parts);
        }
        return all;
    }

    const AnalyticSample& s_;
    const TopDownOptions& o_;
    const GridHierarchy& g_;
    SampleCache cache_;
    double norm_ = 0.0, lo_ = 0.0, hi_ = 0.0;
    bool haveRange_ = false;
    std::int64_t computed_ = 0;
};

WaveletField TopDown::run(TopDownStats* stats) {
    const int J = g_.maxLevel();
    // Level 0: every coarse point.
    const int c0[3] = {g_.count(0, 0), g_.count(1, 0), g_.count(2, 0)};
    std::vector<std::uint64_t> coarseKeys;
    for (int k = 0; k < c0[2]; ++k)
        for (int y = 0; y < c0[1]; ++y)
            for (int x = 0; x < c0[0]; ++x) coarseKeys.push_back(key({x * g_.stride(0, 0), y * g_.stride(1, 0), k * g_.stride(2, 0)}));
    {
        std::vector<std::uint64_t> keys = coarseKeys;
        std::sort(keys.begin(), keys.end());
        evaluate(keys);
    }

    // Down the levels: candidates, their details, the ones held as parents.
    std::vector<std::vector<std::uint64_t>> heldIdx(std::size_t(J + 1));
    std::vector<std::vector<double>> heldVal(std::size_t(J + 1));
    std::vector<std::int64_t> perLevel(std::size_t(J + 1), 0);
    std::int64_t largest = 0, held = 0;
    for (int j = 1; j <= J; ++j) {
        // An axis that starts refining at level j brings details that no coarser
        // level announces (their parents are all along the other axes): such a
        // level is computed in full where it is small enough.
        bool starts = false;
        for (int a = 0; a < 3; ++a) starts |= g_.refines(a, j) && !g_.refines(a, j - 1);
        const bool full = j == 1 || g_.levelCount(j) <= o_.fullLevelPoints || (starts && g_.levelCount(j) <= o_.axisStartPoints);
        const std::vector<std::uint64_t> cand = full ? wholeLevel(j) : children(j, heldIdx[std::size_t(j - 1)]);
        const std::vector<double> d = details(j, cand);
        perLevel[std::size_t(j)] = std::int64_t(cand.size());
        largest = std::max(largest, std::int64_t(cand.size()));
        const double refine = o_.refineFactor * o_.eps * norm_;
        for (std::size_t t = 0; t < cand.size(); ++t)
            if (std::abs(d[t]) > refine) {
                heldIdx[std::size_t(j)].push_back(cand[t]);
                heldVal[std::size_t(j)].push_back(d[t]);
            }
        held += std::int64_t(heldIdx[std::size_t(j)].size());
        reportProgress(o_.progress, 90.0 * j / J);
    }

    // Keep |d| > eps ||u|| with the final norm, and close under the stencils,
    // finest level first: a level-j point's stencil lies on coarser levels.
    const double threshold = o_.eps * norm_;
    std::vector<std::vector<std::uint64_t>> need(std::size_t(J + 1));
    std::vector<std::vector<std::uint64_t>> keptIdx(std::size_t(J + 1));
    std::vector<std::vector<double>> keptVal(std::size_t(J + 1));
    std::int64_t closureAdded = 0;
    for (int j = J; j >= 1; --j) {
        const auto& hi = heldIdx[std::size_t(j)];
        const auto& hv = heldVal[std::size_t(j)];
        std::vector<std::uint64_t>& nj = need[std::size_t(j)];
        std::sort(nj.begin(), nj.end());
        nj.erase(std::unique(nj.begin(), nj.end()), nj.end());
        // Needed points whose detail is not held: compute it.
        std::vector<std::uint64_t> missing;
        for (std::uint64_t k : nj)
            if (!std::binary_search(hi.begin(), hi.end(), k)) missing.push_back(k);
        const std::vector<double> md = details(j, missing);
        // Merge: held above the threshold, needed ones (held or computed), in index order.
        auto& ki = keptIdx[std::size_t(j)];
        auto& kv = keptVal[std::size_t(j)];
        std::size_t a = 0, b = 0;
        while (a < hi.size() || b < missing.size()) {
            if (b == missing.size() || (a < hi.size() && hi[a] < missing[b])) {
                if (std::abs(hv[a]) > threshold || std::binary_search(nj.begin(), nj.end(), hi[a])) {
                    ki.push_back(hi[a]);
                    kv.push_back(hv[a]);
                }
                ++a;
            } else {
                ki.push_back(missing[b]);
                kv.push_back(md[b]);
                ++b;
            }
        }
        for (double v : kv) closureAdded += std::abs(v) <= threshold;
        std::vector<std::uint64_t>().swap(nj);
        std::vector<std::uint64_t>().swap(heldIdx[std::size_t(j)]);
        std::vector<double>().swap(heldVal[std::size_t(j)]);
        // Their stencil points of levels >= 1.
        const std::int64_t sub = 256, nsub = (std::int64_t(ki.size()) + sub - 1) / sub;
        for (std::int64_t p0 = 0; p0 < nsub; p0 += 32) {
            const std::int64_t p1 = std::min(nsub, p0 + 32);
            std::vector<std::vector<std::vector<std::uint64_t>>> parts(static_cast<std::size_t>(p1 - p0));
            parallelFor(p0, p1, [&](std::int64_t p) {
                auto& out = parts[std::size_t(p - p0)];
                out.assign(std::size_t(j), {});
                AxisList L[3];
                const std::size_t pb = std::size_t(p * sub), pe = std::min(ki.size(), pb + std::size_t(sub));
                for (std::size_t t = pb; t < pe; ++t) {
                    stencil(j, coords(ki[t]), L);
                    for (int qz = 0; qz < L[2].len; ++qz)
                        for (int qy = 0; qy < L[1].len; ++qy)
                            for (int qx = 0; qx < L[0].len; ++qx) {
                                const int lv = g_.pointLevel(L[0].pos[qx], L[1].pos[qy], L[2].pos[qz]);
                                if (lv >= 1) out[std::size_t(lv)].push_back(key({L[0].pos[qx], L[1].pos[qy], L[2].pos[qz]}));
                            }
                }
                // Neighbours share most stencil points: unique per part keeps the lists near their final size.
                for (auto& v : out) {
                    std::sort(v.begin(), v.end());
                    v.erase(std::unique(v.begin(), v.end()), v.end());
                }
            });
            // Merged a batch of parts at a time, so duplicates never pile up.
            for (int lv = 1; lv < j; ++lv) {
                std::vector<std::vector<std::uint64_t>> perLevel(parts.size());
                for (std::size_t p = 0; p < parts.size(); ++p) perLevel[p].swap(parts[p][std::size_t(lv)]);
                mergeUnique(need[std::size_t(lv)], perLevel);
            }
        }
    }

    // The field: coarse values, details grouped by level and family.
    WaveletField f;
    f.grid = g_;
    f.origin = s_.origin;
    f.spacing = s_.spacing;
    f.name = s_.name;
    f.eps = o_.eps;
    f.norm = NormKind::Max;
    f.normValue = norm_;
    f.inputMin = lo_;
    f.inputMax = hi_;
    f.sourceType = o_.float32 ? "float32" : "float64";
    f.coarse.resize(coarseKeys.size());
    for (std::size_t t = 0; t < coarseKeys.size(); ++t) f.coarse[t] = *cache_.find(coarseKeys[t]);
    f.groupOffset.assign(std::size_t((J + 1) * 8 + 1), 0);
    std::int64_t kept = 0;
    for (int j = 1; j <= J; ++j) kept += std::int64_t(keptIdx[std::size_t(j)].size());
    f.index.reserve(std::size_t(kept));
    f.value.reserve(std::size_t(kept));
    for (int j = 0; j <= J; ++j) {
        for (int fam = 0; fam < 8; ++fam) {
            f.groupOffset[std::size_t(j * 8 + fam)] = std::int64_t(f.index.size());
            if (j == 0 || fam == 0) continue;
            const auto& ki = keptIdx[std::size_t(j)];
            for (std::size_t t = 0; t < ki.size(); ++t) {
                const auto c = coords(ki[t]);
                if (g_.family(c[0], c[1], c[2]) != fam) continue;
                f.index.push_back(ki[t]);
                f.value.push_back(keptVal[std::size_t(j)][t]);
            }
        }
    }
    f.groupOffset.back() = std::int64_t(f.index.size());
    if (o_.progress) o_.progress(100.0);
    if (stats) {
        stats->samples = std::int64_t(cache_.size());
        stats->computed = computed_;
        stats->largestLevel = largest;
        stats->held = held;
        stats->closureAdded = closureAdded;
        stats->computedPerLevel = perLevel;
        stats->workBytes = sampleTopDownWorkBytes(stats->samples, largest, held, kept, g_.order(), g_.dimension());
    }
    return f;
}

}  // namespace

std::int64_t sampleTopDownWorkBytes(std::int64_t samples, std::int64_t largestLevel, std::int64_t held, std::int64_t kept, int order,
                                    int dim) {
    // Sample cache: 16-byte slots; while it grows the old half and the new table coexist.
    const std::int64_t cache = std::int64_t(cacheCapacity(std::size_t(std::max<std::int64_t>(samples, 0)))) * 16 * 3 / 2;
    // One level's candidates and their details, with the merge buffer of their
    // keys (8 + 8 + 8 bytes each) and the parts still being merged (~8).
    const std::int64_t level = largestLevel * 32;
    // Held details (index + value, grown by doubling), then the kept ones by
    // level, the field's copy and the closure's need lists.
    const std::int64_t details = held * 32 + kept * (16 + 16 + 16);
    // Stencil keys of one batch: candidates x stencil points, per part and merged.
    std::int64_t stencil = 1;
    for (int a = 0; a < dim; ++a) stencil *= order;
    const std::int64_t batch = kChunk * (stencil + 1) * 8 * 2;
    return cache + level + details + batch;
}

WaveletField sampleTopDown(const AnalyticSample& s, const TopDownOptions& o, TopDownStats* stats) {
    if (!(o.eps > 0) || !std::isfinite(o.eps)) throw InputError("eps must be a positive number (got " + std::to_string(o.eps) + ")");
    if (o.margin < 1 || o.margin > 8) throw InputError("top-down sampling: the margin must be 1..8 cells (got " + std::to_string(o.margin) + ")");
    if (!(o.refineFactor > 0) || o.refineFactor > 1)
        throw InputError("top-down sampling: the refine factor must be in (0, 1] (got " + std::to_string(o.refineFactor) + ")");
    if (!s.value) throw InputError("sample '" + s.name + "' has no value function");
    const GridHierarchy g(s.dims, s.periodic, o.order, o.maxLevels);
    if (double(g.paddedCount()) > 4.0e18) throw InputError("top-down sampling: more than 2^62 grid points");
    TopDown td(s, o, g);
    return td.run(stats);
}

}  // namespace wavamr::samples
