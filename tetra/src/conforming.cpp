#include "wavamr/tetra/conforming.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>

#include "polygon.h"
#include "tree_query.h"
#include "wavamr/error.h"
#include "wavamr/wavelet/evaluate.h"

namespace wavamr {

using tetra_detail::RectPolygon;
using tetra_detail::TreeQuery;

namespace {

constexpr std::int64_t kLeavesPerChunk = 2048;

/// A cropped leaf: lower corner, cropped upper corner, uncropped upper corner.
struct Leaf {
    int level = 0;
    std::array<int, 3> lo{}, hi{}, hiU{};
    bool clipped(int a) const { return hi[a] < hiU[a]; }
};

/// A vertex of a face triangle: node id and fine coordinates.
struct Vtx {
    std::int64_t id;
    std::array<int, 3> p;
};
using Tri = std::array<Vtx, 3>;

/// A face piece: rectangle in the face's axes (a < b), before and after cropping.
struct Piece {
    int level;
    int a0, a1, a1U, b0, b1, b1U;
};

/// A growable array of trivially copyable values that does not zero what it
/// grows into (the chunk outputs are written once, then copied out).
template <class T>
class PodBuffer {
public:
    PodBuffer() = default;
    PodBuffer(const PodBuffer&) = delete;
    PodBuffer& operator=(const PodBuffer&) = delete;
    ~PodBuffer() { std::free(data_); }
    void release() {
        std::free(data_);
        data_ = nullptr;
        size_ = cap_ = 0;
    }
    std::size_t size() const { return size_; }
    const T* begin() const { return data_; }
    const T* end() const { return data_ + size_; }
    /// Grows by @p n and returns the first new element.
    T* grow(std::size_t n) {
        if (size_ + n > cap_) {
            const std::size_t cap = std::max(size_ + n, cap_ * 2 + 64);
            T* p = static_cast<T*>(std::realloc(data_, cap * sizeof(T)));
            if (!p) throw std::bad_alloc();
            data_ = p;
            cap_ = cap;
        }
        T* at = data_ + size_;
        size_ += n;
        return at;
    }

private:
    T* data_ = nullptr;
    std::size_t size_ = 0, cap_ = 0;
};

/// Output of one chunk of leaves.
struct ChunkOut {
    /// Per leaf: 0 meshed into the buffers below, 1 + parity for a plain leaf
    /// (its five-split is written straight into the mesh in the second pass).
    std::vector<std::uint8_t> kind;
    std::vector<std::uint32_t> buffered;  ///< cells of each buffered leaf, in order
    std::int64_t cells = 0;               ///< all cells of the chunk
    PodBuffer<std::int32_t> conn;         ///< ids of buffered leaves' cells; a centre is -(1 + index in this chunk)
    std::vector<std::uint8_t> cellLevel;
    std::vector<std::array<int, 3>> centre2;  ///< doubled fine coordinates of the added points
    std::vector<std::uint8_t> centreLevel;
    ConformingStats stats;
};

/// det(b-a, c-a, d-a) on doubled integer coordinates.
std::int64_t orient3(const std::array<std::int64_t, 3>& a, const std::array<std::int64_t, 3>& b,
                     const std::array<std::int64_t, 3>& c, const std::array<std::int64_t, 3>& d) {
    const std::int64_t b0 = b[0] - a[0], b1 = b[1] - a[1], b2 = b[2] - a[2];
    const std::int64_t c0 = c[0] - a[0], c1 = c[1] - a[1], c2 = c[2] - a[2];
    const std::int64_t d0 = d[0] - a[0], d1 = d[1] - a[1], d2 = d[2] - a[2];
    return b0 * (c1 * d2 - c2 * d1) - b1 * (c0 * d2 - c2 * d0) + b2 * (c0 * d1 - c1 * d0);
}

// Five-split corner sets: parity 0 keeps {0,3,5,6} as the central tetrahedron.
constexpr int kFive[2][5][4] = {
    {{0, 3, 5, 6}, {1, 0, 3, 5}, {2, 0, 3, 6}, {4, 0, 5, 6}, {7, 3, 5, 6}},
    {{1, 2, 4, 7}, {0, 1, 2, 4}, {3, 1, 2, 7}, {5, 1, 4, 7}, {6, 2, 4, 7}},
};
/// Whether each listed tetrahedron is negatively oriented on the unit cube
/// (then on every box with positive extents).
const std::array<std::array<bool, 5>, 2> kFiveFlip = [] {
    std::array<std::array<bool, 5>, 2> f{};
    for (int par = 0; par < 2; ++par)
        for (int k = 0; k < 5; ++k) {
            std::array<std::int64_t, 3> p[4];
            for (int v = 0; v < 4; ++v)
                for (int a = 0; a < 3; ++a) p[v][std::size_t(a)] = (kFive[par][k][v] >> a) & 1;
            f[std::size_t(par)][std::size_t(k)] = orient3(p[0], p[1], p[2], p[3]) < 0;
        }
    return f;
}();

/// Writes the five tetrahedra of a box with corner ids @p id (bit 0 = x, ...).
template <class Id>
void writeFive(const std::int64_t id[8], int parity, Id* c) {
    for (int k = 0; k < 5; ++k) {
        const int* t = kFive[parity][k];
        const bool flip = kFiveFlip[std::size_t(parity)][std::size_t(k)];
        c[4 * k] = Id(id[t[0]]);
        c[4 * k + 1] = Id(id[t[1]]);
        c[4 * k + 2] = Id(id[flip ? t[3] : t[2]]);
        c[4 * k + 3] = Id(id[flip ? t[2] : t[3]]);
    }
}

/// Parity of a leaf's lower corner in units of its level's cell extents.
int leafParity(const std::array<int, 3>& lo, const int ext[3]) { return (lo[0] / ext[0] + lo[1] / ext[1] + lo[2] / ext[2]) & 1; }

/// Meshes leaves one at a time; holds reusable buffers (one per chunk).
class LeafMesher {
public:
    LeafMesher(const TreeQuery& q, int dim, const int used[3]) : q_(q), dim_(dim) {
        for (int k = 0; k < 3; ++k) used_[k] = used[k];
    }

    /// Meshes @p leaf; returns 0 when its cells went to @p out's buffers, or
    /// 1 + parity for a plain leaf whose five-split is left to the caller.
    int mesh(const Leaf& leaf, ChunkOut& out) {
        if (dim_ == 3) return mesh3(leaf, out);
        mesh2(leaf, out);
        return 0;
    }

private:
    // ---- pieces of one face -------------------------------------------------
    // Descends the cells across the face (normal c, side 0: lower, 1: upper)
    // while they are split, collecting the faces of the first unsplit ones.
    void facePieces(const Leaf& L, int c, int side, int a, int b) {
        pieces_.clear();
        std::array<int, 3> m = L.lo;
        m[c] = side ? L.lo[c] + q_.ext(c, L.level) : L.lo[c] - q_.ext(c, L.level);
        descend(L, c, side, a, b, L.level, m);
    }

    void descend(const Leaf& L, int c, int side, int a, int b, int j, const std::array<int, 3>& m) {
        if (q_.isSplit(j, m)) {
            const GridHierarchy& g = q_.grid();
            const int ec = g.refines(c, j + 1) ? q_.ext(c, j + 1) : q_.ext(c, j);
            const int ea = q_.ext(a, j + 1), eb = q_.ext(b, j + 1);
            const int na = g.refines(a, j + 1) ? 2 : 1, nb = g.refines(b, j + 1) ? 2 : 1;
            std::array<int, 3> ch = m;
            // The child touching the face: the lower one above the face, the upper one below it.
            ch[c] = side ? m[c] : m[c] + q_.ext(c, j) - ec;
            for (int ib = 0; ib < nb; ++ib)
                for (int ia = 0; ia < na; ++ia) {
                    ch[a] = m[a] + ia * ea;
                    ch[b] = m[b] + ib * eb;
                    descend(L, c, side, a, b, j + 1, ch);
                }
            return;
        }
        Piece p;
        p.level = j;
        p.a0 = m[a];
        p.a1U = m[a] + q_.ext(a, j);
        p.b0 = m[b];
        p.b1U = m[b] + q_.ext(b, j);
        if (p.a0 >= L.hi[a] || p.b0 >= L.hi[b]) return;  // past the clip plane
        p.a1 = std::min(p.a1U, L.hi[a]);
        p.b1 = std::min(p.b1U, L.hi[b]);
        pieces_.push_back(p);
    }

    // ---- one piece's boundary polygon and triangulation ----------------------
    // Nodes on the piece's four sides, as a counter-clockwise polygon in (a, b).
    // Returns true if some side carries a node besides the corners.
    // Nodes strictly inside a side (p + u e_ax, u in (u0, u1U) clipped): from
    // the leaf's edge cache when the side is a whole edge of the leaf (each
    // edge is shared by two faces), else searched.
    void sideNodes(const std::array<int, 3>& p, int ax, int u0, int u1U, bool scan) {
        tmp_.clear();
        if (leaf_ && u0 == leaf_->lo[ax] && u1U == leaf_->hiU[ax]) {
            const int o1 = (ax + 1) % 3, o2 = (ax + 2) % 3;
            const bool h1 = p[o1] == leaf_->hi[o1], h2 = p[o2] == leaf_->hi[o2];
            if ((h1 || p[o1] == leaf_->lo[o1]) && (h2 || p[o2] == leaf_->lo[o2])) {
                const int e = ax * 4 + int(h1) + 2 * int(h2);
                if (!edgeDone_[e]) {
                    edgeNodes_[e].clear();
                    q_.segmentNodes(p, ax, u0, u1U, scan, edgeNodes_[e]);
                    edgeDone_[e] = true;
                }
                tmp_ = edgeNodes_[e];
                return;
            }
        }
        q_.segmentNodes(p, ax, u0, u1U, scan, tmp_);
    }

    bool piecePolygon(const Piece& P, int c, int a, int b, int w, bool clipFace) {
        RectPolygon& poly = poly_;
        poly.clear();
        pts_.clear();
        auto add = [&](int ua, int ub, std::uint8_t sides) {
            std::array<int, 3> p;
            p[c] = w;
            p[a] = ua;
            p[b] = ub;
            pts_.push_back(p);
            poly.q.push_back({ua, ub});
            poly.sides.push_back(sides);
        };
        std::array<int, 3> p;
        p[c] = w;
        bool loaded = false;
        // bottom: b = b0, a ascending
        poly.corner[0] = 0;
        add(P.a0, P.b0, 1 | 8);
        p[a] = P.a0;
        p[b] = P.b0;
        sideNodes(p, a, P.a0, P.a1U, clipFace);
        bareSide_[0] = tmp_.empty();
        for (int u : tmp_) add(u, P.b0, 1);
        // right: a = a1, b ascending
        poly.corner[1] = poly.size();
        add(P.a1, P.b0, 1 | 2);
        p[a] = P.a1;
        p[b] = P.b0;
        sideNodes(p, b, P.b0, P.b1U, clipFace || P.a1 < P.a1U);
        bareSide_[1] = tmp_.empty();
        for (int u : tmp_) add(P.a1, u, 2);
        // top: b = b1, a descending
        poly.corner[2] = poly.size();
        add(P.a1, P.b1, 2 | 4);
        p[a] = P.a0;
        p[b] = P.b1;
        sideNodes(p, a, P.a0, P.a1U, clipFace || P.b1 < P.b1U);
        bareSide_[2] = tmp_.empty();
        for (auto it = tmp_.rbegin(); it != tmp_.rend(); ++it) add(*it, P.b1, 4);
        // left: a = a0, b descending
        poly.corner[3] = poly.size();
        add(P.a0, P.b1, 4 | 8);
        p[a] = P.a0;
        p[b] = P.b0;
        sideNodes(p, b, P.b0, P.b1U, clipFace);
        bareSide_[3] = tmp_.empty();
        for (auto it = tmp_.rbegin(); it != tmp_.rend(); ++it) add(P.a0, *it, 8);
        for (int s = 0; s < 4; ++s) loaded |= !bareSide_[s];
        return loaded;
    }

    // The piece rule (conforming.h): fan from the first corner, even ones
    // first, whose two sides are bare; else the split triangulation.
    void triangulatePiece(const Piece& P, int c, int a, int b, int wU) {
        const int ea = q_.ext(a, P.level), eb = q_.ext(b, P.level), ec = q_.ext(c, P.level);
        const int parity00 = (P.a0 / ea + P.b0 / eb + wU / ec) & 1;
        // corners 0:(a0,b0) 1:(a1,b0) 2:(a1,b1) 3:(a0,b1); sides 0 bottom 1 right 2 top 3 left
        static constexpr int kSideA[4] = {0, 0, 1, 2}, kSideB[4] = {3, 1, 2, 3};
        const int order[2][4] = {{0, 2, 1, 3}, {1, 3, 0, 2}};
        ptri_.clear();
        int apex = -1;
        for (int k : order[parity00]) {
            if (bareSide_[kSideA[k]] && bareSide_[kSideB[k]]) {
                apex = k;
                break;
            }
        }
        if (apex >= 0) tetra_detail::fanTriangulation(poly_, poly_.corner[std::size_t(apex)], ptri_);
        else tetra_detail::splitTriangulation(poly_, ptri_);
    }

    /// Node id of a point of the current leaf's boundary: its corner ids are known.
    std::int64_t pointId(const std::array<int, 3>& p) const {
        if (leaf_) {
            int v = 0;
            bool corner = true;
            for (int a = 0; a < 3 && corner; ++a) {
                if (p[a] == leaf_->hi[a]) v |= 1 << a;
                else if (p[a] != leaf_->lo[a]) corner = false;
            }
            if (corner) return cornerId_[v];
        }
        return q_.nodeId(p);
    }

    void emitPieceTriangles(std::vector<Tri>& faceTris) {
        ids_.resize(pts_.size());
        for (std::size_t k = 0; k < pts_.size(); ++k) ids_[k] = pointId(pts_[k]);
        for (const auto& t : ptri_) {
            Tri tri;
            for (int v = 0; v < 3; ++v) tri[std::size_t(v)] = {ids_[std::size_t(t[std::size_t(v)])], pts_[std::size_t(t[std::size_t(v)])]};
            faceTris.push_back(tri);
        }
    }

    // ---- 3-D ----------------------------------------------------------------
    int mesh3(const Leaf& L, ChunkOut& out) {
        const bool anyClip = L.clipped(0) || L.clipped(1) || L.clipped(2);
        if (!anyClip && plainLeaf(L)) {
            // No hanging node: the five-split of the leaf's parity.
            const int ext[3] = {q_.ext(0, L.level), q_.ext(1, L.level), q_.ext(2, L.level)};
            ++out.stats.fiveSplit;
            return 1 + leafParity(L.lo, ext);
        }
        // Corner ids (bit 0: x upper, bit 1: y, bit 2: z), cropped box.
        std::array<int, 3> cp[8];
        for (int v = 0; v < 8; ++v) {
            for (int a = 0; a < 3; ++a) cp[v][a] = (v >> a) & 1 ? L.hi[a] : L.lo[a];
            cornerId_[v] = q_.nodeId(cp[v]);
        }
        leaf_ = &L;
        for (bool& d : edgeDone_) d = false;
        ++out.stats.hangingLeaves;
        // Triangulate the six faces.
        int nTri = 0;
        for (int c = 0; c < 3; ++c) {
            const int a = c == 0 ? 1 : 0, b = c == 2 ? 1 : 2;
            for (int side = 0; side < 2; ++side) {
                const int f = 2 * c + side;
                faceTris_[f].clear();
                facePieces(L, c, side, a, b);
                single_[f] = pieces_.size() == 1;
                const int w = side ? L.hi[c] : L.lo[c];
                const int wU = side ? L.hiU[c] : L.lo[c];
                const bool clipFace = side && L.clipped(c);
                for (const Piece& P : pieces_) {
                    piecePolygon(P, c, a, b, w, clipFace);
                    triangulatePiece(P, c, a, b, wU);
                    emitPieceTriangles(faceTris_[f]);
                }
                nTri += int(faceTris_[f].size());
            }
        }
        // A plain leaf whose diagonals form a five-split (clipped leaves, and
        // leaves whose neighbours are finer only along the face normal).
        for (int parity = 0; parity < 2; ++parity)
            if (matchesFive(parity)) {
                emitFive(L, parity, out);
                ++out.stats.fiveSplit;
                --out.stats.hangingLeaves;
                return 0;
            }
        // Cone from a corner: among the valid ones, the one whose worst
        // tetrahedron is best (then the fewest tetrahedra, then the first).
        int valid[8], nValid = 0, count[8];
        for (int v = 0; v < 8; ++v) {
            int near = 0;
            bool ok = true;
            for (int c = 0; c < 3 && ok; ++c) {
                const int f = 2 * c + ((v >> c) & 1);
                if (!single_[f]) ok = false;
                for (const Tri& t : faceTris_[f])
                    if (t[0].id != cornerId_[v] && t[1].id != cornerId_[v] && t[2].id != cornerId_[v]) {
                        ok = false;
                        break;
                    }
                near += int(faceTris_[f].size());
            }
            if (!ok) continue;
            count[nValid] = nTri - near;
            valid[nValid++] = v;
        }
        int bestV = nValid ? valid[0] : -1;
        if (nValid > 1) {
            double bestQuality = -1.0;
            int bestCount = 0;
            for (int k = 0; k < nValid; ++k) {
                const int v = valid[k];
                double worst = std::numeric_limits<double>::infinity();
                for (int c = 0; c < 3; ++c) {
                    const int f = 2 * c + (1 - ((v >> c) & 1));
                    for (const Tri& t : faceTris_[f]) worst = std::min(worst, tetQuality(cp[v], t));
                }
                if (worst > bestQuality || (worst == bestQuality && count[k] < bestCount)) {
                    bestQuality = worst;
                    bestCount = count[k];
                    bestV = v;
                }
            }
        }
        if (bestV >= 0) {
            const std::array<std::int64_t, 3> apex2 = {2 * std::int64_t(cp[bestV][0]), 2 * std::int64_t(cp[bestV][1]),
                                                       2 * std::int64_t(cp[bestV][2])};
            for (int c = 0; c < 3; ++c) {
                const int f = 2 * c + (1 - ((bestV >> c) & 1));
                for (const Tri& t : faceTris_[f]) emitTet(cornerId_[bestV], apex2, t, L.level, out);
            }
            ++out.stats.cornerCone;
            return 0;
        }
        // Cone from an added centre point.
        const std::int64_t centre = -1 - std::int64_t(out.centre2.size());
        const std::array<int, 3> c2 = {L.lo[0] + L.hi[0], L.lo[1] + L.hi[1], L.lo[2] + L.hi[2]};
        out.centre2.push_back(c2);
        out.centreLevel.push_back(std::uint8_t(std::min(L.level + 1, 255)));
        const std::array<std::int64_t, 3> apex2 = {c2[0], c2[1], c2[2]};
        for (int f = 0; f < 6; ++f)
            for (const Tri& t : faceTris_[f]) emitTet(centre, apex2, t, L.level, out);
        ++out.stats.centreCone;
        ++out.stats.extraPoints;
        return 0;
    }

    // Fast test for a leaf with no node on its boundary but its corners
    // (unclipped leaves). Finest leaves have none. Below the finest level,
    // when every axis refines at the next level, a node on the boundary
    // shows at one of the 12 edge midpoints (segment argument, tree_query.h)
    // or 6 face centres (a face centre is a node iff the cell across is
    // split): 18 bit probes. Other leaves take the general path.
    bool plainLeaf(const Leaf& L) const {
        if (L.level == q_.grid().maxLevel()) return true;
        if (!q_.refinesAll(L.level + 1)) return false;
        const std::array<int, 3> nd = q_.nodes().dims();
        const std::int64_t h[3] = {(L.hi[0] - L.lo[0]) / 2, std::int64_t(nd[0]) * ((L.hi[1] - L.lo[1]) / 2),
                                   std::int64_t(nd[0]) * nd[1] * ((L.hi[2] - L.lo[2]) / 2)};
        const std::int64_t base = std::int64_t(q_.nodes().key(L.lo[0], L.lo[1], L.lo[2]));
        // (i, j, k) in {0,1,2}^3 with one or two coordinates equal to 1
        for (int k = 0; k < 3; ++k)
            for (int j = 0; j < 3; ++j)
                for (int i = 0; i < 3; ++i) {
                    const int ones = (i == 1) + (j == 1) + (k == 1);
                    if (ones == 0 || ones == 3) continue;
                    if (q_.isNodeKey(std::uint64_t(base + i * h[0] + j * h[1] + k * h[2]))) return false;
                }
        return true;
    }


    bool matchesFive(int parity) const {
        const int central[2][4] = {{0, 3, 5, 6}, {1, 2, 4, 7}};
        auto inSet = [&](std::int64_t id) {
            for (int v : central[parity])
                if (cornerId_[v] == id) return true;
            return false;
        };
        for (int f = 0; f < 6; ++f) {
            if (!single_[f] || faceTris_[f].size() != 2) return false;
            // the diagonal: the two vertices the triangles share
            int shared = 0;
            for (const Vtx& x : faceTris_[f][0])
                for (const Vtx& y : faceTris_[f][1])
                    if (x.id == y.id) {
                        if (!inSet(x.id)) return false;
                        ++shared;
                    }
            if (shared != 2) return false;
        }
        return true;
    }

    void emitFive(const Leaf& L, int parity, ChunkOut& out) {
        writeFive(cornerId_, parity, out.conn.grow(20));
        out.cellLevel.insert(out.cellLevel.end(), 5, std::uint8_t(L.level));
    }

    /// Shape of the tetrahedron (apex, t): |volume| / (sum of squared edge
    /// lengths)^(3/2), scaled to 1 for the regular tetrahedron; 0 when flat.
    static double tetQuality(const std::array<int, 3>& apex, const Tri& t) {
        double p[4][3];
        for (int a = 0; a < 3; ++a) {
            p[0][a] = apex[std::size_t(a)];
            for (int k = 0; k < 3; ++k) p[k + 1][a] = t[std::size_t(k)].p[std::size_t(a)];
        }
        double e2 = 0;
        for (int i = 0; i < 4; ++i)
            for (int j = i + 1; j < 4; ++j)
                for (int a = 0; a < 3; ++a) e2 += (p[i][a] - p[j][a]) * (p[i][a] - p[j][a]);
        double d[3][3];
        for (int k = 0; k < 3; ++k)
            for (int a = 0; a < 3; ++a) d[k][a] = p[k + 1][a] - p[0][a];
        const double vol = std::abs(d[0][0] * (d[1][1] * d[2][2] - d[1][2] * d[2][1]) - d[0][1] * (d[1][0] * d[2][2] - d[1][2] * d[2][0]) +
                                    d[0][2] * (d[1][0] * d[2][1] - d[1][1] * d[2][0])) / 6.0;
        // regular tetrahedron of edge 1: volume 1/(6 sqrt 2), sum of squares 6
        static const double kScale = 6.0 * std::sqrt(2.0) * 6.0 * std::sqrt(6.0);
        return vol / (e2 * std::sqrt(e2)) * kScale;
    }

    static void emitTet(std::int64_t apex, const std::array<std::int64_t, 3>& apex2, const Tri& t, int level, ChunkOut& out) {
        std::array<std::int64_t, 3> p[3];
        for (int k = 0; k < 3; ++k)
            for (int a = 0; a < 3; ++a) p[k][a] = 2 * std::int64_t(t[std::size_t(k)].p[a]);
        const std::int64_t o = orient3(apex2, p[0], p[1], p[2]);
        if (o == 0) throw RuntimeError("conforming split: flat tetrahedron (internal error)");
        std::int32_t* c = out.conn.grow(4);
        c[0] = std::int32_t(apex);
        c[1] = std::int32_t(t[0].id);
        c[2] = std::int32_t(o > 0 ? t[1].id : t[2].id);
        c[3] = std::int32_t(o > 0 ? t[2].id : t[1].id);
        out.cellLevel.push_back(std::uint8_t(level));
    }

    // ---- 2-D ----------------------------------------------------------------
    // The leaf's polygon of corners and edge nodes, triangulated without
    // added points (edges are shared whole, so no rule needs agreeing on).
    void mesh2(const Leaf& L, ChunkOut& out) {
        leaf_ = nullptr;  // each edge is used once: no cache
        const int a = used_[0], b = used_[1];
        Piece P;
        P.level = L.level;
        P.a0 = L.lo[a];
        P.a1 = L.hi[a];
        P.a1U = L.hiU[a];
        P.b0 = L.lo[b];
        P.b1 = L.hi[b];
        P.b1U = L.hiU[b];
        const int c = 3 - a - b;
        const bool loaded = piecePolygon(P, c, a, b, 0, false);
        ptri_.clear();
        if (!loaded) {
            // two triangles (0,1,3), (0,3,2) in pixel numbering, as the six-tetra mode
            ptri_.push_back({poly_.corner[0], poly_.corner[1], poly_.corner[2]});
            ptri_.push_back({poly_.corner[0], poly_.corner[2], poly_.corner[3]});
        } else {
            ++out.stats.hangingLeaves;
            tetra_detail::splitTriangulation(poly_, ptri_);
        }
        ids_.resize(pts_.size());
        for (std::size_t k = 0; k < pts_.size(); ++k) ids_[k] = q_.nodeId(pts_[k]);
        for (const auto& t : ptri_) {
            std::int32_t* c = out.conn.grow(3);
            for (int k = 0; k < 3; ++k) c[k] = std::int32_t(ids_[std::size_t(t[std::size_t(k)])]);
            out.cellLevel.push_back(std::uint8_t(L.level));
        }
    }

    const TreeQuery& q_;
    int dim_;
    int used_[3] = {0, 1, 2};
    std::vector<Piece> pieces_;
    RectPolygon poly_;
    std::vector<std::array<int, 3>> pts_;
    std::vector<std::int64_t> ids_;
    std::vector<int> tmp_;
    std::vector<std::array<int, 3>> ptri_;
    bool bareSide_[4] = {true, true, true, true};
    std::int64_t cornerId_[8] = {};
    std::vector<Tri> faceTris_[6];
    const Leaf* leaf_ = nullptr;      ///< the 3-D leaf being meshed (edge cache and corner ids)
    std::vector<int> edgeNodes_[12];  ///< its edges' nodes: axis * 4 + (upper on axis+1) + 2 (upper on axis+2)
    bool edgeDone_[12] = {};
    bool single_[6] = {};
};



}  // namespace

CellMesh buildConformingMesh(const AmrTree& tree, const AmrNodes& nodes, std::vector<double> values,
                             const WaveletField& field, const ConformingOptions& options, ConformingStats* stats) {
    const GridHierarchy& g = tree.grid;
    if (std::int64_t(values.size()) != nodes.count())
        throw InputError("buildConformingMesh: " + std::to_string(values.size()) + " values for " + std::to_string(nodes.count()) + " nodes");
    auto report = [&](double pct) {
        reportProgress(options.progress, pct);
    };
    int used[3] = {0, 1, 2}, d = 0;
    for (int a = 0; a < 3; ++a)
        if (g.axis(a).size > 1) used[d++] = a;
    if (d <= 1) {
        // 1-D: a segment has no hanging node; the line mesh is conforming.
        MeshOptions mo;
        mo.cells = LeafCells::Box;
        mo.progress = options.progress;
        CellMesh m = buildCellMesh(tree, nodes, std::move(values), field, mo);
        if (stats) {
            *stats = {};
            stats->leaves = stats->cells = m.cellCount();
        }
        return m;
    }
    report(0.0);
    // Chunk outputs hold 32-bit ids (added points as negative ones).
    if (nodes.count() + tree.leafCount() >= std::int64_t(std::numeric_limits<std::int32_t>::max()))
        throw RuntimeError("buildConformingMesh: " + std::to_string(nodes.count()) + " nodes and " + std::to_string(tree.leafCount()) +
                           " leaves exceed the 2^31 points this split supports");
    const TreeQuery query(tree, nodes);
    const std::vector<std::int64_t> leaves = options.leaves.empty() ? croppedLeaves(tree) : options.leaves;
    const std::int64_t nLeaves = std::int64_t(leaves.size());
    const std::int64_t nChunks = (nLeaves + kLeavesPerChunk - 1) / kLeavesPerChunk;
    std::vector<ChunkOut> chunks(static_cast<std::size_t>(nChunks));
    parallelFor(0, nChunks, [&](std::int64_t ch) {
        LeafMesher mesher(query, d, used);
        ChunkOut& out = chunks[std::size_t(ch)];
        Leaf L;
        CellBox box;
        const std::int64_t first = ch * kLeavesPerChunk, last = std::min(nLeaves, first + kLeavesPerChunk);
        out.kind.reserve(std::size_t(last - first));
        for (std::int64_t i = first; i < last; ++i) {
            const std::int64_t t = leaves[std::size_t(i)];
            croppedLeafBox(tree, t, box);
            L.level = tree.leafLevel(t);
            L.lo = box.lo;
            L.hi = box.hi;
            for (int a = 0; a < 3; ++a) L.hiU[a] = box.lo[a] + cellExtent(g, a, L.level);
            const std::size_t before = out.cellLevel.size();
            const int kind = mesher.mesh(L, out);
            out.kind.push_back(std::uint8_t(kind));
            if (kind) {
                out.cells += 5;
            } else {
                out.buffered.push_back(std::uint32_t(out.cellLevel.size() - before));
                out.cells += std::int64_t(out.cellLevel.size() - before);
            }
            ++out.stats.leaves;
        }
    });
    report(70.0);

    // Assemble in chunk order: deterministic whatever the thread count.
    const int npc = d == 3 ? 4 : 3;
    std::vector<std::int64_t> cellStart(std::size_t(nChunks + 1), 0), centreStart(std::size_t(nChunks + 1), 0);
    ConformingStats total;
    for (std::int64_t ch = 0; ch < nChunks; ++ch) {
        const ChunkOut& o = chunks[std::size_t(ch)];
        cellStart[std::size_t(ch + 1)] = cellStart[std::size_t(ch)] + o.cells;
        centreStart[std::size_t(ch + 1)] = centreStart[std::size_t(ch)] + std::int64_t(o.centre2.size());
        total.leaves += o.stats.leaves;
        total.fiveSplit += o.stats.fiveSplit;
        total.cornerCone += o.stats.cornerCone;
        total.centreCone += o.stats.centreCone;
        total.extraPoints += o.stats.extraPoints;
        total.hangingLeaves += o.stats.hangingLeaves;
    }
    const std::int64_t nCells = cellStart.back(), nExtra = centreStart.back();
    total.cells = nCells;
    if (d == 2) total.fiveSplit = 0;
    const std::int64_t nPoints = nodes.count() + nExtra;

    CellMesh m;
    m.cellType = d == 3 ? CellType::Tetra : CellType::Triangle;
    m.nodesPerCell = npc;
    m.fieldName = field.name;
    const bool wide = needsWideIds(nPoints, nCells * npc);
    if (wide) m.conn64.resize(static_cast<std::size_t>(nCells * npc));
    else m.conn32.resize(static_cast<std::size_t>(nCells * npc));
    m.cellLevel.resize(static_cast<std::size_t>(nCells));
    std::vector<std::array<int, 3>> centre2(static_cast<std::size_t>(nExtra));
    std::vector<std::uint8_t> centreLevel(static_cast<std::size_t>(nExtra));
    parallelFor(0, nChunks, [&](std::int64_t ch) {
        ChunkOut& o = chunks[std::size_t(ch)];
        const std::int64_t base = nodes.count() + centreStart[std::size_t(ch)];
        std::int64_t cell = cellStart[std::size_t(ch)];  // next cell of the mesh
        std::size_t fromBuf = 0, bufLeaf = 0;            // next buffered cell, next buffered leaf
        const std::int32_t* conn = o.conn.begin();
        CellBox box;
        for (std::size_t k = 0; k < o.kind.size(); ++k) {
            if (o.kind[k]) {
                // plain leaf: its five-split, written in place
                const std::int64_t t = leaves[std::size_t(ch * kLeavesPerChunk + std::int64_t(k))];
                croppedLeafBox(tree, t, box);
                const int level = tree.leafLevel(t);
                std::int64_t id[8];
                for (int v = 0; v < 8; ++v) {
                    std::array<int, 3> c;
                    for (int a = 0; a < 3; ++a) c[std::size_t(a)] = (v >> a) & 1 ? box.hi[std::size_t(a)] : box.lo[std::size_t(a)];
                    id[v] = query.nodeId(c);
                }
                if (wide) writeFive(id, o.kind[k] - 1, m.conn64.data() + 4 * cell);
                else writeFive(id, o.kind[k] - 1, m.conn32.data() + 4 * cell);
                std::fill(m.cellLevel.begin() + cell, m.cellLevel.begin() + cell + 5, std::uint8_t(level));
                cell += 5;
                continue;
            }
            const std::uint32_t n = o.buffered[bufLeaf++];
            for (std::size_t e = 0; e < std::size_t(n) * std::size_t(npc); ++e) {
                const std::int32_t id = conn[fromBuf * std::size_t(npc) + e];
                const std::int64_t v = id >= 0 ? id : base + (-1 - id);
                if (wide) m.conn64[std::size_t(cell * npc) + e] = v;
                else m.conn32[std::size_t(cell * npc) + e] = std::int32_t(v);
            }
            std::copy(o.cellLevel.begin() + std::ptrdiff_t(fromBuf), o.cellLevel.begin() + std::ptrdiff_t(fromBuf + n), m.cellLevel.begin() + cell);
            fromBuf += n;
            cell += n;
        }
        std::copy(o.centre2.begin(), o.centre2.end(), centre2.begin() + centreStart[std::size_t(ch)]);
        std::copy(o.centreLevel.begin(), o.centreLevel.end(), centreLevel.begin() + centreStart[std::size_t(ch)]);
        o.conn.release();  // free as we go
        o.cellLevel = {};
        o.centre2 = {};
    });
    chunks.clear();
    report(80.0);

    // Points and values: the nodes', then the added centres'.
    m.values = std::move(values);
    m.values.resize(static_cast<std::size_t>(nPoints));
    m.nodeLevel = nodeLevels(nodes, g);
    m.nodeLevel.insert(m.nodeLevel.end(), centreLevel.begin(), centreLevel.end());
    m.points.resize(static_cast<std::size_t>(3 * nPoints));
    parallelFor(0, nodes.count(), [&](std::int64_t n) {
        const std::array<int, 3> c = nodes.coord(n);
        for (int a = 0; a < 3; ++a) m.points[std::size_t(3 * n + a)] = float(field.origin[a] + field.spacing[a] * double(c[a]));
    }, 4096);
    if (nExtra > 0) {
        const FieldEvaluator eval(field);
        parallelFor(0, nExtra, [&](std::int64_t e) {
            const std::array<int, 3>& c2 = centre2[std::size_t(e)];
            const double x[3] = {0.5 * c2[0], 0.5 * c2[1], 0.5 * c2[2]};
            const std::int64_t n = nodes.count() + e;
            for (int a = 0; a < 3; ++a) m.points[std::size_t(3 * n + a)] = float(field.origin[a] + field.spacing[a] * x[a]);
            m.values[std::size_t(n)] = eval.at(x[0], x[1], x[2]);
        }, 64);
    }
    report(100.0);
    if (stats) *stats = total;
    return m;
}

}  // namespace wavamr
