#include "wavamr/wavelet/grid.h"

#include <algorithm>
#include <sstream>

#include "wavamr/error.h"

namespace wavamr {

AxisLayout chooseAxisLayout(int size, bool periodic, int order, int maxLevels) {
    AxisLayout ax;
    ax.size = size;
    ax.paddedSize = size;
    ax.periodic = periodic;
    ax.levels = 0;
    if (size <= 1) {
        ax.periodic = false;
        return ax;
    }
    const int cap = maxLevels < 0 ? 30 : maxLevels;
    if (periodic) {
        int L = 0;
        while (L < cap && size % (1 << (L + 1)) == 0 && size / (1 << (L + 1)) >= order) ++L;
        ax.levels = L;
        return ax;
    }
    const int mMin = std::max(order - 1, 1);
    const int mMax = 4 * mMin + 3;
    const long intervals = size - 1;
    long best = -1;
    int bestL = 0;
    for (int L = 1; L <= cap && L < 30; ++L) {
        const long s = 1L << L;
        const long m = (intervals + s - 1) / s;
        if (m < mMin) break;
        if (m > mMax) continue;
        const long padded = m * s + 1;
        if (best < 0 || padded <= best) {  // ties go to the larger L
            best = padded;
            bestL = L;
        }
    }
    if (best > 0) {
        ax.paddedSize = int(best);
        ax.levels = bestL;
    } else if (cap > 0) {
        // Too small for a coarse grid of mMin..mMax intervals: take as many exact
        // levels as the size allows without padding.
        int L = 0;
        while (L < cap && intervals % (1L << (L + 1)) == 0 && intervals / (1L << (L + 1)) >= mMin) ++L;
        ax.levels = L;
    }
    return ax;
}

GridHierarchy::GridHierarchy(std::array<int, 3> dims, std::array<bool, 3> periodic, int order, int maxLevels)
    : order_(order) {
    if (order != 2 && order != 4 && order != 6)
        throw InputError("wavelet order must be 2, 4 or 6 (got " + std::to_string(order) + ")");
    for (int a = 0; a < 3; ++a) {
        if (dims[a] <= 0) throw InputError("zero-size axis " + std::string(1, "xyz"[a]));
        if (dims[a] >= (1 << 21)) throw InputError("axis too long (2^21 points at most)");
        axes_[a] = chooseAxisLayout(dims[a], periodic[a], order, maxLevels);
    }
    maxLevel_ = std::max({axes_[0].levels, axes_[1].levels, axes_[2].levels});
}

int GridHierarchy::dimension() const {
    int d = 0;
    for (const auto& ax : axes_) d += ax.size > 1;
    return d;
}

bool GridHierarchy::padded() const {
    for (const auto& ax : axes_)
        if (ax.paddedSize != ax.size) return true;
    return false;
}

std::int64_t GridHierarchy::paddedCount() const {
    return std::int64_t(axes_[0].paddedSize) * axes_[1].paddedSize * axes_[2].paddedSize;
}

std::int64_t GridHierarchy::inputCount() const {
    return std::int64_t(axes_[0].size) * axes_[1].size * axes_[2].size;
}

int GridHierarchy::indexLevel(int a, int i) const {
    const int L = axes_[a].levels;
    if (L == 0) return 0;
    int tz = 0;
    if (i == 0) {
        tz = L;
    } else {
        while (tz < L && ((i >> tz) & 1) == 0) ++tz;
    }
    const int la = L - tz;  // axis-local level
    return la == 0 ? 0 : maxLevel_ - L + la;
}

int GridHierarchy::pointLevel(int i, int j, int k) const {
    return std::max({indexLevel(0, i), indexLevel(1, j), indexLevel(2, k)});
}

int GridHierarchy::family(int i, int j, int k) const {
    const int lv[3] = {indexLevel(0, i), indexLevel(1, j), indexLevel(2, k)};
    const int l = std::max({lv[0], lv[1], lv[2]});
    if (l == 0) return 0;
    int f = 0;
    for (int a = 0; a < 3; ++a)
        if (lv[a] == l) f |= 1 << a;
    return f;
}

std::string GridHierarchy::describe() const {
    std::ostringstream os;
    os << "order " << order_ << ", " << maxLevel_ << " levels;";
    for (int a = 0; a < 3; ++a) {
        const auto& ax = axes_[a];
        os << " " << "xyz"[a] << ": " << ax.size;
        if (ax.paddedSize != ax.size) os << " (padded " << ax.paddedSize << ")";
        os << (ax.periodic ? " periodic" : "") << " L=" << ax.levels;
    }
    return os.str();
}

}  // namespace wavamr
