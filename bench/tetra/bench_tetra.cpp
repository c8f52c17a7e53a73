// Mesh-stage benchmark of the tetrahedral cell kinds, in one process: the
// tree, node set and node values are built once, then each kind's mesh is
// built --repeat times; the least wall time is reported (the machine may be
// shared), as JSON on stdout. Ratios to the six-tetra split are taken here.
// usage: bench_tetra FIELD.wlt.h5 [--eps E] [--repeat N] [--threads T]
#include <tbb/global_control.h>

#include <chrono>
#include <cstdlib>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "wavamr/amr/complete.h"
#include "wavamr/amr/evaluate.h"
#include "wavamr/amr/mesh.h"
#include "wavamr/amr/nodes.h"
#include "wavamr/io/wavelet_file.h"
#include "wavamr/tetra/conforming.h"
#include "wavamr/tetra/delaunay.h"
#include "wavamr/wavelet/threshold.h"

using namespace wavamr;

namespace {
double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }
}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) {
        std::cerr << "usage: bench_tetra FIELD.wlt.h5 [--eps E] [--repeat N] [--threads T]\n";
        return 2;
    }
    double eps = 0;
    int repeat = 5, threads = 0;
    for (int i = 2; i + 1 < argc; i += 2) {
        const std::string k = argv[i];
        if (k == "--eps") eps = std::atof(argv[i + 1]);
        else if (k == "--repeat") repeat = std::atoi(argv[i + 1]);
        else if (k == "--threads") threads = std::atoi(argv[i + 1]);
    }
    std::unique_ptr<tbb::global_control> gc;
    if (threads > 0) gc = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
    WaveletField field = readWaveletFile(argv[1]);
    if (eps > field.eps) field = rethreshold(field, eps);
    const AmrTree tree = completeByBisection(field);
    const AmrNodes nodes = amrNodes(tree);
    const std::vector<double> values = nodeValues(nodes, field);
    nlohmann::json out = {{"field", argv[1]}, {"eps", field.eps}, {"leaves", tree.leafCount()}, {"nodes", nodes.count()},
                          {"repeat", repeat}, {"threads", threads}};
    auto time = [&](const char* name, auto build) {
        double best = 1e300;
        std::int64_t cells = 0;
        for (int r = 0; r < repeat; ++r) {
            std::vector<double> v = values;  // copied outside the timing
            const double t0 = now();
            const CellMesh m = build(std::move(v));
            best = std::min(best, now() - t0);
            cells = m.cellCount();
        }
        out[name] = {{"seconds", best}, {"cells", cells}};
    };
    time("tetra", [&](std::vector<double> v) {
        MeshOptions o;
        o.cells = LeafCells::SixTetra;
        return buildCellMesh(tree, nodes, std::move(v), field, o);
    });
    time("conforming", [&](std::vector<double> v) { return buildConformingMesh(tree, nodes, std::move(v), field); });
    if (delaunayAvailable()) time("delaunay", [&](std::vector<double> v) { return buildDelaunayMesh(nodes, std::move(v), field); });
    const double six = out["tetra"]["seconds"].get<double>();
    for (const char* k : {"conforming", "delaunay"})
        if (out.contains(k)) out[k]["over_six"] = out[k]["seconds"].get<double>() / six;
    std::cout << out.dump() << std::endl;
    return 0;
}
