#pragma once
#include <array>
#include <cmath>
#include <functional>
#include <vector>

// Samples f(x, y, z) on an nx*ny*nz grid, x fastest.
inline std::vector<double> sampleGrid(std::array<int, 3> n, const std::function<double(double, double, double)>& f) {
    std::vector<double> v(std::size_t(n[0]) * n[1] * n[2]);
    std::size_t t = 0;
    for (int k = 0; k < n[2]; ++k)
        for (int j = 0; j < n[1]; ++j)
            for (int i = 0; i < n[0]; ++i) v[t++] = f(i, j, k);
    return v;
}

inline double maxAbsDiff(const std::vector<double>& a, const std::vector<double>& b) {
    double m = 0;
    for (std::size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
    return m;
}
