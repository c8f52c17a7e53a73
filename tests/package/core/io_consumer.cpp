// Writes a field to a *.wlt.h5 with the installed wavamr::io and reads it
// back: the field read equals the one written up to the file's quantisation
// (its values decode within the point-wise bound of the field itself).
// Exit 0 when the round trip holds.
#include <cmath>
#include <cstdio>
#include <vector>

#include <wavamr/io/wavelet_file.h>
#include <wavamr/wavelet/field.h>
#include <wavamr/wavelet/threshold.h>

int main(int argc, char** argv) {
    if (argc != 2) return 2;
    const int n = 17;
    std::vector<double> u(std::size_t(n) * n * n);
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i)
                u[std::size_t(i) + std::size_t(n) * (std::size_t(j) + std::size_t(n) * std::size_t(k))] =
                    std::sin(0.3 * i) * std::cos(0.2 * j) + 0.1 * k;
    wavamr::EncodeOptions options;
    options.eps = 1e-3;
    const wavamr::WaveletField field = wavamr::encode(u.data(), {n, n, n}, options);
    wavamr::writeWaveletFile(argv[1], field);
    const wavamr::WaveletField back = wavamr::readWaveletFile(argv[1]);
    const std::vector<double> a = wavamr::decode(field), b = wavamr::decode(back);
    double diff = 0, norm = 0;
    for (std::size_t p = 0; p < a.size(); ++p) {
        diff = std::max(diff, std::fabs(a[p] - b[p]));
        norm = std::max(norm, std::fabs(u[p]));
    }
    std::printf("read %lld kept points back (wrote %lld), max difference %.3g (bound %.3g)\n", (long long)back.keptCount(),
                (long long)field.keptCount(), diff, 5 * options.eps * norm);
    return a.size() == b.size() && back.keptCount() == field.keptCount() && diff <= 5 * options.eps * norm ? 0 : 1;
}
