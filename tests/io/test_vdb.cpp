#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "test_env.h"
#include "wavamr/error.h"
#include "wavamr/io/vdb.h"

using namespace wavamr;
namespace fs = std::filesystem;

TEST(Vdb, GridsReadBackWithPyopenvdbAndVdbPrint) {
    const fs::path dir = fs::temp_directory_path() / ("wavamr_vdb_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    std::vector<VdbGrid> grids(2);
    nlohmann::json expect = {{"tolerance", 0.0}, {"grids", nlohmann::json::object()}};
    for (int l = 0; l < 2; ++l) {
        VdbGrid& g = grids[std::size_t(l)];
        g.name = "u_level_" + std::to_string(l);
        g.voxelSize = 0.5 / (1 << l);
        g.origin = {1.0, -2.0, 0.25};
        nlohmann::json samples = nlohmann::json::array();
        for (int k = 0; k < 6; ++k)
            for (int j = 0; j < 5; ++j)
                for (int i = 0; i < 4 + l; ++i) {
                    const float v = float(i + 10 * j + 100 * k + l);  // exact in float
                    g.coords.push_back({i, j, k});
                    g.values.push_back(v);
                    if ((i + j + k) % 7 == 0) samples.push_back({i, j, k, v});
                }
        g.intMeta = {{"MultiResGrid_Level", l}, {"MultiResGrid_Levels", 2}};
        expect["grids"][g.name] = {{"voxel_size", g.voxelSize}, {"origin", g.origin}, {"active", g.coords.size()}, {"samples", samples},
                                  {"meta", {{"MultiResGrid_Level", l}, {"MultiResGrid_Levels", 2}}}};
    }
    const std::string path = (dir / "t.vdb").string();
    writeVdb(path, grids);
    const std::string ej = (dir / "e.json").string();
    std::ofstream(ej) << expect.dump();
    const std::string src = wavamr::test::sourceDir();
    const std::string cmd = "/usr/bin/python3 " + src + "/tests/interop/vdb_check.py " + path + " " + ej;
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    grids[0].values.pop_back();
    EXPECT_THROW(writeVdb((dir / "bad.vdb").string(), grids), InputError);
    EXPECT_FALSE(fs::exists(dir / "bad.vdb"));
    fs::remove_all(dir);
}
