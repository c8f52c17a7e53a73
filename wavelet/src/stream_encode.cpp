// The out-of-core encoder (stream_encode.h): the finest level plane by plane,
// the coarser levels on the level-(J-1) array. Every sum below is written as
// its dense counterpart in transform.cpp / threshold.cpp writes it (same
// operands, same order), which is what makes the field bit-identical. The
// plane machinery is in stream_planes.h; the check in stream_check.cpp.
#include "wavamr/wavelet/stream_encode.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <memory>

#include "pad_weights.h"
#include "stream_planes.h"
#include "wavamr/error.h"
#include "wavamr/wavelet/transform.h"

namespace wavamr {

VolumePlanes::VolumePlanes(const Volume& v) : volume_(v) {
    header_ = v;
    header_.values = {};
    if (std::int64_t(v.values.size()) != v.count())
        throw InputError("volume '" + v.name + "' has " + std::to_string(v.values.size()) + " samples for its dims");
}

void VolumePlanes::readPlane(int z, double* out) {
    const std::int64_t n = std::int64_t(header_.dims[0]) * header_.dims[1];
    std::copy_n(volume_.values.data() + n * z, n, out);
}

namespace {

using namespace stream_detail;

/// Statistics of the first pass, as encode() and padVolume() compute them.
struct InputStats {
    double lo = 0, hi = 0;        ///< encode(): serial min / max (inputMin/Max)
    double padLo = 0, padHi = 0;  ///< padVolume(): min / max over chunks of 2^18 samples
    double norm = 0;              ///< fieldNorm
};

InputStats firstPass(PlaneSource& src, NormKind normKind, const ProgressCallback& progress, double pct) {
    const auto d = src.header().dims;
    const std::int64_t plane = std::int64_t(d[0]) * d[1];
    std::vector<double> buf(static_cast<std::size_t>(plane));
    InputStats s;
    const std::int64_t chunk = 1 << 18;
    double cl = 0, ch = 0;  // current chunk's
    bool firstChunk = true;
    double m = 0.0;
    long double sq = 0.0;
    std::int64_t t = 0;
    for (int z = 0; z < d[2]; ++z) {
        src.readPlane(z, buf.data());
        for (std::int64_t i = 0; i < plane; ++i, ++t) {
            const double v = buf[std::size_t(i)];
            if (!std::isfinite(v))
                throw InputError("the input holds a " + std::string(std::isnan(v) ? "NaN" : "infinite") + " value at index " +
                                 std::to_string(t));
            if (t == 0) s.lo = s.hi = v;
            s.lo = std::min(s.lo, v);
            s.hi = std::max(s.hi, v);
            if (t % chunk == 0) {
                if (!firstChunk) {  // std::min_element / max_element over the chunks keep the first of equals
                    if (cl < s.padLo) s.padLo = cl;
                    if (s.padHi < ch) s.padHi = ch;
                }
                cl = ch = v;
                if (firstChunk) s.padLo = cl, s.padHi = ch;
                firstChunk = false;
            }
            cl = std::min(cl, v);
            ch = std::max(ch, v);
            if (normKind == NormKind::Max) m = std::max(m, std::abs(v));
            else sq += (long double)v * v;
        }
        reportProgress(progress, pct * (z + 1) / d[2]);
    }
    if (cl < s.padLo) s.padLo = cl;
    if (s.padHi < ch) s.padHi = ch;
    s.norm = normKind == NormKind::Max ? m : double(std::sqrt(sq / (long double)t));
    return s;
}

/// Padded planes of the input, as padVolume builds them: x then y extension
/// inside an input plane; past a bounded z end, extrapolation from the last
/// min(order, nz) padded planes, clamped to the input's range.
class PaddedPlanes {
public:
    PaddedPlanes(const FineLevel& L, PlaneSource& src, double lo, double hi) : L_(L), src_(src), lo_(lo), hi_(hi) {
        for (int a = 0; a < 3; ++a) {
            pp_[a] = std::min(L.order, L.n[a]);
            if (L.p[a] > L.n[a]) w_[a] = pad_detail::paddingWeights(pp_[a], L.p[a] - L.n[a]);
        }
        in_.resize(std::size_t(std::int64_t(L.n[0]) * L.n[1]));
    }
    /// The z-padding tail (the odd plane being read is the caller's).
    static int planesHeld(const FineLevel& L) { return L.p[2] > L.n[2] ? std::min(L.order, L.n[2]) : 0; }

    void fill(int z, double* out) {
        const std::int64_t px = L_.p[0], py = L_.p[1];
        if (z >= L_.n[2]) {
            const int p = pp_[2], n = L_.n[2];
            if (tail_.empty()) {
                tail_.resize(std::size_t(p));
                for (int i = 0; i < p; ++i) {
                    tail_[std::size_t(i)].resize(std::size_t(L_.plane()));
                    fill(n - p + i, tail_[std::size_t(i)].data());
                }
            }
            const std::vector<double>& w = w_[2][std::size_t(z - n)];
            parallelForRange(0, L_.plane(), [&](std::int64_t b, std::int64_t e) {
                for (std::int64_t t = b; t < e; ++t) {
                    double acc = 0;
                    for (int i = 0; i < p; ++i) acc += w[std::size_t(i)] * tail_[std::size_t(i)][std::size_t(t)];
                    out[t] = std::clamp(acc, lo_, hi_);
                }
            }, 1 << 14);
            return;
        }
        src_.readPlane(z, in_.data());
        const int nx = L_.n[0], ny = L_.n[1];
        for (int j = 0; j < ny; ++j) std::copy_n(in_.data() + std::int64_t(j) * nx, nx, out + j * px);
        if (px > nx) {
            const int p = pp_[0];
            parallelFor(0, ny, [&](std::int64_t j) {
                double* line = out + j * px;
                for (int e = 0; e < px - nx; ++e) {
                    double acc = 0;
                    for (int i = 0; i < p; ++i) acc += w_[0][std::size_t(e)][std::size_t(i)] * line[nx - p + i];
                    line[nx + e] = std::clamp(acc, lo_, hi_);
                }
            }, 16);
        }
        if (py > ny) {
            const int p = pp_[1];
            parallelForRange(0, px, [&](std::int64_t b, std::int64_t e1) {
                for (std::int64_t i = b; i < e1; ++i) {
                    double* line = out + i;
                    for (int e = 0; e < py - ny; ++e) {
                        double acc = 0;
                        for (int q = 0; q < p; ++q) acc += w_[1][std::size_t(e)][std::size_t(q)] * line[(ny - p + q) * px];
                        line[(ny + e) * px] = std::clamp(acc, lo_, hi_);
                    }
                }
            }, 256);
        }
    }

private:
    const FineLevel& L_;
    PlaneSource& src_;
    double lo_, hi_;
    int pp_[3];
    std::vector<std::vector<double>> w_[3];
    std::vector<double> in_;
    std::vector<std::vector<double>> tail_;
};

using Marks = std::unique_ptr<std::atomic<std::uint8_t>[]>;

/// closeMarks (threshold.cpp) on the level-(J-1) array, levels J-1 .. 1.
void closeCoarseMarks(const CoarseGrid& C, Marks& mark) {
    const GridHierarchy& g = C.g;
    const int order = g.order();
    for (int j = g.maxLevel() - 1; j >= 1; --j) {
        const int n[3] = {g.count(0, j), g.count(1, j), g.count(2, j)};
        const int rs[3] = {C.ratio(0, j), C.ratio(1, j), C.ratio(2, j)};
        const int rc[3] = {C.ratio(0, j - 1), C.ratio(1, j - 1), C.ratio(2, j - 1)};
        const int nc[3] = {g.count(0, j - 1), g.count(1, j - 1), g.count(2, j - 1)};
        const bool r[3] = {g.refines(0, j), g.refines(1, j), g.refines(2, j)};
        parallelFor(0, std::int64_t(n[1]) * n[2], [&](std::int64_t row) {
            const int cy = int(row % n[1]), cz = int(row / n[1]);
            for (int cx = 0; cx < n[0]; ++cx) {
                const int c[3] = {cx, cy, cz};
                bool odd[3], any = false;
                for (int a = 0; a < 3; ++a) {
                    odd[a] = r[a] && (c[a] & 1);
                    any |= odd[a];
                }
                if (!any) continue;
                if (!mark[C.at(std::int64_t(cx) * rs[0], std::int64_t(cy) * rs[1], std::int64_t(cz) * rs[2])].load(std::memory_order_relaxed))
                    continue;
                int list[3][6], len[3];
                for (int a = 0; a < 3; ++a) {
                    if (!odd[a]) {
                        list[a][0] = c[a] * rs[a];
                        len[a] = 1;
                        continue;
                    }
                    const bool per = g.axis(a).periodic;
                    const Stencil st = predictionStencil(order, nc[a], c[a] / 2, per);
                    len[a] = st.size;
                    for (int q = 0; q < st.size; ++q) {
                        int ci = st.start + q;
                        if (per) ci = ((ci % nc[a]) + nc[a]) % nc[a];
                        list[a][q] = ci * rc[a];
                    }
                }
                for (int qz = 0; qz < len[2]; ++qz)
                    for (int qy = 0; qy < len[1]; ++qy)
                        for (int qx = 0; qx < len[0]; ++qx)
                            mark[C.at(list[0][qx], list[1][qy], list[2][qz])].store(1, std::memory_order_relaxed);
            }
        }, 4);
    }
}

/// Kept level-J details of one family, ascending linear index.
struct FamilyList {
    std::vector<std::uint64_t> index;
    std::vector<double> value;
};

}  // namespace

std::int64_t encodeStreamWorkBytes(const GridHierarchy& g, std::int64_t keptDetails) {
    const FineLevel L(g);
    const std::int64_t plane = L.plane() * 8;
    const std::int64_t inPlane = std::int64_t(L.n[0]) * L.n[1] * 8;
    const std::int64_t kept = keptDetails * 40;
    if (g.maxLevel() == 0) return g.paddedCount() * 8 + inPlane + kept;
    const std::int64_t n1 = L.count1();
    // Level J: the level-(J-1) array, the subdivided planes with their sources,
    // the z prediction, the padded planes and the input plane.
    const int oddPlane = L.r[2] ? 1 : 0;
    const std::int64_t fine = n1 * 8 +
                              plane * (SubdividedPlanes::planesHeld(L, true) + FinePrediction::planesHeld(L) + oddPlane + PaddedPlanes::planesHeld(L)) +
                              inPlane;
    // Coarser levels: the array and the copy the level-(J-1) subdivision works
    // in; then the array and one mark byte a point.
    const std::int64_t coarse = n1 * 16;
    return std::max(fine, coarse) + kept;
}

namespace {

/// The finest level streamed: its kept details by family, and the level-(J-1) array.
struct FinestLevel {
    std::vector<double> v;  ///< values at the level-(J-1) points, compact (CoarseGrid)
    FamilyList fam[8];      ///< kept level-J details by family, ascending index
};

/// Level J plane by plane: z-coarse planes subdivided in x and y, z-odd planes
/// predicted in z; details u - prediction kept above the threshold.
FinestLevel streamFinestLevel(const GridHierarchy& g, const FineLevel& L, PlaneSource& src, const InputStats& stats,
                              double threshold, const ProgressCallback& progress) {
    FinestLevel result;
    result.v.resize(std::size_t(L.count1()));
    std::vector<double>& v = result.v;
    FamilyList* fam = result.fam;
    PaddedPlanes padded(L, src, stats.padLo, stats.padHi);
    SubdividedPlanes cache(L, [&](int z, double* out) { padded.fill(z, out); }, true);
    FinePrediction predict(L, cache);
    std::vector<double> oddPlane(L.plane() > 0 && L.r[2] ? std::size_t(L.plane()) : 0);
    const std::int64_t px = L.p[0], py = L.p[1];
    const int xs = L.r[0] ? 2 : 1, ys = L.r[1] ? 2 : 1, zs = L.r[2] ? 2 : 1;
    struct Kept {
        std::uint64_t index;
        double value;
        int family;
    };
    const std::int64_t rowBlock = 16;
    const std::int64_t blocks = (py + rowBlock - 1) / rowBlock;
    std::vector<std::vector<Kept>> part(static_cast<std::size_t>(blocks));
    for (int kz = 0; kz < L.p[2]; ++kz) {
        const double* u = nullptr;
        const double* pr;
        if (L.zCoarse(kz)) {
            pr = predict.at(kz, &u);
        } else {
            pr = predict.at(kz);
            padded.fill(kz, oddPlane.data());
            u = oddPlane.data();
        }
        const bool zOdd = !L.zCoarse(kz);
        parallelFor(0, blocks, [&](std::int64_t b) {
            std::vector<Kept>& out = part[std::size_t(b)];
            out.clear();
            for (std::int64_t ky = b * rowBlock; ky < std::min(py, (b + 1) * rowBlock); ++ky) {
                const bool yOdd = L.r[1] && (ky & 1);
                const bool rowCoarse = !yOdd && !zOdd;
                if (rowCoarse && !L.r[0]) continue;
                const double* ur = u + ky * px;
                const double* prr = pr + ky * px;
                const std::uint64_t base = std::uint64_t(g.linear(0, int(ky), kz));
                const int famYZ = (yOdd ? 2 : 0) | (zOdd ? 4 : 0);
                const std::int64_t step = rowCoarse ? 2 : 1;
                for (std::int64_t i = rowCoarse ? 1 : 0; i < px; i += step) {
                    const double d = ur[i] - prr[i];
                    if (std::abs(d) > threshold) out.push_back({base + std::uint64_t(i), d, famYZ | ((L.r[0] && (i & 1)) ? 1 : 0)});
                }
            }
            if (out.capacity() > 4 * out.size() + 64) std::vector<Kept>(out).swap(out);
        });
        for (const auto& p : part)
            for (const Kept& k : p) {
                fam[k.family].index.push_back(k.index);
                fam[k.family].value.push_back(k.value);
            }
        if (!zOdd) {
            // The plane's level-(J-1) points (u: values as padVolume gives them).
            double* dst = v.data() + std::int64_t(kz / zs) * L.plane1();
            parallelFor(0, L.n1[1], [&](std::int64_t y1) {
                const double* row = u + y1 * ys * px;
                double* o = dst + y1 * L.n1[0];
                for (int x1 = 0; x1 < L.n1[0]; ++x1) o[x1] = row[std::int64_t(x1) * xs];
            }, 16);
        }
        checkInterrupt(progress, 20.0 + 60.0 * (kz + 1) / L.p[2]);
    }
    return result;
}

/// Levels J-1 .. 1 in place on the level-(J-1) array (forwardTransform's).
void transformCoarseLevels(const CoarseGrid& C, std::vector<double>& v) {
    for (int j = C.g.maxLevel() - 1; j >= 1; --j) {
        std::vector<double> w = gatherFrom(C, j, v);
        subdivideLevel(C.g, j, w);
        applyAt(C, j, w, v, [](double& c, double p) { c -= p; });
    }
}

/// Keep marks on the level-(J-1) array: level 0, details above the threshold,
/// the stencils of the kept level-J details, closed down the levels (keepMask's set).
Marks keepMarks(const CoarseGrid& C, const FineLevel& L, const FinestLevel& finest, double threshold) {
    const GridHierarchy& g = C.g;
    const std::vector<double>& v = finest.v;
    const FamilyList* fam = finest.fam;
    const std::int64_t n1 = C.count();
    Marks mark(new std::atomic<std::uint8_t>[std::size_t(n1)]);
    parallelForRange(0, n1, [&](std::int64_t b, std::int64_t e) {
        for (std::int64_t t = b; t < e; ++t) {
            const std::int64_t x = t % C.n1[0], yz = t / C.n1[0], y = yz % C.n1[1], z = yz / C.n1[1];
            const int lv = std::max({C.axisLevel[0][std::size_t(x)], C.axisLevel[1][std::size_t(y)], C.axisLevel[2][std::size_t(z)]});
            mark[t].store(lv == 0 || std::abs(v[std::size_t(t)]) > threshold, std::memory_order_relaxed);
        }
    }, 1 << 14);
    for (int fm = 1; fm < 8; ++fm) {
        const FamilyList& fl = fam[fm];
        parallelForRange(0, std::int64_t(fl.index.size()), [&](std::int64_t b, std::int64_t e) {
            for (std::int64_t t = b; t < e; ++t) {
                int c[3];
                g.unlinear(std::int64_t(fl.index[std::size_t(t)]), c[0], c[1], c[2]);
                int list[3][6], len[3];
                for (int a = 0; a < 3; ++a) {
                    if (!(L.r[a] && (c[a] & 1))) {
                        list[a][0] = L.r[a] ? c[a] / 2 : c[a];
                        len[a] = 1;
                        continue;
                    }
                    const AxisTable& st = L.st[a];
                    len[a] = L.order;
                    for (int q = 0; q < L.order; ++q) list[a][q] = st.index[std::size_t((c[a] / 2) * L.order + q)];
                }
                for (int qz = 0; qz < len[2]; ++qz)
                    for (int qy = 0; qy < len[1]; ++qy)
                        for (int qx = 0; qx < len[0]; ++qx)
                            mark[C.at(list[0][qx], list[1][qy], list[2][qz])].store(1, std::memory_order_relaxed);
            }
        }, 1 << 12);
    }
    closeCoarseMarks(C, mark);
    return mark;
}

/// The field's coarse values and detail lists: the marked coarser points of
/// the array bucketed by (level, family), chunks joined in index order
/// (fieldFromDense), then the level-J lists. Frees the array and the lists.
void assembleField(WaveletField& f, const CoarseGrid& C, FinestLevel& finest, Marks mark) {
    const GridHierarchy& g = C.g;
    const int J = g.maxLevel();
    const std::int64_t n1 = C.count();
    std::vector<double>& v = finest.v;
    FamilyList* fam = finest.fam;
    const int groups = (J + 1) * 8;
    const std::int64_t chunk = 1 << 16;
    const std::int64_t nChunks = (n1 + chunk - 1) / chunk;
    struct Entry {
        std::uint64_t index;
        double value;
    };
    std::vector<std::vector<std::vector<Entry>>> parts(static_cast<std::size_t>(nChunks));
    parallelFor(0, nChunks, [&](std::int64_t ci) {
        std::vector<std::vector<Entry>>* buckets = nullptr;
        const std::int64_t end = std::min(n1, (ci + 1) * chunk);
        for (std::int64_t t = ci * chunk; t < end; ++t) {
            if (!mark[t].load(std::memory_order_relaxed)) continue;
            const std::int64_t x = t % C.n1[0], yz = t / C.n1[0], y = yz % C.n1[1], z = yz / C.n1[1];
            const int lv[3] = {C.axisLevel[0][std::size_t(x)], C.axisLevel[1][std::size_t(y)], C.axisLevel[2][std::size_t(z)]};
            const int l = std::max({lv[0], lv[1], lv[2]});
            if (l == 0) continue;
            int family = 0;
            for (int a = 0; a < 3; ++a)
                if (lv[a] == l) family |= 1 << a;
            if (!buckets) {
                buckets = &parts[std::size_t(ci)];
                buckets->assign(std::size_t(groups), {});
            }
            (*buckets)[std::size_t(l * 8 + family)].push_back(
                {std::uint64_t(g.linear(int(x * C.s1[0]), int(y * C.s1[1]), int(z * C.s1[2]))), v[std::size_t(t)]});
        }
    });
    mark.reset();

    // Coarse values: the level-0 points of the array.
    const int c0[3] = {g.count(0, 0), g.count(1, 0), g.count(2, 0)};
    const int r0[3] = {C.ratio(0, 0), C.ratio(1, 0), C.ratio(2, 0)};
    f.coarse.resize(std::size_t(g.levelCount(0)));
    for (int k = 0; k < c0[2]; ++k)
        for (int jj = 0; jj < c0[1]; ++jj)
            for (int i = 0; i < c0[0]; ++i)
                f.coarse[std::size_t(i + std::int64_t(c0[0]) * (jj + std::int64_t(c0[1]) * k))] =
                    v[std::size_t(C.at(std::int64_t(i) * r0[0], std::int64_t(jj) * r0[1], std::int64_t(k) * r0[2]))];
    std::vector<double>().swap(v);

    for (int gi = 0; gi < groups; ++gi) {
        std::int64_t n = 0;
        if (gi / 8 == J) n = std::int64_t(fam[gi % 8].index.size());
        else
            for (const auto& b : parts)
                if (!b.empty()) n += std::int64_t(b[std::size_t(gi)].size());
        f.groupOffset[std::size_t(gi + 1)] = f.groupOffset[std::size_t(gi)] + n;
    }
    f.index.resize(std::size_t(f.groupOffset.back()));
    f.value.resize(f.index.size());
    for (int gi = 0; gi < J * 8; ++gi) {
        std::int64_t at = f.groupOffset[std::size_t(gi)];
        for (const auto& b : parts)
            if (!b.empty())
                for (const Entry& e : b[std::size_t(gi)]) {
                    f.index[std::size_t(at)] = e.index;
                    f.value[std::size_t(at)] = e.value;
                    ++at;
                }
    }
    std::vector<std::vector<std::vector<Entry>>>().swap(parts);
    for (int fm = 1; fm < 8; ++fm) {
        const std::int64_t at = f.groupOffset[std::size_t(J * 8 + fm)];
        std::copy(fam[fm].index.begin(), fam[fm].index.end(), f.index.begin() + at);
        std::copy(fam[fm].value.begin(), fam[fm].value.end(), f.value.begin() + at);
        fam[fm] = FamilyList();
    }
}

}  // namespace

WaveletField encodeStream(PlaneSource& src, const EncodeOptions& opt) {
    if (!(opt.eps > 0) || !std::isfinite(opt.eps))
        throw InputError("eps must be a positive number (got " + std::to_string(opt.eps) + ")");
    const Volume& hdr = src.header();
    if (hdr.count() <= 0) throw InputError("volume '" + hdr.name + "' is empty");
    const GridHierarchy g(hdr.dims, opt.periodic, opt.order, opt.maxLevels);
    const ProgressCallback& progress = opt.progress;
    checkInterrupt(progress, 0.0);
    const InputStats stats = firstPass(src, opt.norm, progress, 20.0);
    const double threshold = opt.eps * stats.norm;
    const int J = g.maxLevel();

    WaveletField f;
    f.grid = g;
    f.origin = hdr.origin;
    f.spacing = hdr.spacing;
    f.name = hdr.name;
    f.sourceType = hdr.dtype;
    f.eps = opt.eps;
    f.norm = opt.norm;
    f.normValue = stats.norm;
    f.inputMin = stats.lo;
    f.inputMax = stats.hi;
    f.groupOffset.assign(std::size_t((J + 1) * 8 + 1), 0);
    const FineLevel L(g);
    if (J == 0) {
        // No levels: the field is the input (no axis is padded without a level).
        f.coarse.resize(std::size_t(g.paddedCount()));
        for (int z = 0; z < L.n[2]; ++z) src.readPlane(z, f.coarse.data() + std::int64_t(z) * L.plane());
        checkInterrupt(progress, 100.0);
        return f;
    }

    FinestLevel finest = streamFinestLevel(g, L, src, stats, threshold, progress);
    const CoarseGrid C(g);
    transformCoarseLevels(C, finest.v);
    checkInterrupt(progress, 85.0);
    Marks mark = keepMarks(C, L, finest, threshold);
    checkInterrupt(progress, 92.0);
    assembleField(f, C, finest, std::move(mark));
    checkInterrupt(progress, 100.0);
    return f;
}

}  // namespace wavamr
