#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "test_env.h"
#include "wavamr/error.h"
#include "wavamr/io/chombo.h"

using namespace wavamr;
namespace fs = std::filesystem;

namespace {
double f(double x, double y, double z) { return x + 2 * y + 3 * z + 0.5 * x * y; }

// Fills a level's boxes with f at cell centres (Fortran order per box).
void fill(ChomboLevel& L, int dim) {
    L.data.clear();
    for (const IndexBox& b : L.boxes)
        for (int k = b.lo[2]; k <= (dim == 3 ? b.hi[2] : b.lo[2]); ++k)
            for (int j = b.lo[1]; j <= b.hi[1]; ++j)
                for (int i = b.lo[0]; i <= b.hi[0]; ++i)
                    L.data.push_back(f((i + 0.5) * L.dx, (j + 0.5) * L.dx, dim == 3 ? (k + 0.5) * L.dx : 0.0));
}

std::string source() { return wavamr::test::sourceDir(); }
}  // namespace

TEST(Chombo, TwoLevelFileOpensInYtWithTheRightGridsParentsAndValues) {
    const fs::path dir = fs::temp_directory_path() / ("wavamr_chombo_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    for (int dim : {2, 3}) {
        ChomboFile cf;
        cf.spaceDim = dim;
        cf.components = {"u"};
        ChomboLevel l0, l1;
        l0.dx = 1.0 / 16;
        l0.probDomain = {{0, 0, 0}, {15, 15, dim == 3 ? 15 : 0}};
        l0.boxes = {l0.probDomain};
        l1.dx = 1.0 / 32;
        l1.probDomain = {{0, 0, 0}, {31, 31, dim == 3 ? 31 : 0}};
        l1.boxes = {{{8, 8, 0}, {15, 15, dim == 3 ? 15 : 0}}, {{20, 4, 0}, {27, 11, dim == 3 ? 7 : 0}}};
        fill(l0, dim);
        fill(l1, dim);
        cf.levels = {l0, l1};
        const std::string path = (dir / ("t" + std::to_string(dim) + ".hdf5")).string();
        writeChombo(path, cf);
        // Expected values at random points: f at the centre of the finest cell there.
        std::mt19937 rng(1);
        std::uniform_real_distribution<double> u(0.01, 0.99);
        nlohmann::json samples = nlohmann::json::array();
        for (int s = 0; s < 40; ++s) {
            const double x = u(rng), y = u(rng), z = dim == 3 ? u(rng) : 0.5;
            const int p[3] = {int(x * 32), int(y * 32), int(z * 32)};
            bool fine = false;
            for (const IndexBox& b : l1.boxes)
                fine |= b.contains({p[0], p[1], dim == 3 ? p[2] : 0});
            const double dx = fine ? 1.0 / 32 : 1.0 / 16;
            auto c = [&](double t) { return (std::floor(t / dx) + 0.5) * dx; };
            samples.push_back({x, y, z, f(c(x), c(y), dim == 3 ? c(z) : 0.0)});
        }
        const nlohmann::json expect = {{"levels", 2}, {"grids", {1, 2}}, {"dim", dim}, {"component", "u"}, {"samples", samples}, {"tolerance", 1e-12}};
        const std::string ej = (dir / "expect.json").string();
        std::ofstream(ej) << expect.dump();
        const std::string cmd = "/usr/bin/python3 " + source() + "/tests/interop/chombo_check.py " + path + " " + ej;
        EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    }
    fs::remove_all(dir);
}

TEST(Chombo, InconsistentInputIsRejectedAndNothingIsWritten) {
    const fs::path dir = fs::temp_directory_path() / ("wavamr_chombo_bad_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    ChomboFile cf;
    cf.components = {"u"};
    ChomboLevel l0, l1;
    l0.probDomain = {{0, 0, 0}, {7, 7, 7}};
    l0.boxes = {{{0, 0, 0}, {3, 7, 7}}};  // covers half the domain
    l0.data.assign(4 * 8 * 8, 1.0);
    l1.probDomain = {{0, 0, 0}, {15, 15, 15}};
    l1.boxes = {{{10, 0, 0}, {13, 3, 3}}};  // lies over the uncovered half: not nested
    l1.data.assign(64, 1.0);
    cf.levels = {l0, l1};
    const std::string path = (dir / "bad.hdf5").string();
    EXPECT_THROW(writeChombo(path, cf), InputError);
    cf.levels[1].boxes = {{{0, 0, 0}, {3, 3, 3}}};
    cf.levels[1].data.assign(10, 1.0);  // wrong count
    EXPECT_THROW(writeChombo(path, cf), InputError);
    EXPECT_FALSE(fs::exists(path));
    fs::remove_all(dir);
}
