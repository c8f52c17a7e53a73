#include "polygon.h"

#include <cmath>

#include "wavamr/error.h"

namespace wavamr::tetra_detail {

void fanTriangulation(const RectPolygon& poly, int apex, std::vector<std::array<int, 3>>& out) {
    const int n = poly.size();
    for (int s = 1; s + 1 < n; ++s) out.push_back({apex, (apex + s) % n, (apex + s + 1) % n});
}

namespace {

struct Splitter {
    const RectPolygon& poly;
    std::vector<std::array<int, 3>>& out;
    std::vector<std::uint8_t> suffixAnd;

    // Triangulates the chain i..j (polygon order), closed by the chord (j, i).
    void solve(int i, int j) {
        if (j - i < 2) return;
        // suffix AND of side bits over k..j, for the "chain k..j is collinear" test
        suffixAnd.assign(std::size_t(j - i + 1), 0);
        std::uint8_t acc = 0xff;
        for (int k = j; k >= i; --k) {
            acc &= poly.sides[std::size_t(k)];
            suffixAnd[std::size_t(k - i)] = acc;
        }
        const auto& q = poly.q;
        int best = -1;
        double bestAngle = -1.0;
        std::uint8_t prefix = poly.sides[std::size_t(i)];
        for (int k = i + 1; k < j; ++k) {
            prefix &= poly.sides[std::size_t(k)];
            // Three boundary points of a rectangle are collinear only on one side.
            const std::uint8_t tri = poly.sides[std::size_t(i)] & poly.sides[std::size_t(k)] & poly.sides[std::size_t(j)];
            if (tri) continue;
            if (k - i >= 2 && prefix) continue;                     // chain i..k would be flat
            if (j - k >= 2 && suffixAnd[std::size_t(k - i)]) continue;  // chain k..j would be flat
            const double ax = double(q[std::size_t(i)][0] - q[std::size_t(k)][0]), ay = double(q[std::size_t(i)][1] - q[std::size_t(k)][1]);
            const double bx = double(q[std::size_t(j)][0] - q[std::size_t(k)][0]), by = double(q[std::size_t(j)][1] - q[std::size_t(k)][1]);
            const double angle = std::atan2(std::abs(ax * by - ay * bx), ax * bx + ay * by);
            if (angle > bestAngle) {
                bestAngle = angle;
                best = k;
            }
        }
        if (best < 0) throw RuntimeError("conforming split: no valid triangle for a face polygon (internal error)");
        out.push_back({i, best, j});
        solve(i, best);
        solve(best, j);
    }
};

}  // namespace

void splitTriangulation(const RectPolygon& poly, std::vector<std::array<int, 3>>& out) {
    Splitter s{poly, out, {}};
    s.solve(0, poly.size() - 1);
}

}  // namespace wavamr::tetra_detail
