#pragma once
/// @file transfer_function.h
/// Transfer functions: data value -> colour C and extinction a (Eq. 3 of the
/// seed paper), both piecewise linear in the data value and clamped to their
/// end points outside the control points (as VTK's transfer functions with
/// clamping on).
///
/// JSON file format:
///   {"range": [lo, hi], "colors": [[x, r, g, b], ...], "opacity": [[x, a], ...]}
/// x in data units (non-decreasing, inside range), r, g, b in [0, 1], a >= 0 the
/// extinction per unit world length. "range" is optional (default: the span of
/// the control points); it documents the intended data range and bounds x.

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

namespace wavamr {

/// A colour with linear components in [0, 1].
struct Rgb {
    double r = 0, g = 0, b = 0;
};

/// "R,G,B" with components in [0, 1] (or 0..255 integers when one exceeds 1). @throws InputError.
Rgb parseRgb(const std::string& s);

struct TransferFunction {
    double lo = 0.0, hi = 1.0;                   ///< data range
    std::vector<std::array<double, 4>> colors;   ///< (x, r, g, b), x non-decreasing
    std::vector<std::array<double, 2>> opacity;  ///< (x, extinction per unit length), x non-decreasing

    /// Colour at data value @p v.
    Rgb color(double v) const;
    /// Extinction per unit length at data value @p v.
    double extinction(double v) const;
    /// Largest extinction of any control point.
    double maxExtinction() const;
};

/// Fast exact evaluation of a transfer function for the ray caster: the same
/// piecewise-linear values as TransferFunction::color/extinction, with the
/// segment found through a uniform bucket index instead of a binary search.
class TransferLookup {
public:
    explicit TransferLookup(const TransferFunction& tf);
    /// Colour and extinction at data value @p v.
    void evaluate(double v, Rgb& color, double& extinction) const;
    double extinction(double v) const {  // inline, as color(): asked per sample
        double a;
        opacity_.eval(v, &a);
        return a;
    }
    /// Colour at data value @p v (evaluate() without the extinction).
    void color(double v, Rgb& color) const {
        double c[3];
        color_.eval(v, c);
        color = {c[0], c[1], c[2]};
    }
    /// True when the extinction is 0 at every value of [@p lo, @p hi] (and a
    /// little beyond: the interval is widened by 1e-9 of its magnitude, so that
    /// a sample whose value is the bounded one up to round-off is covered too).
    /// The ray caster's empty-space skipping asks it of a region's value bounds.
    bool zeroOver(double lo, double hi) const {  // inline: asked per leaf and block crossed
        if (!(lo <= hi)) return false;              // also NaN
        const double margin = 1e-9 * (std::max(std::abs(lo), std::abs(hi)) + (hi - lo)) + 1e-300;
        lo -= margin;
        hi += margin;
        for (const auto& z : zero_)
            if (z[0] <= lo && hi <= z[1]) return true;
        return false;
    }
    /// Whether the extinction is 0 anywhere on an interval of positive length
    /// (or below the first / above the last control point): skipping can help.
    bool hasZeroIntervals() const { return !zero_.empty(); }

private:
    struct Curve {
        std::vector<double> x;       ///< control points
        std::vector<double> y;       ///< values, dims per point
        int dims = 1;
        double x0 = 0, inv = 0;      ///< bucket origin and buckets per unit
        std::vector<int> bucket;     ///< first segment of each bucket
        void build(std::vector<double> xs, std::vector<double> ys, int d);
        void eval(double v, double* out) const;
    };
    Curve color_, opacity_;
    /// Maximal closed intervals on which the extinction is identically 0 (ends may be +-inf).
    std::vector<std::array<double, 2>> zero_;
};

inline void TransferLookup::Curve::eval(double v, double* out) const {
    const std::size_t n = x.size();
    if (!(v > x.front())) {  // also NaN
        for (int c = 0; c < dims; ++c) out[c] = y[std::size_t(c)];
        return;
    }
    if (v >= x.back()) {
        for (int c = 0; c < dims; ++c) out[c] = y[(n - 1) * std::size_t(dims) + std::size_t(c)];
        return;
    }
    std::size_t i = std::size_t(bucket[std::size_t(std::min<double>(double(bucket.size() - 1), (v - x0) * inv))]);
    while (i > 0 && x[i] > v) --i;  // the bucket's rounding may point one past
    while (i + 1 < n && x[i + 1] <= v) ++i;  // v in [x_i, x_{i+1})
    // Same formula as lerpPoints: t = (v - a) / (b - a), a + t (b - a).
    const double span = x[i + 1] - x[i];
    const double t = span > 0 ? (v - x[i]) / span : 1.0;
    const double* a = &y[i * std::size_t(dims)];
    const double* b = a + dims;
    for (int c = 0; c < dims; ++c) out[c] = a[c] + t * (b[c] - a[c]);
}

/// Checks the invariants (at least one point each, finite, sorted, in range,
/// rgb in [0,1], a >= 0). @throws InputError naming @p source.
void validate(const TransferFunction& tf, const std::string& source = "");

/// Parses the JSON text of a transfer function. @throws InputError naming @p source.
TransferFunction parseTransferFunction(const std::string& json, const std::string& source = "");
/// Reads a transfer-function JSON file. @throws InputError naming the file.
TransferFunction readTransferFunction(const std::string& path);
/// JSON text of @p tf (the file format above).
std::string transferFunctionJson(const TransferFunction& tf);

/// Colour maps of the presets.
std::vector<std::string> colorMapNames();
/// Opacity ramps of the presets.
std::vector<std::string> opacityRampNames();

/// A preset "MAP" or "MAP:RAMP" (ramp default "linear") over [lo, hi]: the
/// colour map stretched over the range, and the ramp (0..1) scaled by
/// @p maxExtinction (per unit world length).
/// Maps: grayscale, viridis, coolwarm, hot, rainbow. Ramps: linear (0 at lo,
/// 1 at hi), quadratic, constant (1 everywhere), tent (0 at the ends, 1 in the
/// middle), step (0 below the middle, 1 above, linear over the middle tenth).
/// @pre lo < hi, maxExtinction >= 0. @throws InputError for an unknown name.
TransferFunction presetTransferFunction(const std::string& name, double lo, double hi, double maxExtinction);

}  // namespace wavamr
