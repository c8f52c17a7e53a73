// Hydrogen orbitals: psi_nlm = R_nl(r) Y_lm(theta, phi), atomic units.
#include <cmath>
#include <string>

#include "geometry.h"
#include "wavamr/error.h"
#include "wavamr/parallel.h"
#include "wavamr/samples/samples.h"

namespace wavamr::samples {

namespace {

constexpr double kPi = 3.14159265358979323846;

void checkQuantumNumbers(const HydrogenOptions& o) {
    if (o.n < 1 || o.n > 60) throw InputError("hydrogen: n must be in 1..60 (got " + std::to_string(o.n) + ")");
    if (o.l < 0 || o.l >= o.n)
        throw InputError("hydrogen: l must be in 0..n-1 = 0.." + std::to_string(o.n - 1) + " (got " + std::to_string(o.l) + ")");
    if (o.m < -o.l || o.m > o.l)
        throw InputError("hydrogen: m must be in -l..l = " + std::to_string(-o.l) + ".." + std::to_string(o.l) + " (got " +
                         std::to_string(o.m) + ")");
}

/// Generalised Laguerre polynomial L_k^alpha(x) by its three-term recurrence.
double laguerre(int k, double alpha, double x) {
    if (k == 0) return 1.0;
    double prev = 1.0, cur = 1.0 + alpha - x;
    for (int i = 1; i < k; ++i) {
        const double next = ((2 * i + 1 + alpha - x) * cur - (i + alpha) * prev) / (i + 1);
        prev = cur;
        cur = next;
    }
    return cur;
}

/// Associated Legendre function P_l^m(x), m >= 0, scaled so that
/// Y_lm = value * exp(i m phi) is an orthonormal spherical harmonic:
/// sqrt((2l+1)/(4 pi) (l-m)!/(l+m)!) P_l^m(x). Recurrence in l at fixed m,
/// on the scaled functions (no factorials, stable for large l).
double scaledLegendre(int l, int m, double x) {
    const double s2 = std::max(0.0, (1.0 - x) * (1.0 + x));
    // P_m^m: prod_{i=1..m} (2i-1)/(2i) * (1-x^2)^m, times (2m+1)/(4 pi), square-rooted.
    double pmm = 1.0;
    for (int i = 1; i <= m; ++i) pmm *= s2 * (2.0 * i - 1.0) / (2.0 * i);
    pmm = std::sqrt((2.0 * m + 1.0) * pmm / (4.0 * kPi));
    if (m & 1) pmm = -pmm;
    if (l == m) return pmm;
    double p1 = x * std::sqrt(2.0 * m + 3.0) * pmm;
    if (l == m + 1) return p1;
    double p0 = pmm, prevFactor = std::sqrt(2.0 * m + 3.0);
    for (int ll = m + 2; ll <= l; ++ll) {
        const double factor = std::sqrt((4.0 * ll * ll - 1.0) / (double(ll) * ll - double(m) * m));
        const double p2 = (x * p1 - p0 / prevFactor) * factor;
        prevFactor = factor;
        p0 = p1;
        p1 = p2;
    }
    return p1;
}

/// log of the normalisation of R_nl: sqrt((2/n)^3 (n-l-1)! / (2n (n+l)!)).
double logRadialNorm(int n, int l) {
    return 1.5 * std::log(2.0 / n) + 0.5 * (std::lgamma(double(n - l)) - std::log(2.0 * n) - std::lgamma(double(n + l + 1)));
}

double radial(int n, int l, double logNorm, double r) {
    const double rho = 2.0 * r / n;
    const double lag = laguerre(n - l - 1, 2.0 * l + 1.0, rho);
    if (rho == 0.0) return l == 0 ? std::exp(logNorm) * lag : 0.0;
    return std::exp(logNorm - 0.5 * rho + l * std::log(rho)) * lag;
}

double density(const HydrogenOptions& o, double logNorm, double x, double y, double z) {
    const double r = std::sqrt(x * x + y * y + z * z);
    const double R = radial(o.n, o.l, logNorm, r);
    const int am = o.m < 0 ? -o.m : o.m;
    const double cosTheta = r > 0 ? z / r : 1.0;
    const double Y = scaledLegendre(o.l, am, cosTheta);
    double angular = Y * Y;  // |Y_lm|^2: exp(i m phi) has modulus 1
    if (o.real && o.m != 0) {
        const double phi = std::atan2(y, x);
        const double c = o.m > 0 ? std::cos(am * phi) : std::sin(am * phi);
        angular *= 2.0 * c * c;
    }
    return R * R * angular;
}

}  // namespace

double defaultHydrogenBox(int n) { return 5.0 * n * n + 10.0; }

double hydrogenRadial(int n, int l, double r) {
    HydrogenOptions o;
    o.n = n;
    o.l = l;
    o.m = 0;
    checkQuantumNumbers(o);
    return radial(n, l, logRadialNorm(n, l), r);
}

double hydrogenDensity(const HydrogenOptions& options, double x, double y, double z) {
    checkQuantumNumbers(options);
    return density(options, logRadialNorm(options.n, options.l), x, y, z);
}

AnalyticSample hydrogenSample(std::array<int, 3> dims, const HydrogenOptions& options) {
    checkQuantumNumbers(options);
    const double box = options.box > 0 ? options.box : defaultHydrogenBox(options.n);
    if (!std::isfinite(box)) throw InputError("hydrogen: the box edge must be a finite number of Bohr radii");
    const Volume g = detail::makeGrid("hydrogen", dims, box, /*centred=*/true, /*allocate=*/false);
    AnalyticSample s;
    s.name = "density";
    s.dims = g.dims;
    s.origin = g.origin;
    s.spacing = g.spacing;
    const double logNorm = logRadialNorm(options.n, options.l);
    s.value = [options, logNorm](double x, double y, double z) { return density(options, logNorm, x, y, z); };
    return s;
}

Volume hydrogen(std::array<int, 3> dims, const HydrogenOptions& options) { return detail::denseVolume("hydrogen", hydrogenSample(dims, options)); }

}  // namespace wavamr::samples
