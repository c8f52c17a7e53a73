#pragma once
// Internal to io/: the block-local prolongation that wabbitToVolume applies to
// blocks coarser than the finest level, shared with the sparse field builder
// (wabbit_field.cpp), which must reproduce it bit for bit where it needs it.
#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "wavamr/wavelet/lifting.h"

namespace wavamr::detail {

/// One 1-D subdivision step along axis a of a block array (dims n, x fastest).
inline std::vector<double> refineBlockAxis(const std::vector<double>& in, std::array<int, 3>& n, int a) {
    std::array<int, 3> m = n;
    m[std::size_t(a)] = 2 * (n[std::size_t(a)] - 1) + 1;
    std::vector<double> out(std::size_t(m[0]) * m[1] * m[2]);
    const int nc = n[std::size_t(a)];
    const int order = std::min(4, nc);
    auto at = [](const std::array<int, 3>& d, int i, int j, int k) { return std::size_t(i + std::int64_t(d[0]) * (j + std::int64_t(d[1]) * k)); };
    for (int k = 0; k < m[2]; ++k)
        for (int j = 0; j < m[1]; ++j)
            for (int i = 0; i < m[0]; ++i) {
                int c[3] = {i, j, k};
                const int ia = c[a];
                if ((ia & 1) == 0) {
                    c[a] = ia / 2;
                    out[at(m, i, j, k)] = in[at(n, c[0], c[1], c[2])];
                    continue;
                }
                const Stencil st = predictionStencil(order == 3 ? 2 : order, nc, ia / 2, false);
                double acc = 0;
                for (int q = 0; q < st.size; ++q) {
                    c[a] = st.start + q;
                    acc += st.weights[q] * in[at(n, c[0], c[1], c[2])];
                }
                out[at(m, i, j, k)] = acc;
            }
    n = m;
    return out;
}

}  // namespace wavamr::detail
