#include "wavamr/tetra/check.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <tbb/parallel_sort.h>
#include <type_traits>

#include "wavamr/error.h"

namespace wavamr {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr std::int64_t kChunk = 1 << 14;

using Vec = std::array<double, 3>;
Vec sub(const Vec& a, const Vec& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec cross(const Vec& a, const Vec& b) { return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}; }
double dot(const Vec& a, const Vec& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
double norm(const Vec& a) { return std::sqrt(dot(a, a)); }

/// Per-chunk quality figures, combined in chunk order.
struct Quality {
    double volume = 0, minVol = std::numeric_limits<double>::infinity(), maxVol = -std::numeric_limits<double>::infinity();
    double minAngle = 180, maxAngle = 0, maxAspect = 0, sumAspect = 0;
    std::int64_t inverted = 0, rated = 0;
    std::int64_t below[3] = {0, 0, 0};  ///< cells with smallest angle < 10, 20, 30 degrees
    void rate(double cellMin) {
        for (int k = 0; k < 3; ++k) below[k] += cellMin < 10.0 * (k + 1);
    }
};

/// A face occurrence: sorted vertex ids packed with the orientation parity in bit 0.
template <int Words>
struct FaceKey {
    std::array<std::uint64_t, Words> w{};
    bool operator<(const FaceKey& o) const { return w < o.w; }
    bool sameFace(const FaceKey& o) const {
        for (int k = 0; k < Words; ++k)
            if ((k + 1 == Words ? (w[std::size_t(k)] >> 1) != (o.w[std::size_t(k)] >> 1) : w[std::size_t(k)] != o.w[std::size_t(k)])) return false;
        return true;
    }
    int parity() const { return int(w[std::size_t(Words - 1)] & 1); }
};

/// Sorts up to 3 ids, returning the parity of the permutation.
template <int N>
int sortIds(std::array<std::int64_t, N>& v) {
    int parity = 0;
    for (int i = 0; i < N; ++i)
        for (int j = 0; j + 1 < N - i; ++j)
            if (v[std::size_t(j)] > v[std::size_t(j + 1)]) {
                std::swap(v[std::size_t(j)], v[std::size_t(j + 1)]);
                parity ^= 1;
            }
    return parity;
}

template <int Words, int N>
FaceKey<Words> packFace(std::array<std::int64_t, N> v) {
    const int parity = sortIds<N>(v);
    FaceKey<Words> k;
    if constexpr (Words == 1) {
        // N ids of 63/N bits each, parity in bit 0.
        const int bits = 63 / N;
        std::uint64_t x = 0;
        for (int i = 0; i < N; ++i) x = (x << bits) | std::uint64_t(v[std::size_t(i)]);
        k.w[0] = (x << 1) | std::uint64_t(parity);
    } else {
        // first id in word 0, the others (31 bits each) in word 1
        k.w[0] = std::uint64_t(v[0]);
        std::uint64_t x = 0;
        for (int i = 1; i < N; ++i) x = (x << 31) | std::uint64_t(v[std::size_t(i)]);
        k.w[std::size_t(Words - 1)] = (x << 1) | std::uint64_t(parity);
    }
    return k;
}

bool conformingVerdict(const MeshCheck& r, double tol, std::string* why) {
    auto fail = [&](const std::string& w) {
        if (why) *why = w;
        return false;
    };
    if (r.cells == 0) return fail("no cells");
    if (r.unmatchedInteriorFaces) return fail(std::to_string(r.unmatchedInteriorFaces) + " unmatched interior faces (cracks)");
    if (r.overusedFaces) return fail(std::to_string(r.overusedFaces) + " faces used by more than two cells");
    if (r.foldedFaces) return fail(std::to_string(r.foldedFaces) + " faces shared by two cells on the same side");
    if (r.inverted) return fail(std::to_string(r.inverted) + " inverted or flat cells");
    if (!(std::abs(r.volume - r.domainVolume) <= tol * std::max(r.domainVolume, 1e-300)))
        return fail("cell volume " + std::to_string(r.volume) + " differs from the domain's " + std::to_string(r.domainVolume));
    return true;
}
}  // namespace

MeshCheck checkMesh(const CellMesh& mesh, const MeshCheckOptions& options) {
    auto report = [&](double pct) {
        reportProgress(options.progress, pct);
    };
    MeshCheck r;
    if (mesh.cellType == CellType::Tetra) r.dimension = 3;
    else if (mesh.cellType == CellType::Triangle) r.dimension = 2;
    else throw InputError(std::string("mesh check: cells must be tetrahedra or triangles, not ") + cellTypeName(mesh.cellType));
    const int npc = r.dimension + 1;
    const std::int64_t nPoints = std::int64_t(mesh.points.size() / 3);
    const std::int64_t connLen = std::int64_t(mesh.wideIds() ? mesh.conn64.size() : mesh.conn32.size());
    if (connLen % npc != 0) throw InputError("mesh check: connectivity length is not a multiple of " + std::to_string(npc));
    const std::int64_t nCells = connLen / npc;
    r.cells = nCells;
    r.points = nPoints;
    auto id = [&](std::int64_t k) -> std::int64_t { return mesh.wideIds() ? mesh.conn64[std::size_t(k)] : mesh.conn32[std::size_t(k)]; };
    for (std::int64_t k = 0; k < connLen; ++k) {
        const std::int64_t v = id(k);
        if (v < 0 || v >= nPoints)
            throw InputError("mesh check: cell " + std::to_string(k / npc) + " references point " + std::to_string(v) + " of " + std::to_string(nPoints));
    }
    report(0.0);

    // Merge points at identical coordinates: rep[i] is the first such point.
    std::vector<std::int64_t> order(static_cast<std::size_t>(nPoints)), rep(static_cast<std::size_t>(nPoints));
    std::iota(order.begin(), order.end(), std::int64_t(0));
    const float* P = mesh.points.data();
    tbb::parallel_sort(order.begin(), order.end(), [&](std::int64_t a, std::int64_t b) {
        for (int c = 0; c < 3; ++c)
            if (P[3 * a + c] != P[3 * b + c]) return P[3 * a + c] < P[3 * b + c];
        return a < b;
    });
    for (std::int64_t k = 0; k < nPoints; ++k) {
        const std::int64_t i = order[std::size_t(k)];
        if (k > 0) {
            const std::int64_t j = order[std::size_t(k - 1)];
            if (P[3 * i] == P[3 * j] && P[3 * i + 1] == P[3 * j + 1] && P[3 * i + 2] == P[3 * j + 2]) {
                rep[std::size_t(i)] = rep[std::size_t(j)];
                ++r.duplicatePoints;
                continue;
            }
        }
        rep[std::size_t(i)] = i;
    }
    order.clear();
    order.shrink_to_fit();
    std::vector<std::uint8_t> usedMark(std::size_t(nPoints), 0);
    for (std::int64_t k = 0; k < connLen; ++k) usedMark[std::size_t(id(k))] = 1;
    r.usedPoints = std::count(usedMark.begin(), usedMark.end(), std::uint8_t(1));
    usedMark.clear();

    // Domain box.
    if (options.useDomain) {
        r.domainLo = options.domainLo;
        r.domainHi = options.domainHi;
    } else if (nPoints > 0) {
        for (int c = 0; c < 3; ++c) {
            r.domainLo[std::size_t(c)] = std::numeric_limits<double>::infinity();
            r.domainHi[std::size_t(c)] = -std::numeric_limits<double>::infinity();
        }
        for (std::int64_t i = 0; i < nPoints; ++i)
            for (int c = 0; c < 3; ++c) {
                r.domainLo[std::size_t(c)] = std::min(r.domainLo[std::size_t(c)], double(P[3 * i + c]));
                r.domainHi[std::size_t(c)] = std::max(r.domainHi[std::size_t(c)], double(P[3 * i + c]));
            }
    }
    bool flatAxis[3];
    int planeAxes[3], nPlane = 0;
    r.domainVolume = 1.0;
    for (int c = 0; c < 3; ++c) {
        flatAxis[c] = !(r.domainHi[std::size_t(c)] > r.domainLo[std::size_t(c)]);
        if (!flatAxis[c]) {
            planeAxes[nPlane++] = c;
            r.domainVolume *= r.domainHi[std::size_t(c)] - r.domainLo[std::size_t(c)];
        }
    }
    if (nPoints == 0 || nPlane < r.dimension) r.domainVolume = 0.0;
    auto pt = [&](std::int64_t v) -> Vec { return {double(P[3 * v]), double(P[3 * v + 1]), double(P[3 * v + 2])}; };
    report(10.0);

    // Volumes and quality, per chunk of cells.
    const std::int64_t nChunks = (nCells + kChunk - 1) / kChunk;
    std::vector<Quality> q(static_cast<std::size_t>(nChunks));
    parallelFor(0, nChunks, [&](std::int64_t ch) {
        Quality& Q = q[std::size_t(ch)];
        for (std::int64_t e = ch * kChunk; e < std::min(nCells, (ch + 1) * kChunk); ++e) {
            if (r.dimension == 3) {
                const Vec p0 = pt(id(4 * e)), p1 = pt(id(4 * e + 1)), p2 = pt(id(4 * e + 2)), p3 = pt(id(4 * e + 3));
                const Vec u = sub(p1, p0), v = sub(p2, p0), w = sub(p3, p0);
                const double six = dot(u, cross(v, w));
                const double vol = six / 6.0;
                Q.volume += vol;
                Q.minVol = std::min(Q.minVol, vol);
                Q.maxVol = std::max(Q.maxVol, vol);
                if (!(vol > 0)) {
                    ++Q.inverted;
                    continue;
                }
                // Outward normals of the faces opposite each vertex (area vectors x2).
                const Vec n[4] = {cross(sub(p2, p1), sub(p3, p1)), cross(sub(p3, p0), sub(p2, p0)), cross(sub(p1, p0), sub(p3, p0)),
                                  cross(sub(p2, p0), sub(p1, p0))};
                double area = 0, len[4], cellMin = 180.0;
                for (int k = 0; k < 4; ++k) {
                    len[k] = norm(n[k]);
                    area += 0.5 * len[k];
                }
                for (int k = 0; k < 4; ++k)
                    for (int l = k + 1; l < 4; ++l) {
                        const double c = std::clamp(-dot(n[k], n[l]) / (len[k] * len[l]), -1.0, 1.0);
                        const double ang = std::acos(c) * 180.0 / kPi;
                        cellMin = std::min(cellMin, ang);
                        Q.minAngle = std::min(Q.minAngle, ang);
                        Q.maxAngle = std::max(Q.maxAngle, ang);
                    }
                Q.rate(cellMin);
                const double inr = 3.0 * vol / area;
                const Vec o = {dot(u, u) * cross(v, w)[0] + dot(v, v) * cross(w, u)[0] + dot(w, w) * cross(u, v)[0],
                               dot(u, u) * cross(v, w)[1] + dot(v, v) * cross(w, u)[1] + dot(w, w) * cross(u, v)[1],
                               dot(u, u) * cross(v, w)[2] + dot(v, v) * cross(w, u)[2] + dot(w, w) * cross(u, v)[2]};
                const double R = norm(o) / (2.0 * six);
                const double aspect = R / (3.0 * inr);
                Q.maxAspect = std::max(Q.maxAspect, aspect);
                Q.sumAspect += aspect;
                ++Q.rated;
            } else {
                const Vec p0 = pt(id(3 * e)), p1 = pt(id(3 * e + 1)), p2 = pt(id(3 * e + 2));
                const int a = planeAxes[0], b = nPlane > 1 ? planeAxes[1] : (planeAxes[0] + 1) % 3;
                const double area = 0.5 * ((p1[std::size_t(a)] - p0[std::size_t(a)]) * (p2[std::size_t(b)] - p0[std::size_t(b)]) -
                                           (p1[std::size_t(b)] - p0[std::size_t(b)]) * (p2[std::size_t(a)] - p0[std::size_t(a)]));
                Q.volume += area;
                Q.minVol = std::min(Q.minVol, area);
                Q.maxVol = std::max(Q.maxVol, area);
                if (!(area > 0)) {
                    ++Q.inverted;
                    continue;
                }
                const double l0 = norm(sub(p2, p1)), l1 = norm(sub(p0, p2)), l2 = norm(sub(p1, p0));
                const double L[3] = {l0, l1, l2};
                double cellMin = 180.0;
                for (int k = 0; k < 3; ++k) {
                    const double x = L[(k + 1) % 3], y = L[(k + 2) % 3];
                    const double c = std::clamp((x * x + y * y - L[k] * L[k]) / (2 * x * y), -1.0, 1.0);
                    const double ang = std::acos(c) * 180.0 / kPi;
                    cellMin = std::min(cellMin, ang);
                    Q.minAngle = std::min(Q.minAngle, ang);
                    Q.maxAngle = std::max(Q.maxAngle, ang);
                }
                Q.rate(cellMin);
                const double R = l0 * l1 * l2 / (4 * area), inr = area / (0.5 * (l0 + l1 + l2));
                const double aspect = R / (2 * inr);
                Q.maxAspect = std::max(Q.maxAspect, aspect);
                Q.sumAspect += aspect;
                ++Q.rated;
            }
        }
    });
    Quality tot;
    for (const Quality& Q : q) {
        tot.volume += Q.volume;
        tot.minVol = std::min(tot.minVol, Q.minVol);
        tot.maxVol = std::max(tot.maxVol, Q.maxVol);
        tot.minAngle = std::min(tot.minAngle, Q.minAngle);
        tot.maxAngle = std::max(tot.maxAngle, Q.maxAngle);
        tot.maxAspect = std::max(tot.maxAspect, Q.maxAspect);
        tot.sumAspect += Q.sumAspect;
        tot.inverted += Q.inverted;
        tot.rated += Q.rated;
        for (int k = 0; k < 3; ++k) tot.below[k] += Q.below[k];
    }
    for (int k = 0; k < 3; ++k) r.cellsBelowDeg[std::size_t(k)] = tot.below[k];
    r.volume = tot.volume;
    r.inverted = tot.inverted;
    r.minCellVolume = nCells ? tot.minVol : 0.0;
    r.maxCellVolume = nCells ? tot.maxVol : 0.0;
    r.minDihedralDeg = tot.rated ? tot.minAngle : 0.0;
    r.maxDihedralDeg = tot.rated ? tot.maxAngle : 0.0;
    r.maxAspect = tot.maxAspect;
    r.meanAspect = tot.rated ? tot.sumAspect / double(tot.rated) : 0.0;
    report(40.0);

    // Face matching on merged ids.
    std::int64_t maxRep = 0;
    for (std::int64_t v : rep) maxRep = std::max(maxRep, v);
    auto onBoundary = [&](const std::int64_t* v, int nv) {
        for (int c = 0; c < 3; ++c) {
            if (flatAxis[c]) continue;
            const double x0 = P[3 * v[0] + c];
            bool same = true;
            for (int k = 1; k < nv; ++k) same &= double(P[3 * v[k] + c]) == x0;
            if (same && (x0 == r.domainLo[std::size_t(c)] || x0 == r.domainHi[std::size_t(c)])) return true;
        }
        return false;
    };
    auto match = [&](auto tag) {
        constexpr int Words = decltype(tag)::value;
        const int fpc = npc;  // faces per cell
        std::vector<FaceKey<Words>> keys(static_cast<std::size_t>(nCells * fpc));
        parallelFor(0, nCells, [&](std::int64_t e) {
            std::int64_t v[4];
            for (int k = 0; k < npc; ++k) v[k] = rep[std::size_t(id(npc * e + k))];
            if (r.dimension == 3) {
                keys[std::size_t(4 * e)] = packFace<Words, 3>({v[1], v[2], v[3]});
                keys[std::size_t(4 * e + 1)] = packFace<Words, 3>({v[0], v[3], v[2]});
                keys[std::size_t(4 * e + 2)] = packFace<Words, 3>({v[0], v[1], v[3]});
                keys[std::size_t(4 * e + 3)] = packFace<Words, 3>({v[0], v[2], v[1]});
            } else {
                keys[std::size_t(3 * e)] = packFace<Words, 2>({v[0], v[1]});
                keys[std::size_t(3 * e + 1)] = packFace<Words, 2>({v[1], v[2]});
                keys[std::size_t(3 * e + 2)] = packFace<Words, 2>({v[2], v[0]});
            }
        }, 4096);
        tbb::parallel_sort(keys.begin(), keys.end());
        report(80.0);
        // A run of equal faces: decode one occurrence's ids for the boundary test.
        auto idsOf = [&](std::int64_t k, std::int64_t* v) {
            const FaceKey<Words>& f = keys[std::size_t(k)];
            const int nv = r.dimension;
            if constexpr (Words == 1) {
                const int bits = 63 / nv;
                std::uint64_t x = f.w[0] >> 1;
                for (int i = nv - 1; i >= 0; --i) {
                    v[i] = std::int64_t(x & ((std::uint64_t(1) << bits) - 1));
                    x >>= bits;
                }
            } else {
                v[0] = std::int64_t(f.w[0]);
                std::uint64_t x = f.w[std::size_t(Words - 1)] >> 1;
                for (int i = nv - 1; i >= 1; --i) {
                    v[i] = std::int64_t(x & ((std::uint64_t(1) << 31) - 1));
                    x >>= 31;
                }
            }
        };
        const std::int64_t total = std::int64_t(keys.size());
        for (std::int64_t k = 0; k < total;) {
            std::int64_t e = k + 1;
            while (e < total && keys[std::size_t(e)].sameFace(keys[std::size_t(k)])) ++e;
            ++r.faces;
            const std::int64_t uses = e - k;
            if (uses == 1) {
                std::int64_t v[3];
                idsOf(k, v);
                if (onBoundary(v, r.dimension)) ++r.boundaryFaces;
                else ++r.unmatchedInteriorFaces;
            } else if (uses == 2) {
                if (keys[std::size_t(k)].parity() == keys[std::size_t(k + 1)].parity()) ++r.foldedFaces;
            } else {
                ++r.overusedFaces;
            }
            k = e;
        }
    };
    const int bitsPerId = 63 / r.dimension;
    if (maxRep < (std::int64_t(1) << bitsPerId)) match(std::integral_constant<int, 1>{});
    else if (maxRep < (std::int64_t(1) << 31)) match(std::integral_constant<int, 2>{});
    else throw InputError("mesh check: more than 2^31 points are not supported");
    report(100.0);

    r.conforming = conformingVerdict(r, options.volumeTolerance, nullptr);
    return r;
}

bool isConforming(const MeshCheck& figures, std::string* why, double volumeTolerance) {
    return conformingVerdict(figures, volumeTolerance, why);
}

bool isConforming(const CellMesh& mesh, std::string* why, const MeshCheckOptions& options) {
    const MeshCheck r = checkMesh(mesh, options);
    return conformingVerdict(r, options.volumeTolerance, why);
}

}  // namespace wavamr
