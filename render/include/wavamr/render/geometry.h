#pragma once
/// @file geometry.h
/// Small vector, box and ray types of the ray caster (world coordinates).

#include <algorithm>
#include <cmath>

namespace wavamr {

/// A 3-vector of doubles.
struct Vec3 {
    double x = 0, y = 0, z = 0;
    double operator[](int a) const { return a == 0 ? x : (a == 1 ? y : z); }
    double& operator[](int a) { return a == 0 ? x : (a == 1 ? y : z); }
};
inline Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3 operator*(double s, Vec3 a) { return {s * a.x, s * a.y, s * a.z}; }
inline Vec3 operator*(Vec3 a, double s) { return s * a; }
inline double dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3 cross(Vec3 a, Vec3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
inline double norm(Vec3 a) { return std::sqrt(dot(a, a)); }
inline Vec3 normalized(Vec3 a) {
    const double n = norm(a);
    return n > 0 ? (1.0 / n) * a : a;
}

/// Axis-aligned box [lo, hi] in world coordinates.
struct WorldBox {
    Vec3 lo, hi;
    Vec3 centre() const { return 0.5 * (lo + hi); }
    Vec3 size() const { return hi - lo; }
    double largestSide() const { return std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z}); }
};

/// A ray origin + t * direction; direction is unit length for primary rays.
struct Ray {
    Vec3 origin, direction;
    Vec3 at(double t) const { return origin + t * direction; }
};

/// Parameter interval where @p ray is inside @p box (slab method).
/// @param[out] t0, t1 entry and exit; t0 > t1 when the ray misses.
inline void intersect(const Ray& ray, const WorldBox& box, double& t0, double& t1) {
    t0 = -INFINITY;
    t1 = INFINITY;
    for (int a = 0; a < 3; ++a) {
        const double o = ray.origin[a], d = ray.direction[a];
        if (d == 0.0) {
            if (o < box.lo[a] || o > box.hi[a]) {
                t0 = 1;
                t1 = 0;
                return;
            }
            continue;
        }
        double ta = (box.lo[a] - o) / d, tb = (box.hi[a] - o) / d;
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
    }
}

}  // namespace wavamr
