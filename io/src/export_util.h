#pragma once
// Internal helpers shared by the AMR exporters (Chombo, OpenVDB, HTG).
#include <array>
#include <cstdio>
#include <string>

#include "wavamr/amr/levels.h"
#include "wavamr/amr/tree.h"
#include "wavamr/error.h"
#include "wavamr/parallel.h"
#include "wavamr/wavelet/field.h"

namespace wavamr::detail {

/// Calls a progress callback; throws RuntimeError when it asks to stop.
class Reporter {
public:
    explicit Reporter(const ProgressCallback& cb) : cb_(cb) {}
    void operator()(double percent) const {
        reportProgress(cb_, percent);
    }
private:
    const ProgressCallback& cb_;
};

inline std::string number(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
}
template <class T>
std::string triple(const std::array<T, 3>& v, const char* sep) {
    return number(double(v[0])) + sep + number(double(v[1])) + sep + number(double(v[2]));
}

/// Axes of size > 1 in order, then the others.
inline std::array<int, 3> usedAxes(const GridHierarchy& g) {
    std::array<int, 3> axes{0, 1, 2};
    int n = 0;
    for (int a = 0; a < 3; ++a)
        if (g.axis(a).size > 1) axes[std::size_t(n++)] = a;
    for (int a = 0; a < 3; ++a)
        if (g.axis(a).size <= 1) axes[std::size_t(n++)] = a;
    return axes;
}

/// The checks every exporter starts with: a tree over the field's own grid.
inline void checkExportable(const WaveletField& field, const AmrTree& tree, const std::string& format) {
    if (!sameGrid(tree.grid, field.grid))
        throw InputError(format + ": inconsistent AMR tree: it was built over another grid (" + tree.grid.describe() +
                         "; the field's is " + field.grid.describe() + ")");
}

/// Fine cells the cropped domain spans along axis a (levels.h).
inline int domainFineExtent(const GridHierarchy& g, int rootLevel, int a) {
    const AxisLayout& ax = g.axis(a);
    if (ax.size <= 1) return 0;
    return croppedCellDims(g, rootLevel, rootLevel)[std::size_t(a)] * g.stride(a, rootLevel);
}

/// True if the cropped domain reaches past the input's last sample on some axis.
inline bool domainPastInput(const GridHierarchy& g, int rootLevel) {
    for (int a = 0; a < 3; ++a) {
        const AxisLayout& ax = g.axis(a);
        if (ax.size > 1 && !ax.periodic && domainFineExtent(g, rootLevel, a) > ax.size - 1) return true;
    }
    return false;
}

/// "none", or how the input was embedded in the transform's padded grid and
/// how much of the padding the written domain keeps.
inline std::string embeddingNote(const GridHierarchy& g, int rootLevel) {
    if (!g.padded()) return "none";
    std::string s = "the input's " + triple(g.dims(), "x") + " points are embedded in a " + triple(g.paddedDims(), "x") +
                    " grid for the wavelet transform;";
    bool past = false;
    for (int a = 0; a < 3; ++a) {
        const AxisLayout& ax = g.axis(a);
        if (ax.size <= 1 || ax.periodic) continue;
        const int e = domainFineExtent(g, rootLevel, a);
        if (e > ax.size - 1) {
            s += std::string(" along ") + "xyz"[a] + " the domain spans " + std::to_string(e) + " fine cells where the input spans " +
                 std::to_string(ax.size - 1) + ";";
            past = true;
        }
    }
    s += past ? " values past the input's last sample are the transform's smooth extension (Lagrange extrapolation, clamped to the input's range)"
              : " the domain is cropped to the input's extent";
    return s;
}

}  // namespace wavamr::detail
