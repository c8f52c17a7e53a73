// Encodes a smooth field with the installed wavelet core and checks the
// point-wise bound of docs/algorithms.md (max |u - u_eps| <= 5 eps ||u||,
// max norm) against the closed form, and that thresholding kept fewer points
// than the grid has. Exit 0 when both hold.
#include <cmath>
#include <cstdio>
#include <vector>

#include <wavamr/wavelet/field.h>
#include <wavamr/wavelet/threshold.h>

int main() {
    const int n = 33;
    std::vector<double> u(std::size_t(n) * n * n);
    double norm = 0;
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                const double x = i / double(n - 1) - 0.5, y = j / double(n - 1) - 0.4, z = k / double(n - 1) - 0.6;
                const double v = std::exp(-30 * (x * x + y * y + z * z));
                u[std::size_t(i) + std::size_t(n) * (std::size_t(j) + std::size_t(n) * std::size_t(k))] = v;
                norm = std::max(norm, std::fabs(v));
            }
    wavamr::EncodeOptions options;
    options.eps = 1e-3;
    const wavamr::WaveletField field = wavamr::encode(u.data(), {n, n, n}, options);
    std::array<int, 3> shape{};
    const std::vector<double> back = wavamr::decode(field, -1, &shape);
    if (shape[0] != n || shape[1] != n || shape[2] != n || back.size() != u.size()) {
        std::printf("decode gave %d x %d x %d\n", shape[0], shape[1], shape[2]);
        return 1;
    }
    double err = 0;
    for (std::size_t p = 0; p < u.size(); ++p) err = std::max(err, std::fabs(back[p] - u[p]));
    const long long kept = (long long)field.keptCount();
    std::printf("kept %lld of %zu points, max error %.3g (bound %.3g)\n", kept, u.size(), err, 5 * options.eps * norm);
    return err <= 5 * options.eps * norm && kept < (long long)u.size() ? 0 : 1;
}
