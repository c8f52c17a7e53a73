#include "wavamr/pipeline/region.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "wavamr/error.h"

namespace wavamr {

namespace {
std::string number(double v) {
    // The shortest of %.15g and %.17g that reads back as v.
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.15g", v);
    if (std::strtod(buf, nullptr) != v) std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
}

/// World extent of axis a: [origin, origin + spacing * (nodes - 1)].
void axisExtent(const GridHierarchy& g, const std::array<double, 3>& origin, const std::array<double, 3>& spacing, int a,
                double& lo, double& hi) {
    const AxisLayout& ax = g.axis(a);
    const int last = ax.periodic ? ax.paddedSize : ax.size - 1;
    lo = origin[std::size_t(a)];
    hi = origin[std::size_t(a)] + spacing[std::size_t(a)] * double(last);
}
}  // namespace

Region parseRegion(const std::string& text) {
    std::vector<double> v;
    std::size_t pos = 0;
    while (pos <= text.size()) {
        const std::size_t comma = text.find(',', pos);
        const std::string tok = text.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
        char* end = nullptr;
        const double x = std::strtod(tok.c_str(), &end);
        if (tok.empty() || *end != '\0' || !std::isfinite(x))
            throw InputError("--region: '" + text + "' is not X0,X1,Y0,Y1,Z0,Z1 (world coordinates; 2-D: X0,X1,Y0,Y1)");
        v.push_back(x);
        if (comma == std::string::npos) break;
        pos = comma + 1;
    }
    if (v.size() != 4 && v.size() != 6)
        throw InputError("--region: '" + text + "' has " + std::to_string(v.size()) + " numbers; expected X0,X1,Y0,Y1,Z0,Z1 (or X0,X1,Y0,Y1 for 2-D)");
    Region r;
    r.hasZ = v.size() == 6;
    for (std::size_t a = 0; a < v.size() / 2; ++a) {
        r.lo[a] = v[2 * a];
        r.hi[a] = v[2 * a + 1];
        if (!(r.lo[a] < r.hi[a]))
            throw InputError("--region: " + std::string(1, "XYZ"[a]) + "0 = " + number(r.lo[a]) + " is not below " + std::string(1, "XYZ"[a]) +
                             "1 = " + number(r.hi[a]));
    }
    return r;
}

std::string regionText(const Region& r) {
    std::string s;
    for (int a = 0; a < (r.hasZ ? 3 : 2); ++a)
        s += (a ? "," : "") + number(r.lo[std::size_t(a)]) + "," + number(r.hi[std::size_t(a)]);
    return s;
}

FineRegion fineRegion(const Region& r, const GridHierarchy& g, const std::array<double, 3>& origin, const std::array<double, 3>& spacing) {
    FineRegion f;
    std::string domain;
    bool meets = true;
    for (int a = 0; a < 3; ++a) {
        const std::size_t A = std::size_t(a);
        double lo = 0, hi = 0;
        axisExtent(g, origin, spacing, a, lo, hi);
        if (g.axis(a).size <= 1 || (a == 2 && !r.hasZ)) {
            if (g.axis(a).size > 1)
                throw InputError("--region: '" + regionText(r) + "' gives no Z range for a 3-D input (give X0,X1,Y0,Y1,Z0,Z1)");
            f.lo[A] = 0;
            f.hi[A] = 0;
            continue;
        }
        domain += std::string(domain.empty() ? "" : ", ") + number(lo) + ".." + number(hi);
        const double s = spacing[A];
        f.lo[A] = (r.lo[A] - origin[A]) / s;
        f.hi[A] = (r.hi[A] - origin[A]) / s;
        if (s < 0) std::swap(f.lo[A], f.hi[A]);
        const AxisLayout& ax = g.axis(a);
        const double last = ax.periodic ? ax.paddedSize : ax.size - 1;
        meets = meets && f.lo[A] < last && f.hi[A] > 0;
    }
    if (!meets) throw InputError("--region: '" + regionText(r) + "' does not meet the domain (" + domain + ")");
    return f;
}

FineRegion fineRegion(const Region& r, const WaveletField& field) { return fineRegion(r, field.grid, field.origin, field.spacing); }

Region clippedDomain(const Region& r, const WaveletField& field) {
    Region out;
    out.hasZ = true;
    for (int a = 0; a < 3; ++a) {
        double lo = 0, hi = 0;
        axisExtent(field.grid, field.origin, field.spacing, a, lo, hi);
        if (field.grid.axis(a).size > 1 && (a < 2 || r.hasZ)) {
            lo = std::max(lo, r.lo[std::size_t(a)]);
            hi = std::min(hi, r.hi[std::size_t(a)]);
        }
        out.lo[std::size_t(a)] = lo;
        out.hi[std::size_t(a)] = hi;
    }
    return out;
}

}  // namespace wavamr
