// A Rayleigh-Benard-like temperature field (not a flow solution): conduction
// boundary layers at both walls, a well-mixed interior, and plumes that leave
// the layers as thin stems and end in mushroom heads. All interfaces are tanh
// profiles of one width tied to the grid spacing, so the field is as sharp as
// the grid resolves, and smooth (hence sparse in wavelets) everywhere else.
#include <algorithm>
#include <cmath>
#include <random>

#include "geometry.h"
#include "wavamr/samples/samples.h"

namespace wavamr::samples {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kCutoff = 10.0;  // in widths: tanh tails beyond it are below 4e-9, taken as 0

/// Uniform in [a, b) from the raw 64-bit engine output: std::mt19937_64 is
/// specified bit for bit, the standard distributions are not.
class Draw {
public:
    explicit Draw(std::uint64_t seed) : engine_(seed) {}
    double operator()(double a, double b) { return a + (b - a) * (double(engine_() >> 11) * 0x1.0p-53); }
private:
    std::mt19937_64 engine_;
};

/// Weak large-scale interior modes: amplitude, and factors per axis.
constexpr double kModeA = 0.02, kModeB = 0.01;
double modeX(const ConvectionModel& m, int mode, double x) {
    const double p = m.period[0] > 0 ? m.period[0] : 1.0;
    return mode == 0 ? std::sin(2 * kPi * x / p + m.interiorPhase[0]) : std::cos(4 * kPi * x / p + m.interiorPhase[2]);
}
double modeY(const ConvectionModel& m, int mode, double y) {
    const double p = m.period[1] > 0 ? m.period[1] : 1.0;
    return mode == 0 ? std::sin(2 * kPi * y / p + m.interiorPhase[1]) : std::cos(2 * kPi * y / p + m.interiorPhase[3]);
}

/// Conduction profile: 1 at z = 0, 0 at z = 1, 0.5 in between, layers of width w.
double baseProfile(double z, double w) { return 0.5 + 0.5 * (std::tanh((1.0 - z) / w) - std::tanh(z / w)); }

/// What a plume looks like at one height (shared by the slice fill and the point
/// evaluation, so that both give the same bits).
struct PlumeSlice {
    bool active = false;
    std::array<double, 2> axis{0, 0};  // stem centre at this height
    std::array<double, 2> head{0, 0};  // cap centre
    double zeta = 0;                   // distance from the plume's wall
    double radius = 0;                 // stem radius at this height (broader at the foot)
    double excess = 0;                 // temperature excess at this height
};

PlumeSlice plumeSlice(const ConvectionModel& m, const Plume& p, double z) {
    PlumeSlice s;
    s.zeta = p.hot ? z : 1.0 - z;
    if (s.zeta < 0 || s.zeta > p.headHeight + p.headHalfHeight + kCutoff * m.width) return s;
    s.active = true;
    for (int a = 0; a < 2; ++a) {
        const double start = std::sin(p.meanderPhase[a]);
        s.axis[a] = p.root[a] + p.meanderAmplitude[a] * (std::sin(2 * kPi * s.zeta / p.meanderWavelength + p.meanderPhase[a]) - start);
        s.head[a] = p.root[a] + p.meanderAmplitude[a] * (std::sin(2 * kPi * p.headHeight / p.meanderWavelength + p.meanderPhase[a]) - start);
    }
    s.radius = p.stemRadius * (1.0 + 2.0 * std::exp(-s.zeta / (2.0 * p.stemRadius)));
    // Cools on the way up, and fades into its own boundary layer at the wall.
    s.excess = p.strength * (1.0 - 0.35 * std::min(s.zeta / p.headHeight, 1.0)) * std::tanh(s.zeta / m.width);
    return s;
}

/// Signed offset along a horizontal axis, the nearest periodic image if periodic.
double offset(const ConvectionModel& m, int a, double x, double c) {
    double d = x - c;
    if (m.periodic && m.dims[a] > 1) d -= m.period[a] * std::floor(d / m.period[a] + 0.5);
    return d;
}

/// Temperature excess of one plume at (x, y) of its slice; 0 outside its reach.
double plumeValue(const ConvectionModel& m, const Plume& p, const PlumeSlice& s, double x, double y) {
    if (!s.active) return 0.0;
    const double rx = offset(m, 0, x, p.root[0]), ry = offset(m, 1, y, p.root[1]);
    if (std::abs(rx) > p.reach || std::abs(ry) > p.reach) return 0.0;
    // Stem: a cylinder about the meandering axis, ending at the head.
    const double sx = offset(m, 0, x, s.axis[0]), sy = offset(m, 1, y, s.axis[1]);
    const double stem = std::max(std::sqrt(sx * sx + sy * sy) - s.radius, s.zeta - p.headHeight);
    // Cap: an oblate ellipsoid (distance bound k0 (k0 - 1) / k1).
    const double hx = offset(m, 0, x, s.head[0]), hy = offset(m, 1, y, s.head[1]);
    const double dh = std::sqrt(hx * hx + hy * hy), dz = s.zeta - p.headHeight;
    const double R = p.headRadius, H = p.headHalfHeight;
    const double k0 = std::sqrt((dh / R) * (dh / R) + (dz / H) * (dz / H));
    const double k1 = std::sqrt((dh / (R * R)) * (dh / (R * R)) + (dz / (H * H)) * (dz / (H * H)));
    const double cap = k1 > 0 ? k0 * (k0 - 1.0) / k1 : -H;
    // Rim: the cap's edge rolled down into a torus, the mushroom's skirt.
    const double tr = dh - 0.85 * R, tz = s.zeta - (p.headHeight - 0.45 * H);
    const double rim = std::sqrt(tr * tr + tz * tz) - 0.5 * H;
    const double d = std::min({stem, cap, rim});
    if (d > kCutoff * m.width) return 0.0;
    return s.excess * 0.5 * (1.0 - std::tanh(d / m.width));
}

double interior(double fa, double fb, double ga, double gb, double z) {
    const double sz = 4.0 * z * (1.0 - z);  // vanishes exactly on both walls
    return kModeA * fa * ga * sz + kModeB * fb * gb * sz;
}

}  // namespace

ConvectionModel convectionModel(std::array<int, 3> dims, const ConvectionOptions& o) {
    for (int a = 0; a < 3; ++a)
        if (dims[a] < 1) throw InputError("convection: size " + std::to_string(dims[a]) + " along " + char('x' + a) + " is not positive");
    if (dims[2] < 3) throw InputError("convection: z is the vertical and needs at least 3 points (got " + std::to_string(dims[2]) + ")");
    if (!(o.edgeWidth > 0) || !std::isfinite(o.edgeWidth)) throw InputError("convection: the edge width must be a positive number of grid spacings");
    if (!(o.plumeDensity >= 0) || o.plumeDensity > 1000) throw InputError("convection: the plume density must be in 0..1000 per unit area");
    ConvectionModel m;
    m.dims = dims;
    m.periodic = o.periodic;
    m.spacing = 1.0 / (dims[2] - 1);
    m.width = o.edgeWidth * m.spacing;
    for (int a = 0; a < 2; ++a) m.period[a] = (o.periodic ? dims[a] : dims[a] - 1) * m.spacing;

    Draw draw(o.seed);
    for (double& ph : m.interiorPhase) ph = draw(0, 2 * kPi);
    // A flat axis (one sample) counts as one plume spacing wide.
    double area = 1.0;
    for (int a = 0; a < 2; ++a)
        area *= dims[a] > 1 ? m.period[a] : (o.plumeDensity > 0 ? 1.0 / std::sqrt(o.plumeDensity) : 0.0);
    const int perWall = o.plumeDensity > 0 ? std::max(1, int(std::lround(o.plumeDensity * area))) : 0;
    for (int n = 0; n < 2 * perWall; ++n) {
        Plume p;
        p.hot = n < perWall;
        for (int a = 0; a < 2; ++a) {
            const double margin = o.periodic ? 0.0 : std::min(0.06, 0.25 * m.period[a]);
            p.root[a] = dims[a] > 1 ? draw(margin, m.period[a] - margin) : 0.0;
        }
        p.headHeight = draw(0.25, 0.8);
        p.stemRadius = draw(0.010, 0.018);
        p.headRadius = p.stemRadius * draw(3.0, 4.5);
        p.headHalfHeight = p.headRadius * draw(0.45, 0.6);
        p.strength = draw(0.25, 0.4);
        for (int a = 0; a < 2; ++a) {
            p.meanderAmplitude[a] = dims[a] > 1 ? draw(-0.03, 0.03) : 0.0;
            p.meanderPhase[a] = draw(0, 2 * kPi);
        }
        p.meanderWavelength = draw(0.5, 1.0);
        const double drift = 2.0 * std::max(std::abs(p.meanderAmplitude[0]), std::abs(p.meanderAmplitude[1]));
        p.reach = std::max(3.0 * p.stemRadius, 1.1 * p.headRadius) + drift + kCutoff * m.width;
        m.plumes.push_back(p);
    }
    return m;
}

double convectionTemperature(const ConvectionModel& m, std::array<double, 3> p) {
    double hot = 0.0, cold = 0.0;
    for (const Plume& pl : m.plumes) {
        const double v = plumeValue(m, pl, plumeSlice(m, pl, p[2]), p[0], p[1]);
        (pl.hot ? hot : cold) = std::max(pl.hot ? hot : cold, v);
    }
    const double in = interior(modeX(m, 0, p[0]), modeX(m, 1, p[0]), modeY(m, 0, p[1]), modeY(m, 1, p[1]), p[2]);
    return baseProfile(p[2], m.width) + in + hot - cold;
}

AnalyticSample convectionSample(std::array<int, 3> dims, const ConvectionOptions& options) {
    const ConvectionModel m = convectionModel(dims, options);
    AnalyticSample s;
    s.name = "temperature";
    s.dims = dims;
    s.spacing = {m.spacing, m.spacing, m.spacing};
    for (int a = 0; a < 2; ++a) s.periodic[std::size_t(a)] = options.periodic && dims[std::size_t(a)] > 1;
    s.value = [m](double x, double y, double z) { return convectionTemperature(m, {x, y, z}); };
    return s;
}

Volume convection(std::array<int, 3> dims, const ConvectionOptions& options) {
    const ConvectionModel m = convectionModel(dims, options);
    Volume v = detail::makeGrid("convection", dims, 1.0, false);
    // makeGrid spaces the longest axis over the edge; convection spaces z.
    v.spacing = {m.spacing, m.spacing, m.spacing};
    v.name = "temperature";
    const int nx = dims[0], ny = dims[1];
    const double h = m.spacing;
    std::vector<double> fa(static_cast<std::size_t>(nx)), fb(fa), ga(static_cast<std::size_t>(ny)), gb(ga);
    for (int i = 0; i < nx; ++i) fa[std::size_t(i)] = modeX(m, 0, i * h), fb[std::size_t(i)] = modeX(m, 1, i * h);
    for (int j = 0; j < ny; ++j) ga[std::size_t(j)] = modeY(m, 0, j * h), gb[std::size_t(j)] = modeY(m, 1, j * h);

    // One slice per task: each plume adds its reach box, a max per point
    // (order-free, so the result does not depend on the plume order either).
    parallelForRange(0, dims[2], [&](std::int64_t k0, std::int64_t k1) {
      std::vector<double> hot(std::size_t(nx) * ny), cold(std::size_t(nx) * ny);
      for (std::int64_t k = k0; k < k1; ++k) {
        const double z = double(k) * h;
        std::fill(hot.begin(), hot.end(), 0.0);
        std::fill(cold.begin(), cold.end(), 0.0);
        for (const Plume& pl : m.plumes) {
            const PlumeSlice s = plumeSlice(m, pl, z);
            if (!s.active) continue;
            std::vector<double>& acc = pl.hot ? hot : cold;
            std::array<int, 2> lo{}, hi{};
            for (int a = 0; a < 2; ++a) {
                // One extra sample each side; plumeValue has the last word.
                lo[a] = int(std::floor((pl.root[a] - pl.reach) / h)) - 1;
                hi[a] = int(std::ceil((pl.root[a] + pl.reach) / h)) + 1;
                if (!(m.periodic && dims[a] > 1) || hi[a] - lo[a] + 1 >= dims[a]) {
                    if (m.periodic && dims[a] > 1) lo[a] = 0, hi[a] = dims[a] - 1;
                    lo[a] = std::max(lo[a], 0);
                    hi[a] = std::min(hi[a], dims[a] - 1);
                }
            }
            for (int jj = lo[1]; jj <= hi[1]; ++jj) {
                const int j = ((jj % ny) + ny) % ny;
                for (int ii = lo[0]; ii <= hi[0]; ++ii) {
                    const int i = ((ii % nx) + nx) % nx;
                    const double val = plumeValue(m, pl, s, i * h, j * h);
                    double& slot = acc[std::size_t(i) + std::size_t(nx) * j];
                    slot = std::max(slot, val);
                }
            }
        }
        const double base = baseProfile(z, m.width);
        double* out = v.values.data() + std::size_t(k) * nx * ny;
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) {
                const std::size_t t = std::size_t(i) + std::size_t(nx) * j;
                const double in = interior(fa[std::size_t(i)], fb[std::size_t(i)], ga[std::size_t(j)], gb[std::size_t(j)], z);
                out[t] = base + in + hot[t] - cold[t];
            }
      }
    });
    return v;
}

}  // namespace wavamr::samples
