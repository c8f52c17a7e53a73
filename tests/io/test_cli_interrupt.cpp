// The interrupt path of `convert`: the progress callback asks to stop
// (WAVAMR_TEST_STOP_AT_PERCENT=P, the command line's test hook) in each stage
// of the conversion (tree 15-25 %, nodes 25-30, values 30-55, mesh 55-65,
// writer 65-100; exporters 30-100), for every output format: the command
// exits 1 saying "interrupted" and leaves neither the output nor a temporary.
// Without the stop the same command succeeds (the stages did report that far).
#include <gtest/gtest.h>

#include "io_test_util.h"

using wavamr::test::runCommand;
using wavamr::test::ScratchDir;

namespace {
int filesIn(const ScratchDir& d) {
    int n = 0;
    for (const auto& e : std::filesystem::directory_iterator(d.path())) n += e.is_regular_file();
    return n;
}
}  // namespace

TEST(CliInterrupt, ConvertStoppedInEachStageExitsOneAndLeavesNothing) {
    const std::string bin = wavamr::test::wavamrBinary();
    if (bin.empty() || !std::filesystem::exists(bin)) GTEST_FAIL() << "the wavamr executable is missing: '" << bin << "' (build the wavamr target)";
    ScratchDir dir("interrupt");
    const std::string field = dir.file("f.wlt.h5");
    std::string log;
    ASSERT_EQ(runCommand("'" + bin + "' sample hydrogen --n 33 -o '" + field + "'", &log), 0) << log;
    const int before = filesIn(dir);
    const struct {
        const char* out;
        const char* extra;
        std::vector<double> stops;
    } cases[] = {
        {"o.vtu", "", {20, 27, 40, 60, 99}},
        {"o.vtk", "--cells voxel", {99}},
        {"o.vtu", "--cells conforming", {60}},
        {"o.hdf5", "", {99}},
        {"o.vdb", "", {99}},
        {"o.htg", "", {99}},
    };
    for (const auto& c : cases) {
        const std::string out = dir.file(c.out);
        const std::string cmd = "'" + bin + "' convert '" + field + "' -o '" + out + "' " + c.extra;
        for (const double p : c.stops) {
            const int rc = runCommand("WAVAMR_TEST_STOP_AT_PERCENT=" + std::to_string(p) + " " + cmd, &log);
            EXPECT_EQ(rc, 1) << cmd << " stopped at " << p << "%\n" << log;
            EXPECT_NE(log.find("interrupted"), std::string::npos) << cmd << " stopped at " << p << "%\n" << log;
            EXPECT_FALSE(std::filesystem::exists(out)) << cmd << " stopped at " << p << "%";
            EXPECT_EQ(filesIn(dir), before) << cmd << " stopped at " << p << "%: a temporary was left";
        }
        ASSERT_EQ(runCommand(cmd, &log), 0) << cmd << "\n" << log;
        EXPECT_TRUE(std::filesystem::exists(out)) << cmd;
        std::filesystem::remove(out);
    }
}
