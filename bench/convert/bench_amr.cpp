// Stage timings of the AMR pipeline on a wavelet file: completion, node set,
// node values by the three strategies (point-wise finest level, dense compact
// levels, and the simple decode() of the whole grid then a gather), and the
// six-tetra mesh; best of R runs, with each stage's peak resident memory (the
// high-water mark is reset before it). Prints one JSON object.
// Usage: bench_amr F.wlt.h5 [--repeat R]
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "wavamr/amr/complete.h"
#include "wavamr/amr/evaluate.h"
#include "wavamr/amr/mesh.h"
#include "wavamr/io/wavelet_file.h"

using namespace wavamr;

namespace {
long long status(const char* key) {
    std::ifstream f("/proc/self/status");
    std::string line;
    while (std::getline(f, line))
        if (line.rfind(key, 0) == 0) return std::atoll(line.c_str() + std::strlen(key)) * 1024LL;
    return 0;
}
void resetPeak() {
    if (FILE* f = std::fopen("/proc/self/clear_refs", "w")) {
        std::fputs("5", f);
        std::fclose(f);
    }
}
/// Best wall time of @p repeat runs of @p f, and the peak RSS above the start.
nlohmann::json measure(int repeat, const std::function<void()>& f) {
    double best = 1e300;
    long long extra = 0;
    for (int r = 0; r < repeat; ++r) {
        resetPeak();
        const long long before = status("VmRSS:");
        const auto t0 = std::chrono::steady_clock::now();
        f();
        best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        extra = std::max(extra, status("VmHWM:") - before);
    }
    return {{"seconds", best}, {"peak_extra_bytes", extra}};
}
}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) {
        std::cerr << "usage: bench_amr F.wlt.h5 [--repeat R]\n";
        return 2;
    }
    int repeat = 3;
    for (int i = 2; i + 1 < argc; i += 2)
        if (!std::strcmp(argv[i], "--repeat")) repeat = std::atoi(argv[i + 1]);
    const WaveletField f = readWaveletFile(argv[1]);
    nlohmann::json j;
    j["input"] = argv[1];
    j["grid"] = f.grid.describe();
    j["sigma"] = f.sigma();
    AmrTree tree;
    j["complete"] = measure(repeat, [&] { tree = completeByBisection(f); });
    AmrNodes nodes;
    j["nodes"] = measure(repeat, [&] { nodes = amrNodes(tree); });
    j["leaves"] = tree.leafCount();
    j["amr_nodes"] = nodes.count();
    std::vector<double> a, b, c;
    NodeValueOptions pw, dense;
    pw.finest = NodeValueOptions::Finest::PointWise;
    dense.finest = NodeValueOptions::Finest::Dense;
    j["values_auto"] = measure(repeat, [&] { a = nodeValues(nodes, f); });
    j["values_pointwise"] = measure(repeat, [&] { a = nodeValues(nodes, f, pw); });
    j["values_dense_levels"] = measure(repeat, [&] { b = nodeValues(nodes, f, dense); });
    j["values_decode_gather"] = measure(repeat, [&] {
        std::array<int, 3> shape{};
        const std::vector<double> u = decode(f, -1, &shape);
        c.resize(std::size_t(nodes.count()));
        for (std::int64_t n = 0; n < nodes.count(); ++n) {
            std::array<int, 3> p = nodes.coord(n);
            for (int ax = 0; ax < 3; ++ax)
                if (f.grid.axis(ax).periodic) p[ax] %= shape[ax];  // the duplicate plane
            c[std::size_t(n)] = u[std::size_t(p[0] + std::int64_t(shape[0]) * (p[1] + std::int64_t(shape[1]) * p[2]))];
        }
    });
    double diff = 0;
    for (std::size_t n = 0; n < a.size(); ++n) diff = std::max({diff, std::abs(a[n] - b[n]), std::abs(a[n] - c[n])});
    j["values_max_difference"] = diff;
    MeshOptions mo;
    mo.cells = LeafCells::SixTetra;
    std::int64_t cells = 0;
    j["mesh_tetra"] = measure(repeat, [&] { cells = buildCellMesh(tree, nodes, a, f, mo).cellCount(); });
    j["cells"] = cells;
    std::cout << j.dump() << std::endl;
    return 0;
}
