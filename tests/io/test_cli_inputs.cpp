// Bad inputs through the tool: exit status 2, one message naming the file,
// no output file left behind.
#include <gtest/gtest.h>

#include "io_test_util.h"

using wavamr::test::runCommand;
using wavamr::test::ScratchDir;

TEST(CliInputs, BadVolumesExitTwoWithoutOutput) {
    const std::string bin = wavamr::test::wavamrBinary();
    if (bin.empty() || !std::filesystem::exists(bin)) GTEST_FAIL() << "the wavamr executable is missing: '" << bin << "' (build the wavamr target)";
    ScratchDir dir("cli");
    wavamr::test::writeBytes(dir.file("short.raw"), std::vector<unsigned char>(100, 1));
    wavamr::test::writeText(dir.file("junk.vti"), "<nope/>");
    wavamr::test::writeText(dir.file("junk.nrrd"), "NRRD0004\ntype: short\ndimension: 3\nsizes: 4 4 4\nencoding: raw\nendian: little\n\nxx");
    const std::string out = dir.file("out.wlt.h5");
    const std::string cases[] = {
        "'" + dir.file("short.raw") + "' --dims 10,10,10 --dtype uint8",
        "'" + dir.file("short.raw") + "' --dims 10,10 --dtype float32",
        "'" + dir.file("junk.vti") + "'",
        "'" + dir.file("junk.nrrd") + "'",
        "'" + dir.file("missing.h5") + ":/u'",
    };
    for (const std::string& c : cases) {
        std::string log;
        const int rc = runCommand("'" + bin + "' encode " + c + " -o '" + out + "'", &log);
        EXPECT_EQ(rc, 2) << c << "\n" << log;
        const std::string file = c.substr(1, c.find('\'', 1) - 1);
        const std::string shown = file.substr(0, file.find(".h5:") == std::string::npos ? std::string::npos : file.find(".h5:") + 3);
        EXPECT_NE(log.find(shown), std::string::npos) << log;
        EXPECT_FALSE(std::filesystem::exists(out)) << c;
        std::filesystem::remove(out);
    }
    // And a good one goes through: 100 bytes as 10x10 uint8.
    std::string log;
    EXPECT_EQ(runCommand("'" + bin + "' encode '" + dir.file("short.raw") + "' --dims 10,10 --dtype uint8 -o '" + out + "'", &log), 0) << log;
    EXPECT_TRUE(std::filesystem::exists(out));
}

TEST(CliInputs, ArrayOptionPicksTheVtiArray) {
    const std::string bin = wavamr::test::wavamrBinary();
    if (bin.empty() || !std::filesystem::exists(bin)) GTEST_FAIL() << "the wavamr executable is missing: '" << bin << "' (build the wavamr target)";
    ScratchDir dir("cli");
    const std::string vti = dir.file("two.vti");
    wavamr::test::runPython(dir, "import vtk\n"
                                 "img = vtk.vtkImageData(); img.SetDimensions(4, 3, 2)\n"
                                 "for name, t, v in (('first', vtk.vtkShortArray, 7), ('second', vtk.vtkFloatArray, 2.5)):\n"
                                 "    a = t(); a.SetName(name); a.SetNumberOfTuples(24); a.Fill(v)\n"
                                 "    img.GetPointData().AddArray(a)\n"
                                 "w = vtk.vtkXMLImageDataWriter(); w.SetFileName('" + vti + "'); w.SetInputData(img)\n"
                                 "assert w.Write() == 1\n");
    std::string log;
    ASSERT_EQ(runCommand("'" + bin + "' info '" + vti + "' --json", &log), 0) << log;
    EXPECT_NE(log.find("\"field\":\"first\""), std::string::npos) << log;
    EXPECT_NE(log.find("\"dtype\":\"int16\""), std::string::npos) << log;
    ASSERT_EQ(runCommand("'" + bin + "' info '" + vti + "' --array second --json", &log), 0) << log;
    EXPECT_NE(log.find("\"field\":\"second\""), std::string::npos) << log;
    EXPECT_NE(log.find("\"range\":[2.5,2.5]"), std::string::npos) << log;
    const std::string out = dir.file("x.wlt.h5");
    EXPECT_EQ(runCommand("'" + bin + "' encode '" + vti + "' --array third -o '" + out + "'", &log), 2) << log;
    EXPECT_NE(log.find("'third'"), std::string::npos) << log;
    EXPECT_FALSE(std::filesystem::exists(out));
}
