// Stage timings of encode (pad, forward, threshold, pack, write) and decode
// (read, inverse) on a volume; prints one JSON object. Wall and CPU seconds,
// peak memory. Usage: bench_wavelet INPUT.npy [--eps E] [--order P] [--repeat R]
#include <sys/resource.h>

#include <chrono>
#include <cstring>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "wavamr/io/volume.h"
#include "wavamr/io/wavelet_file.h"
#include "wavamr/wavelet/threshold.h"
#include "wavamr/wavelet/transform.h"

using namespace wavamr;

namespace {
double cpuSeconds() {
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    return ru.ru_utime.tv_sec + ru.ru_stime.tv_sec + 1e-6 * (ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}
long long peakRss() {
    std::ifstream f("/proc/self/status");
    std::string line;
    while (std::getline(f, line))
        if (line.rfind("VmHWM:", 0) == 0) return std::atoll(line.c_str() + 6) * 1024LL;
    return 0;
}
struct Timer {
    std::chrono::steady_clock::time_point t = std::chrono::steady_clock::now();
    double c = cpuSeconds();
    nlohmann::json lap() {
        const auto now = std::chrono::steady_clock::now();
        const double cn = cpuSeconds();
        nlohmann::json j = {{"wall", std::chrono::duration<double>(now - t).count()}, {"cpu", cn - c}};
        t = now;
        c = cn;
        return j;
    }
};
}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) {
        std::cerr << "usage: bench_wavelet INPUT.npy [--eps E] [--order P] [--repeat R] [--out F.wlt.h5]\n";
        return 2;
    }
    double eps = 1e-2;
    int order = 4, repeat = 3;
    std::string out = "/tmp/bench_wavelet.wlt.h5";
    for (int i = 2; i + 1 < argc; i += 2) {
        if (!std::strcmp(argv[i], "--eps")) eps = std::atof(argv[i + 1]);
        else if (!std::strcmp(argv[i], "--order")) order = std::atoi(argv[i + 1]);
        else if (!std::strcmp(argv[i], "--repeat")) repeat = std::atoi(argv[i + 1]);
        else if (!std::strcmp(argv[i], "--out")) out = argv[i + 1];
    }
    const Volume v = readVolume(argv[1]);
    nlohmann::json runs = nlohmann::json::array();
    for (int r = 0; r < repeat; ++r) {
        nlohmann::json j;
        Timer t;
        EncodeOptions opt;
        opt.eps = eps;
        opt.order = order;
        GridHierarchy g(v.dims, opt.periodic, order);
        std::vector<double> padded = padVolume(g, v.values.data());
        j["pad"] = t.lap();
        std::vector<double> dense = forwardTransform(g, padded);
        j["forward"] = t.lap();
        const double norm = fieldNorm(v.values.data(), v.count(), opt.norm);
        std::vector<std::uint8_t> keep = keepMask(g, dense, eps * norm);
        j["threshold_closure"] = t.lap();
        WaveletField f = fieldFromDense(g, dense, keep);
        f.eps = eps;
        f.normValue = norm;
        j["pack"] = t.lap();
        writeWaveletFile(out, f);
        j["write"] = t.lap();
        WaveletField back = readWaveletFile(out);
        j["read"] = t.lap();
        std::vector<double> values = decode(back);
        j["inverse"] = t.lap();
        j["sigma"] = f.sigma();
        j["points"] = g.inputCount();
        runs.push_back(j);
    }
    // Best of the repeats per stage (the machine is shared and noisy).
    nlohmann::json best;
    for (const auto& stage : {"pad", "forward", "threshold_closure", "pack", "write", "read", "inverse"}) {
        double w = 1e30, c = 1e30;
        for (const auto& r : runs) {
            w = std::min(w, r[stage]["wall"].get<double>());
            c = std::min(c, r[stage]["cpu"].get<double>());
        }
        best[stage] = {{"wall", w}, {"cpu", c}};
    }
    const double n = double(v.count());
    const double encodeWall = best["pad"]["wall"].get<double>() + best["forward"]["wall"].get<double>() +
                              best["threshold_closure"]["wall"].get<double>() + best["pack"]["wall"].get<double>() +
                              best["write"]["wall"].get<double>();
    const double decodeWall = best["read"]["wall"].get<double>() + best["inverse"]["wall"].get<double>();
    nlohmann::json result = {{"input", argv[1]},
                             {"dims", v.dims},
                             {"eps", eps},
                             {"order", order},
                             {"sigma", runs[0]["sigma"]},
                             {"best_of", repeat},
                             {"stages", best},
                             {"encode_seconds", encodeWall},
                             {"encode_points_per_second", n / encodeWall},
                             {"forward_points_per_second", n / best["forward"]["wall"].get<double>()},
                             {"decode_seconds", decodeWall},
                             {"decode_points_per_second", n / decodeWall},
                             {"peak_rss_bytes", peakRss()}};
    std::cout << result.dump(2) << std::endl;
    return 0;
}
