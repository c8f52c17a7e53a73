// The --check of a streamed encode (stream_encode.h streamErrors): the field
// decoded plane by plane, the level-(J-1) grid whole, the finest level with
// its kept details, summed against the input in the input's order, as
// decode() + the dense error loop do.
#include <cmath>

#include "stream_planes.h"
#include "wavamr/wavelet/stream_encode.h"
#include "wavamr/wavelet/transform.h"

namespace wavamr {

using namespace stream_detail;

std::int64_t streamErrorsWorkBytes(const GridHierarchy& g) {
    const FineLevel L(g);
    const std::int64_t plane = L.plane() * 8;
    if (g.maxLevel() == 0) return std::int64_t(L.n[0]) * L.n[1] * 8;
    // Subdivided planes, the z prediction, the plane of details; the input plane.
    const std::int64_t planes = plane * (SubdividedPlanes::planesHeld(L, false) + FinePrediction::planesHeld(L) + 1) +
                                std::int64_t(L.n[0]) * L.n[1] * 8;
    return std::max(L.count1() * 16, L.count1() * 8 + planes);
}

StreamErrors streamErrors(const WaveletField& field, PlaneSource& src, const ProgressCallback& progress) {
    const GridHierarchy& g = field.grid;
    if (g.dims() != src.header().dims) throw InputError("the field's dims differ from the volume's");
    const FineLevel L(g);
    const int J = g.maxLevel();
    const std::int64_t nx = L.n[0], ny = L.n[1];
    std::vector<double> want(std::size_t(nx * ny));
    StreamErrors s;
    auto compareRow = [&](const double* got, const double* w, std::int64_t n) {
        for (std::int64_t i = 0; i < n; ++i) {
            const double e = std::abs(got[i] - w[i]);
            s.maxError = std::max(s.maxError, e);
            s.sumSquares += e * e;
        }
        s.count += n;
    };
    if (J == 0) {
        for (int z = 0; z < L.n[2]; ++z) {
            src.readPlane(z, want.data());
            compareRow(field.coarse.data() + std::int64_t(z) * nx * ny, want.data(), nx * ny);
        }
        return s;
    }
    // The level-(J-1) grid decoded whole (inverseTransform on the array).
    const CoarseGrid C(g);
    std::vector<double> v(std::size_t(C.count()), 0.0);
    {
        const int c0[3] = {g.count(0, 0), g.count(1, 0), g.count(2, 0)};
        const int r0[3] = {C.ratio(0, 0), C.ratio(1, 0), C.ratio(2, 0)};
        for (int k = 0; k < c0[2]; ++k)
            for (int jj = 0; jj < c0[1]; ++jj)
                for (int i = 0; i < c0[0]; ++i)
                    v[std::size_t(C.at(std::int64_t(i) * r0[0], std::int64_t(jj) * r0[1], std::int64_t(k) * r0[2]))] =
                        field.coarse[std::size_t(i + std::int64_t(c0[0]) * (jj + std::int64_t(c0[1]) * k))];
        const std::int64_t end = field.groupOffset[std::size_t(J * 8)];
        parallelFor(0, end, [&](std::int64_t t) {
            int c[3];
            g.unlinear(std::int64_t(field.index[std::size_t(t)]), c[0], c[1], c[2]);
            v[std::size_t(C.at(c[0] / C.s1[0], c[1] / C.s1[1], c[2] / C.s1[2]))] = field.value[std::size_t(t)];
        }, 4096);
    }
    for (int j = 1; j <= J - 1; ++j) {
        std::vector<double> w = gatherFrom(C, j, v);
        subdivideLevel(g, j, w);
        applyAt(C, j, w, v, [](double& c, double p) { c += p; });
    }
    // The finest level plane by plane: level-(J-1) values spread on the padded
    // plane, subdivided, plus the plane's kept details.
    const std::int64_t px = L.p[0];
    const int xs = L.r[0] ? 2 : 1, ys = L.r[1] ? 2 : 1, zs = L.r[2] ? 2 : 1;
    SubdividedPlanes cache(L, [&](int z, double* out) {
        const double* srcPlane = v.data() + std::int64_t(z / zs) * L.plane1();
        std::fill(out, out + L.plane(), 0.0);
        for (std::int64_t y1 = 0; y1 < L.n1[1]; ++y1)
            for (std::int64_t x1 = 0; x1 < L.n1[0]; ++x1) out[y1 * ys * px + x1 * xs] = srcPlane[y1 * L.n1[0] + x1];
    }, false);
    FinePrediction predict(L, cache);
    std::vector<double> det(std::size_t(L.plane()), 0.0);
    std::int64_t cursor[8], fend[8];
    for (int fm = 0; fm < 8; ++fm) {
        cursor[fm] = field.groupOffset[std::size_t(J * 8 + fm)];
        fend[fm] = field.groupOffset[std::size_t(J * 8 + fm + 1)];
    }
    std::vector<double> got(static_cast<std::size_t>(nx));
    for (int kz = 0; kz < L.n[2]; ++kz) {
        const std::uint64_t lo = std::uint64_t(g.linear(0, 0, kz)), hi = lo + std::uint64_t(L.plane());
        std::vector<std::int64_t> set;
        for (int fm = 1; fm < 8; ++fm)
            for (; cursor[fm] < fend[fm] && field.index[std::size_t(cursor[fm])] < hi; ++cursor[fm]) {
                const std::uint64_t idx = field.index[std::size_t(cursor[fm])];
                if (idx < lo) continue;
                det[std::size_t(idx - lo)] = field.value[std::size_t(cursor[fm])];
                set.push_back(std::int64_t(idx - lo));
            }
        const double* pr = predict.at(kz);
        const bool zOdd = !L.zCoarse(kz);
        src.readPlane(kz, want.data());
        for (std::int64_t ky = 0; ky < ny; ++ky) {
            const bool yOdd = L.r[1] && (ky & 1);
            const double* prr = pr + ky * px;
            const double* dr = det.data() + ky * px;
            for (std::int64_t i = 0; i < nx; ++i) {
                const bool fine = zOdd || yOdd || (L.r[0] && (i & 1));
                if (fine) {
                    double c = dr[i];  // inverseTransform: c += p on the detail (0 where none is kept)
                    c += prr[i];
                    got[std::size_t(i)] = c;
                } else {
                    got[std::size_t(i)] = prr[i];
                }
            }
            compareRow(got.data(), want.data() + ky * nx, nx);
        }
        for (std::int64_t t : set) det[std::size_t(t)] = 0.0;
        reportProgress(progress, 100.0 * (kz + 1) / L.n[2]);
    }
    return s;
}

}  // namespace wavamr
