#include "wavamr/amr/evaluate.h"

#include "wavamr/error.h"
#include "wavamr/wavelet/transform.h"

namespace wavamr {

std::vector<double> nodeValues(const AmrNodes& nodes, const WaveletField& field, const NodeValueOptions& options) {
    const GridHierarchy& g = field.grid;
    auto report = [&](double pct) {
        if (options.progress && options.progress(pct)) throw RuntimeError("interrupted");
    };
    report(0.0);
    std::vector<double> dense = field.toDense();
    report(10.0);
    inverseTransform(g, dense);
    report(90.0);
    const int P[3] = {g.axis(0).paddedSize, g.axis(1).paddedSize, g.axis(2).paddedSize};
    std::vector<double> out(std::size_t(nodes.count()));
    parallelFor(0, nodes.count(), [&](std::int64_t n) {
        std::array<int, 3> c = nodes.coord(n);
        for (int a = 0; a < 3; ++a)
            if (c[a] == P[a] && g.axis(a).periodic) c[a] = 0;
        out[std::size_t(n)] = dense[std::size_t(g.linear(c[0], c[1], c[2]))];
    }, 4096);
    report(100.0);
    return out;
}

std::vector<double> nodeValues(const AmrTree& tree, const WaveletField& field) {
    return nodeValues(amrNodes(tree), field);
}

std::int64_t nodeValuesWorkBytes(const GridHierarchy& grid) {
    // The dense coefficients, plus the largest level gathered by the inverse.
    return 2 * 8 * grid.paddedCount();
}

}  // namespace wavamr
