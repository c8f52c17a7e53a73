#include "wavamr/render/image_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "wavamr/error.h"

namespace wavamr {

namespace {

void checkSameSize(const PixelImage& a, const PixelImage& b) {
    if (a.width != b.width || a.height != b.height)
        throw InputError("images differ in size: " + std::to_string(a.width) + "x" + std::to_string(a.height) + " and " +
                         std::to_string(b.width) + "x" + std::to_string(b.height));
}

std::vector<double> luminance(const PixelImage& rgb) {
    const std::size_t n = std::size_t(rgb.width) * std::size_t(rgb.height);
    std::vector<double> y(n);
    for (std::size_t p = 0; p < n; ++p)
        y[p] = 0.299 * rgb.pixels[3 * p] + 0.587 * rgb.pixels[3 * p + 1] + 0.114 * rgb.pixels[3 * p + 2];
    return y;
}

/// 'Valid' separable filtering of a w x h image with the 1-D window g (size K).
std::vector<double> filterValid(const std::vector<double>& in, int w, int h, const std::vector<double>& g) {
    const int K = int(g.size());
    const int ow = w - K + 1, oh = h - K + 1;
    std::vector<double> rows(std::size_t(ow) * std::size_t(h));
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < ow; ++x) {
            double s = 0;
            for (int k = 0; k < K; ++k) s += g[std::size_t(k)] * in[std::size_t(y) * std::size_t(w) + std::size_t(x + k)];
            rows[std::size_t(y) * std::size_t(ow) + std::size_t(x)] = s;
        }
    std::vector<double> out(std::size_t(ow) * std::size_t(oh));
    for (int y = 0; y < oh; ++y)
        for (int x = 0; x < ow; ++x) {
            double s = 0;
            for (int k = 0; k < K; ++k) s += g[std::size_t(k)] * rows[std::size_t(y + k) * std::size_t(ow) + std::size_t(x)];
            out[std::size_t(y) * std::size_t(ow) + std::size_t(x)] = s;
        }
    return out;
}

}  // namespace

double ssimLuminance(const PixelImage& a8, const PixelImage& b8) {
    checkSameSize(a8, b8);
    constexpr int K = 11;
    constexpr double sigma = 1.5;
    if (a8.width < K || a8.height < K) return std::numeric_limits<double>::quiet_NaN();
    std::vector<double> g(K);
    double gs = 0;
    for (int k = 0; k < K; ++k) gs += g[std::size_t(k)] = std::exp(-double((k - K / 2) * (k - K / 2)) / (2 * sigma * sigma));
    for (double& v : g) v /= gs;  // the 2-D window g(i) g(j) then sums to 1
    const std::vector<double> x = luminance(toRgb(a8)), y = luminance(toRgb(b8));
    const int w = a8.width, h = a8.height;
    std::vector<double> xx(x.size()), yy(x.size()), xy(x.size());
    for (std::size_t p = 0; p < x.size(); ++p) {
        xx[p] = x[p] * x[p];
        yy[p] = y[p] * y[p];
        xy[p] = x[p] * y[p];
    }
    const auto mx = filterValid(x, w, h, g), my = filterValid(y, w, h, g);
    const auto sxx = filterValid(xx, w, h, g), syy = filterValid(yy, w, h, g), sxy = filterValid(xy, w, h, g);
    const double C1 = (0.01 * 255) * (0.01 * 255), C2 = (0.03 * 255) * (0.03 * 255);
    double sum = 0;
    for (std::size_t p = 0; p < mx.size(); ++p) {
        const double vx = sxx[p] - mx[p] * mx[p], vy = syy[p] - my[p] * my[p], cxy = sxy[p] - mx[p] * my[p];
        sum += ((2 * mx[p] * my[p] + C1) * (2 * cxy + C2)) / ((mx[p] * mx[p] + my[p] * my[p] + C1) * (vx + vy + C2));
    }
    return sum / double(mx.size());
}

ImageMetrics compareImages(const PixelImage& a8, const PixelImage& b8, const CompareOptions& options) {
    checkSameSize(a8, b8);
    const PixelImage a = toRgb(a8), b = toRgb(b8);
    ImageMetrics m;
    m.pixels = std::int64_t(a.width) * a.height;
    double sq = 0;
    int maxd = 0;
    for (std::int64_t p = 0; p < m.pixels; ++p) {
        int pmax = 0;
        for (int c = 0; c < 3; ++c) {
            const int d = std::abs(int(a.pixels[std::size_t(p * 3 + c)]) - int(b.pixels[std::size_t(p * 3 + c)]));
            sq += double(d) * d;
            pmax = std::max(pmax, d);
        }
        maxd = std::max(maxd, pmax);
        if (pmax > options.threshold) ++m.differingPixels;
    }
    m.rmse = m.pixels ? std::sqrt(sq / double(3 * m.pixels)) : 0.0;
    m.psnr = m.rmse > 0 ? 20.0 * std::log10(255.0 / m.rmse) : std::numeric_limits<double>::infinity();
    m.maxAbsDiff = maxd;
    m.differingShare = m.pixels ? double(m.differingPixels) / double(m.pixels) : 0.0;
    m.ssim = ssimLuminance(a, b);
    return m;
}

PixelImage differenceImage(const PixelImage& a8, const PixelImage& b8, double* scaleOut) {
    checkSameSize(a8, b8);
    const PixelImage a = toRgb(a8), b = toRgb(b8);
    const std::size_t n = std::size_t(a.width) * std::size_t(a.height);
    std::vector<int> d(n);
    int maxd = 0;
    for (std::size_t p = 0; p < n; ++p) {
        int m = 0;
        for (int c = 0; c < 3; ++c) m = std::max(m, std::abs(int(a.pixels[p * 3 + std::size_t(c)]) - int(b.pixels[p * 3 + std::size_t(c)])));
        d[p] = m;
        maxd = std::max(maxd, m);
    }
    const double scale = std::max(1, maxd);
    if (scaleOut) *scaleOut = scale;
    // black, blue, magenta, red, yellow, white at 0, 0.2, 0.4, 0.6, 0.8, 1
    static const double ramp[6][3] = {{0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0}, {1, 1, 0}, {1, 1, 1}};
    PixelImage out;
    out.width = a.width;
    out.height = a.height;
    out.channels = 3;
    out.pixels.resize(n * 3);
    for (std::size_t p = 0; p < n; ++p) {
        const double t = std::min(1.0, d[p] / scale) * 5.0;
        const int i = std::min(4, int(t));
        const double f = t - i;
        for (int c = 0; c < 3; ++c)
            out.pixels[p * 3 + std::size_t(c)] = std::uint8_t(std::lround(255.0 * (ramp[i][c] + f * (ramp[i + 1][c] - ramp[i][c]))));
    }
    return out;
}

}  // namespace wavamr
