#include "wavamr/amr/cluster.h"

#include <algorithm>
#include <cstdlib>

namespace wavamr {
namespace {

using Point = std::array<int, 3>;

IndexBox boundingBox(const std::vector<Point>& pts) {
    IndexBox b;
    b.lo = pts.front();
    b.hi = pts.front();
    for (const Point& p : pts)
        for (std::size_t a = 0; a < 3; ++a) {
            b.lo[a] = std::min(b.lo[a], p[a]);
            b.hi[a] = std::max(b.hi[a], p[a]);
        }
    return b;
}

/// Where to cut box b along some axis: returns false if it should not be cut.
/// Prefers a hole in a signature (a plane with no tag), then the strongest
/// inflection of the signature's second difference, then the middle of the
/// longest axis.
bool chooseCut(const std::vector<Point>& pts, const IndexBox& b, const ClusterOptions& opt, int& axis, int& at) {
    std::array<std::vector<std::int64_t>, 3> sig;
    for (std::size_t a = 0; a < 3; ++a) sig[a].assign(std::size_t(b.hi[a] - b.lo[a] + 1), 0);
    for (const Point& p : pts)
        for (std::size_t a = 0; a < 3; ++a) ++sig[a][std::size_t(p[a] - b.lo[a])];
    auto splittable = [&](std::size_t a, int cut) {
        // cut: first index of the upper part; both parts keep minSize cells
        const int lower = cut - b.lo[a], upper = b.hi[a] - cut + 1;
        return lower >= opt.minSize && upper >= opt.minSize;
    };
    // 1. Holes, the one nearest the middle first.
    int bestDist = 1 << 30;
    bool found = false;
    for (std::size_t a = 0; a < 3; ++a) {
        const int n = int(sig[a].size());
        for (int i = 1; i < n - 1; ++i) {
            if (sig[a][std::size_t(i)] != 0) continue;
            const int cut = b.lo[a] + i;  // the hole goes with the upper part; its bounding box drops it
            const int dist = std::abs(2 * i - n);
            if (dist < bestDist && (splittable(a, cut) || opt.minSize <= 1)) {
                bestDist = dist;
                axis = int(a);
                at = cut;
                found = true;
            }
        }
    }
    if (found) return true;
    // 2. Inflection: largest sign change of the second difference (Laplacian).
    std::int64_t bestJump = 0;
    for (std::size_t a = 0; a < 3; ++a) {
        const int n = int(sig[a].size());
        for (int i = 1; i + 2 < n; ++i) {
            const std::int64_t d1 = sig[a][std::size_t(i - 1)] - 2 * sig[a][std::size_t(i)] + sig[a][std::size_t(i + 1)];
            const std::int64_t d2 = sig[a][std::size_t(i)] - 2 * sig[a][std::size_t(i + 1)] + sig[a][std::size_t(i + 2)];
            if ((d1 < 0) == (d2 < 0)) continue;
            const std::int64_t jump = std::abs(d1 - d2);
            const int cut = b.lo[a] + i + 1;
            if ((jump > bestJump || (jump == bestJump && found && std::abs(2 * (i + 1) - n) < bestDist)) && splittable(a, cut)) {
                bestJump = jump;
                bestDist = std::abs(2 * (i + 1) - n);
                axis = int(a);
                at = cut;
                found = true;
            }
        }
    }
    if (found) return true;
    // 3. Bisect the longest axis.
    std::size_t longest = 0;
    for (std::size_t a = 1; a < 3; ++a)
        if (b.hi[a] - b.lo[a] > b.hi[longest] - b.lo[longest]) longest = a;
    const int cut = (b.lo[longest] + b.hi[longest] + 1) / 2;
    if (!splittable(longest, cut)) return false;
    axis = int(longest);
    at = cut;
    return true;
}

void clusterRecursive(std::vector<Point>& pts, const ClusterOptions& opt, std::vector<IndexBox>& out) {
    if (pts.empty()) return;
    const IndexBox b = boundingBox(pts);
    const double eff = double(pts.size()) / double(b.cells());
    bool tooBig = false;
    if (opt.maxSize > 0)
        for (std::size_t a = 0; a < 3; ++a) tooBig |= b.hi[a] - b.lo[a] + 1 > opt.maxSize;
    int axis = 0, at = 0;
    if ((eff >= opt.efficiency && !tooBig) || !chooseCut(pts, b, opt, axis, at)) {
        if (tooBig) {  // cut the box itself into pieces of at most maxSize
            std::size_t a = 0;
            for (std::size_t k = 1; k < 3; ++k)
                if (b.hi[k] - b.lo[k] > b.hi[a] - b.lo[a]) a = k;
            axis = int(a);
            at = b.lo[a] + opt.maxSize;
        } else {
            out.push_back(b);
            return;
        }
    }
    std::vector<Point> lower, upper;
    for (const Point& p : pts) (p[std::size_t(axis)] < at ? lower : upper).push_back(p);
    pts.clear();
    pts.shrink_to_fit();
    clusterRecursive(lower, opt, out);
    clusterRecursive(upper, opt, out);
}

}  // namespace

std::vector<IndexBox> clusterBoxes(std::vector<std::array<int, 3>> tags, const ClusterOptions& options) {
    std::sort(tags.begin(), tags.end(), [](const Point& a, const Point& b) {
        return a[2] != b[2] ? a[2] < b[2] : a[1] != b[1] ? a[1] < b[1] : a[0] < b[0];
    });
    tags.erase(std::unique(tags.begin(), tags.end()), tags.end());
    std::vector<IndexBox> out;
    clusterRecursive(tags, options, out);
    return out;
}

double coveringEfficiency(const std::vector<IndexBox>& boxes, std::int64_t taggedCells) {
    std::int64_t total = 0;
    for (const IndexBox& b : boxes) total += b.cells();
    return total == 0 ? 1.0 : double(taggedCells) / double(total);
}

}  // namespace wavamr
