#pragma once
// Internal: the field's values at the fine points an exporter writes.
//
// FieldSamples is used in two passes: the exporter first lists the fine points
// it needs (nodeIndex for a grid point, cornersAt for the trilinear value at a
// cell centre of the finest level), then evaluate() looks them all up with one
// sparse inverse (valuesAt), and node() / at() return them. Memory follows the
// points listed, never the fine grid.
//
// DecodedGrid is the old path: the whole padded fine grid decoded by the dense
// inverse (8 bytes per fine point). It stays as the test oracle: while a
// DenseExportOracle lives on the calling thread (wavamr/io/detail/dense_oracle.h),
// FieldSamples reads from a DecodedGrid instead, so tests can compare files.
// Both go through trilinearAt, so their arithmetic is the same.
#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "wavamr/parallel.h"
#include "wavamr/wavelet/field.h"

namespace wavamr::detail {

/// Trilinear value at fine coordinates (x, y, z) from node(q0, q1, q2), which
/// is called only for the corners with a nonzero weight (a coordinate on a grid
/// plane uses that plane alone; unit axes use index 0).
template <class Node>
double trilinearAt(const GridHierarchy& g, double x, double y, double z, Node&& node) {
    const double p[3] = {x, y, z};
    int lo[3];
    double t[3];
    for (int a = 0; a < 3; ++a) {
        if (g.axis(a).size <= 1) {
            lo[a] = 0;
            t[a] = 0;
            continue;
        }
        const double f = std::floor(p[a]);
        lo[a] = int(f);
        t[a] = p[a] - f;
    }
    double sum = 0;
    for (int c = 0; c < 8; ++c) {
        double w = 1;
        int q[3];
        for (int a = 0; a < 3; ++a) {
            const bool up = (c >> a) & 1;
            if (up && t[a] == 0) { w = 0; break; }
            w *= up ? t[a] : 1 - t[a];
            q[a] = lo[a] + (up ? 1 : 0);
        }
        if (w != 0) sum += w * node(q[0], q[1], q[2]);
    }
    return sum;
}

/// Linear padded fine index of grid point (x, y, z); periodic axes wrap (index
/// paddedSize is 0), unit axes use 0.
std::uint64_t wrappedLinear(const GridHierarchy& g, int x, int y, int z);

class DecodedGrid {
public:
    /// Decodes @p field (8 bytes per padded fine point, plus the transform's work).
    explicit DecodedGrid(const WaveletField& field);
    const GridHierarchy& grid() const { return grid_; }
    /// Value at a fine grid point; periodic axes wrap (index paddedSize is 0).
    double node(int x, int y, int z) const { return v_[std::size_t(wrappedLinear(grid_, x, y, z))]; }
    /// Trilinear value at fine coordinates inside the padded grid (periodic axes wrap).
    double at(double x, double y, double z) const {
        return trilinearAt(grid_, x, y, z, [&](int i, int j, int k) { return node(i, j, k); });
    }

private:
    GridHierarchy grid_;
    std::vector<double> v_;
};

/// True while a DenseExportOracle lives on this thread.
bool denseOracleActive();

class FieldSamples {
public:
    explicit FieldSamples(const WaveletField& field);
    ~FieldSamples();

    /// Appends the point of node(x, y, z) to @p out.
    void needNode(int x, int y, int z, std::vector<std::uint64_t>& out) const { out.push_back(wrappedLinear(g_, x, y, z)); }
    /// Appends the corners at(x, y, z) reads to @p out.
    void needAt(double x, double y, double z, std::vector<std::uint64_t>& out) const {
        trilinearAt(g_, x, y, z, [&](int i, int j, int k) {
            out.push_back(wrappedLinear(g_, i, j, k));
            return 0.0;
        });
    }
    /// Looks up every listed point (one sparse inverse); @p points is consumed.
    void evaluate(std::vector<std::uint64_t> points);
    /// Frees the looked-up values (node() and at() may not be called after).
    void release() {
        std::vector<std::uint64_t>().swap(keys_);
        std::vector<double>().swap(values_);
        dense_.reset();
    }
    /// Value at a listed grid point.
    double node(int x, int y, int z) const;
    /// Trilinear value at fine coordinates whose corners were listed (needAt).
    double at(double x, double y, double z) const {
        return trilinearAt(g_, x, y, z, [&](int i, int j, int k) { return node(i, j, k); });
    }

    /// Peak bytes of evaluate(@p points) and of the lookups after it.
    /// @param points [in] sorted and unique (as collectPoints returns them).
    static std::int64_t workBytes(const WaveletField& field, const std::vector<std::uint64_t>& points);

private:
    const WaveletField& field_;
    const GridHierarchy& g_;
    std::unique_ptr<DecodedGrid> dense_;  // the oracle
    std::vector<std::uint64_t> keys_;     // sorted unique points
    std::vector<double> values_;          // per key
};

/// The points that @p need(i, out) lists for items i in [0, n), sorted and
/// unique: listed in chunks of @p grain items in parallel, each chunk sorted and
/// made unique, then joined, sorted and made unique.
/// @param peakBytes [out] if not null, the peak bytes it held: 16 per point the
///        chunks keep after their own de-duplication (parts plus their join).
std::vector<std::uint64_t> collectPoints(std::int64_t n, std::int64_t grain,
                                         const std::function<void(std::int64_t, std::vector<std::uint64_t>&)>& need,
                                         std::int64_t* peakBytes = nullptr);

}  // namespace wavamr::detail
