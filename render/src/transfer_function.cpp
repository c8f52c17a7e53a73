#include "wavamr/render/transfer_function.h"

#include <algorithm>
#include <cmath>
#include <sys/stat.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "wavamr/error.h"

namespace wavamr {

namespace {

/// Piecewise-linear interpolation through points (x, values...), clamped.
template <std::size_t N>
std::array<double, N> lerpPoints(const std::vector<std::array<double, N>>& pts, double v) {
    if (v <= pts.front()[0]) return pts.front();
    if (v >= pts.back()[0]) return pts.back();
    // First point with x > v; v lies in [x_{i-1}, x_i).
    const auto it = std::upper_bound(pts.begin(), pts.end(), v,
                                     [](double value, const std::array<double, N>& p) { return value < p[0]; });
    const auto& b = *it;
    const auto& a = *(it - 1);
    const double span = b[0] - a[0];
    const double t = span > 0 ? (v - a[0]) / span : 1.0;
    std::array<double, N> out{};
    out[0] = v;
    for (std::size_t c = 1; c < N; ++c) out[c] = a[c] + t * (b[c] - a[c]);
    return out;
}

struct ColorMap {
    const char* name;
    std::vector<std::array<double, 4>> points;  ///< x in [0, 1]
};

// Key colours of common maps, sampled at a few positions (linear in between).
const std::vector<ColorMap>& colorMaps() {
    static const std::vector<ColorMap> maps = {
        {"grayscale", {{0, 0, 0, 0}, {1, 1, 1, 1}}},
        {"viridis",
         {{0.00, 0.267, 0.005, 0.329},
          {0.25, 0.229, 0.322, 0.546},
          {0.50, 0.128, 0.567, 0.551},
          {0.75, 0.369, 0.789, 0.383},
          {1.00, 0.993, 0.906, 0.144}}},
        {"coolwarm", {{0.0, 0.230, 0.299, 0.754}, {0.5, 0.865, 0.865, 0.865}, {1.0, 0.706, 0.016, 0.150}}},
        {"hot", {{0.0, 0, 0, 0}, {0.375, 1, 0, 0}, {0.75, 1, 1, 0}, {1.0, 1, 1, 1}}},
        {"rainbow", {{0.0, 0, 0, 1}, {0.25, 0, 1, 1}, {0.5, 0, 1, 0}, {0.75, 1, 1, 0}, {1.0, 1, 0, 0}}},
    };
    return maps;
}

struct Ramp {
    const char* name;
    std::vector<std::array<double, 2>> points;  ///< x in [0, 1], a in [0, 1]
};

const std::vector<Ramp>& ramps() {
    static const std::vector<Ramp> r = [] {
        std::vector<Ramp> v = {
            {"linear", {{0, 0}, {1, 1}}},
            {"quadratic", {}},
            {"constant", {{0, 1}, {1, 1}}},
            {"tent", {{0, 0}, {0.5, 1}, {1, 0}}},
            {"step", {{0, 0}, {0.45, 0}, {0.55, 1}, {1, 1}}},
        };
        for (int i = 0; i <= 16; ++i) v[1].points.push_back({i / 16.0, (i / 16.0) * (i / 16.0)});
        return v;
    }();
    return r;
}

std::string str(double v) {
    std::ostringstream o;
    o << v;
    return o.str();
}

[[noreturn]] void fail(const std::string& source, const std::string& what) {
    throw InputError(fileMessage(source, "transfer function: " + what));
}

double number(const nlohmann::json& j, const std::string& source, const std::string& where) {
    if (!j.is_number()) fail(source, where + " is not a number");
    const double v = j.get<double>();
    if (!std::isfinite(v)) fail(source, where + " is not finite");
    return v;
}

}  // namespace

Rgb parseRgb(const std::string& s) {
    std::vector<double> v;
    std::stringstream ss(s);
    std::string tok;
    while (std::getline(ss, tok, ',')) {
        char* end = nullptr;
        const double x = std::strtod(tok.c_str(), &end);
        if (tok.empty() || *end != '\0' || !std::isfinite(x) || x < 0)
            throw InputError("--background: '" + s + "' is not R,G,B with components in [0, 1]");
        v.push_back(x);
    }
    if (v.size() != 3) throw InputError("--background: '" + s + "' is not R,G,B with components in [0, 1]");
    const double m = std::max({v[0], v[1], v[2]});
    const double scale = m > 1.0 ? 255.0 : 1.0;
    if (m > 255.0) throw InputError("--background: '" + s + "' has a component above 255");
    return {v[0] / scale, v[1] / scale, v[2] / scale};
}

Rgb TransferFunction::color(double v) const {
    const auto c = lerpPoints(colors, v);
    return {c[1], c[2], c[3]};
}

double TransferFunction::extinction(double v) const { return lerpPoints(opacity, v)[1]; }

double TransferFunction::maxExtinction() const {
    double m = 0;
    for (const auto& p : opacity) m = std::max(m, p[1]);
    return m;
}

void TransferLookup::Curve::build(std::vector<double> xs, std::vector<double> ys, int d) {
    x = std::move(xs);
    y = std::move(ys);
    dims = d;
    const std::size_t n = x.size();
    const int buckets = int(std::max<std::size_t>(1, 4 * n));
    x0 = x.front();
    const double span = x.back() - x.front();
    inv = span > 0 ? buckets / span : 0.0;
    bucket.assign(std::size_t(buckets) + 1, 0);
    // bucket[b]: the last segment start i with x[i] <= the bucket's left edge.
    std::size_t i = 0;
    for (int b = 0; b <= buckets; ++b) {
        const double edge = x0 + (span > 0 ? b / inv : 0.0);
        while (i + 1 < n && x[i + 1] <= edge) ++i;
        bucket[std::size_t(b)] = int(i);
    }
}

TransferLookup::TransferLookup(const TransferFunction& tf) {
    std::vector<double> xs, ys;
    for (const auto& c : tf.colors) {
        xs.push_back(c[0]);
        ys.insert(ys.end(), {c[1], c[2], c[3]});
    }
    color_.build(xs, ys, 3);
    xs.clear();
    ys.clear();
    for (const auto& p : tf.opacity) {
        xs.push_back(p[0]);
        ys.push_back(p[1]);
    }
    opacity_.build(xs, ys, 1);
    // Zero intervals: below the first point if its extinction is 0, between
    // consecutive points that are both 0, above the last point; merged.
    auto add = [&](double a, double b) {
        if (!zero_.empty() && zero_.back()[1] >= a) zero_.back()[1] = std::max(zero_.back()[1], b);
        else zero_.push_back({a, b});
    };
    const std::size_t n = xs.size();
    if (n > 0 && ys[0] == 0.0) add(-INFINITY, xs[0]);
    for (std::size_t i = 0; i + 1 < n; ++i)
        if (ys[i] == 0.0 && ys[i + 1] == 0.0 && xs[i + 1] > xs[i]) add(xs[i], xs[i + 1]);
    if (n > 0 && ys[n - 1] == 0.0) add(xs[n - 1], INFINITY);
}

void TransferLookup::evaluate(double v, Rgb& color, double& extinction) const {
    double c[3];
    color_.eval(v, c);
    color = {c[0], c[1], c[2]};
    opacity_.eval(v, &extinction);
}



void validate(const TransferFunction& tf, const std::string& source) {
    if (!(std::isfinite(tf.lo) && std::isfinite(tf.hi) && tf.lo <= tf.hi)) fail(source, "range must be [lo, hi] with lo <= hi");
    if (tf.colors.empty()) fail(source, "no colour points");
    if (tf.opacity.empty()) fail(source, "no opacity points");
    const double tol = 1e-12 * std::max({1.0, std::abs(tf.lo), std::abs(tf.hi)});
    auto checkX = [&](double x, double prev, std::size_t i, const char* what) {
        if (!std::isfinite(x)) fail(source, std::string(what) + " point " + std::to_string(i) + ": x is not finite");
        if (x < tf.lo - tol || x > tf.hi + tol)
            fail(source, std::string(what) + " point " + std::to_string(i) + ": x = " + str(x) + " is outside the range [" +
                             str(tf.lo) + ", " + str(tf.hi) + "]");
        if (i > 0 && x < prev) fail(source, std::string(what) + " points are not sorted by x (point " + std::to_string(i) + ")");
    };
    for (std::size_t i = 0; i < tf.colors.size(); ++i) {
        const auto& c = tf.colors[i];
        checkX(c[0], i ? tf.colors[i - 1][0] : 0, i, "colour");
        for (int k = 1; k <= 3; ++k)
            if (!(c[std::size_t(k)] >= 0 && c[std::size_t(k)] <= 1))
                fail(source, "colour point " + std::to_string(i) + ": r, g, b must be in [0, 1]");
    }
    for (std::size_t i = 0; i < tf.opacity.size(); ++i) {
        const auto& p = tf.opacity[i];
        checkX(p[0], i ? tf.opacity[i - 1][0] : 0, i, "opacity");
        if (!(p[1] >= 0 && std::isfinite(p[1])))
            fail(source, "opacity point " + std::to_string(i) + ": extinction must be a finite number >= 0");
    }
}

TransferFunction parseTransferFunction(const std::string& text, const std::string& source) {
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {
        fail(source, std::string("not valid JSON: ") + e.what());
    }
    if (!j.is_object()) fail(source, "expected a JSON object with \"colors\" and \"opacity\"");
    for (auto it = j.begin(); it != j.end(); ++it)
        if (it.key() != "range" && it.key() != "colors" && it.key() != "opacity")
            fail(source, "unknown key \"" + it.key() + "\" (expected range, colors, opacity)");
    TransferFunction tf;
    auto points = [&](const char* key, std::size_t width) {
        if (!j.contains(key)) fail(source, std::string("missing \"") + key + "\"");
        const auto& a = j[key];
        if (!a.is_array() || a.empty()) fail(source, std::string("\"") + key + "\" must be a non-empty array");
        for (std::size_t i = 0; i < a.size(); ++i)
            if (!a[i].is_array() || a[i].size() != width)
                fail(source, std::string("\"") + key + "\" entry " + std::to_string(i) + " must be an array of " +
                                 std::to_string(width) + " numbers");
        return a;
    };
    const auto& colors = points("colors", 4);
    for (std::size_t i = 0; i < colors.size(); ++i) {
        std::array<double, 4> c{};
        for (std::size_t k = 0; k < 4; ++k) c[k] = number(colors[i][k], source, "colors[" + std::to_string(i) + "]");
        tf.colors.push_back(c);
    }
    const auto& op = points("opacity", 2);
    for (std::size_t i = 0; i < op.size(); ++i)
        tf.opacity.push_back({number(op[i][0], source, "opacity[" + std::to_string(i) + "]"),
                              number(op[i][1], source, "opacity[" + std::to_string(i) + "]")});
    if (j.contains("range")) {
        const auto& r = j["range"];
        if (!r.is_array() || r.size() != 2) fail(source, "\"range\" must be [lo, hi]");
        tf.lo = number(r[0], source, "range[0]");
        tf.hi = number(r[1], source, "range[1]");
        if (!(tf.lo < tf.hi)) fail(source, "\"range\" must have lo < hi");
    } else {
        tf.lo = INFINITY;
        tf.hi = -INFINITY;
        for (const auto& c : tf.colors) tf.lo = std::min(tf.lo, c[0]), tf.hi = std::max(tf.hi, c[0]);
        for (const auto& p : tf.opacity) tf.lo = std::min(tf.lo, p[0]), tf.hi = std::max(tf.hi, p[0]);
    }
    validate(tf, source);
    return tf;
}

TransferFunction readTransferFunction(const std::string& path) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) throw InputError(fileMessage(path, "cannot open the transfer-function file (missing)"));
    if (!S_ISREG(st.st_mode)) throw InputError(fileMessage(path, "not a regular file"));  // a FIFO would block
    if (st.st_size > (1 << 24)) throw InputError(fileMessage(path, "a transfer-function file of more than 16 MiB"));
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(fileMessage(path, "cannot open the transfer-function file"));
    std::stringstream ss;
    ss << in.rdbuf();
    return parseTransferFunction(ss.str(), path);
}

std::string transferFunctionJson(const TransferFunction& tf) {
    nlohmann::json j;
    j["range"] = {tf.lo, tf.hi};
    j["colors"] = tf.colors;
    j["opacity"] = tf.opacity;
    return j.dump();
}

std::vector<std::string> colorMapNames() {
    std::vector<std::string> n;
    for (const auto& m : colorMaps()) n.push_back(m.name);
    return n;
}

std::vector<std::string> opacityRampNames() {
    std::vector<std::string> n;
    for (const auto& r : ramps()) n.push_back(r.name);
    return n;
}

TransferFunction presetTransferFunction(const std::string& name, double lo, double hi, double maxExtinction) {
    if (!(std::isfinite(lo) && std::isfinite(hi) && lo < hi)) throw InputError("transfer function range must have lo < hi");
    if (!(maxExtinction >= 0 && std::isfinite(maxExtinction))) throw InputError("extinction must be a finite number >= 0");
    const auto colon = name.find(':');
    const std::string mapName = name.substr(0, colon);
    const std::string rampName = colon == std::string::npos ? "linear" : name.substr(colon + 1);
    const ColorMap* map = nullptr;
    for (const auto& m : colorMaps())
        if (mapName == m.name) map = &m;
    const Ramp* ramp = nullptr;
    for (const auto& r : ramps())
        if (rampName == r.name) ramp = &r;
    auto join = [](const std::vector<std::string>& v) {
        std::string s;
        for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
        return s;
    };
    if (!map) throw InputError("--tf: unknown colour map '" + mapName + "' (presets: " + join(colorMapNames()) + "; or a .json file)");
    if (!ramp) throw InputError("--tf: unknown opacity ramp '" + rampName + "' (ramps: " + join(opacityRampNames()) + ")");
    TransferFunction tf;
    tf.lo = lo;
    tf.hi = hi;
    for (const auto& p : map->points) tf.colors.push_back({lo + p[0] * (hi - lo), p[1], p[2], p[3]});
    for (const auto& p : ramp->points) tf.opacity.push_back({lo + p[0] * (hi - lo), p[1] * maxExtinction});
    return tf;
}

}  // namespace wavamr
