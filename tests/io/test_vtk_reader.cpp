// Our own strict .vtu and legacy .vtk readers (io/src/vtk_ugrid.h, behind
// readVtkMesh and `wavamr check`) side by side with VTK's readers
// (vtkXMLUnstructuredGridReader, vtkUnstructuredGridReader: the oracle) on
// every layout VTK's writers and ours make, and refusing crafted files with
// the right message.
#include <gtest/gtest.h>

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkDoubleArray.h>
#include <vtkFloatArray.h>
#include <vtkIdList.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkTypeInt64Array.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkUnstructuredGridReader.h>
#include <vtkUnstructuredGridWriter.h>
#include <vtkXMLUnstructuredGridReader.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "../../io/src/vtk_ugrid.h"  // internal: the readers themselves
#include "io_test_util.h"
#include "wavamr/io/volume.h"
#include "wavamr/io/vtk_mesh.h"
#include "wavamr/io/vtk_read_mesh.h"
#include "wavamr/io/vtu_piece.h"

using namespace wavamr;
using wavamr::test::inputErrorOf;
using wavamr::test::ScratchDir;
using wavamr::test::writeText;
namespace fs = std::filesystem;

namespace {

/// A grid of mixed cells (tetrahedra, voxels, triangles: offsets of several
/// lengths) on a 6x5x4 lattice, with point arrays u (Float64, active
/// scalars), level (UInt8), vel (Float32 x3, active vectors), big (Int64
/// beyond 2^32) and cell arrays level (UInt8), w (Int32, active scalars).
vtkSmartPointer<vtkUnstructuredGrid> sampleGrid(bool float64Points, bool oneType = false) {
    const int nx = 6, ny = 5, nz = 4;
    auto g = vtkSmartPointer<vtkUnstructuredGrid>::New();
    vtkNew<vtkPoints> pts;
    pts->SetDataType(float64Points ? VTK_DOUBLE : VTK_FLOAT);
    auto id = [&](int i, int j, int k) { return vtkIdType(i + nx * (j + ny * k)); };
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) pts->InsertNextPoint(0.1 * i + 1e-3 * std::sin(j + k), 0.37 * j, -2.5 + 0.29 * k);
    g->SetPoints(pts);
    int c = 0;
    for (int k = 0; k + 1 < nz; ++k)
        for (int j = 0; j + 1 < ny; ++j)
            for (int i = 0; i + 1 < nx; ++i, ++c) {
                const vtkIdType v[8] = {id(i, j, k),     id(i + 1, j, k),     id(i, j + 1, k),     id(i + 1, j + 1, k),
                                        id(i, j, k + 1), id(i + 1, j, k + 1), id(i, j + 1, k + 1), id(i + 1, j + 1, k + 1)};
                if (oneType || c % 3 == 0) {
                    const vtkIdType t1[4] = {v[0], v[1], v[3], v[7]}, t2[4] = {v[0], v[2], v[3], v[7]};
                    g->InsertNextCell(VTK_TETRA, 4, t1);
                    g->InsertNextCell(VTK_TETRA, 4, t2);
                } else if (c % 3 == 1) {
                    g->InsertNextCell(VTK_VOXEL, 8, v);
                } else {
                    const vtkIdType t[3] = {v[0], v[5], v[6]};
                    g->InsertNextCell(VTK_TRIANGLE, 3, t);
                }
            }
    const vtkIdType np = g->GetNumberOfPoints(), nc = g->GetNumberOfCells();
    vtkNew<vtkDoubleArray> u;
    u->SetName("u");
    vtkNew<vtkUnsignedCharArray> level;
    level->SetName("level");
    vtkNew<vtkFloatArray> vel;
    vel->SetName("vel");
    vel->SetNumberOfComponents(3);
    vtkNew<vtkTypeInt64Array> big;
    big->SetName("big");
    for (vtkIdType p = 0; p < np; ++p) {
        u->InsertNextValue(std::sin(0.731 * double(p)) * 1e3 + 1.0 / 3.0);
        level->InsertNextValue(static_cast<unsigned char>(p % 7));
        vel->InsertNextTuple3(0.5 * double(p), -1.25, 1e-7 * double(p));
        big->InsertNextValue((std::int64_t(1) << 40) + p * 977 - 5000);
    }
    g->GetPointData()->SetScalars(u);
    g->GetPointData()->AddArray(level);
    g->GetPointData()->SetVectors(vel);
    g->GetPointData()->AddArray(big);
    vtkNew<vtkUnsignedCharArray> cl;
    cl->SetName("level");
    vtkNew<vtkIntArray> w;
    w->SetName("w");
    for (vtkIdType q = 0; q < nc; ++q) {
        cl->InsertNextValue(static_cast<unsigned char>(q % 5 + 1));
        w->InsertNextValue(int(q * 31 - 700));
    }
    g->GetCellData()->AddArray(cl);
    g->GetCellData()->SetScalars(w);
    return g;
}

vtkSmartPointer<vtkUnstructuredGrid> readWithVtk(const std::string& path, bool xml) {
    if (xml) {
        vtkNew<vtkXMLUnstructuredGridReader> r;
        r->SetFileName(path.c_str());
        r->Update();
        return r->GetOutput();
    }
    vtkNew<vtkUnstructuredGridReader> r;
    r->SetFileName(path.c_str());
    r->ReadAllScalarsOn();
    r->ReadAllVectorsOn();
    r->ReadAllFieldsOn();
    r->ReadAllNormalsOn();
    r->ReadAllTensorsOn();
    r->ReadAllTCoordsOn();
    r->Update();
    return r->GetOutput();
}

/// Every array of one section: same names (as sets), components and values.
void expectSameArrays(vtkFieldData* vtk, const std::vector<wavamr::detail::UGridArray>& ours, vtkIdType tuples, const char* what) {
    ASSERT_EQ(vtk->GetNumberOfArrays(), int(ours.size())) << what;
    for (const wavamr::detail::UGridArray& a : ours) {
        vtkDataArray* v = vtk->GetArray(a.name.c_str());
        ASSERT_NE(v, nullptr) << what << " array " << a.name;
        ASSERT_EQ(v->GetNumberOfComponents(), a.components) << a.name;
        ASSERT_EQ(v->GetNumberOfTuples(), tuples) << a.name;
        for (vtkIdType t = 0; t < tuples; ++t)
            for (int k = 0; k < a.components; ++k)
                ASSERT_EQ(v->GetComponent(t, k), a.values[std::size_t(t * a.components + k)]) << what << " " << a.name << " tuple " << t;
    }
}

/// Our reader and VTK's give the same points, cells, types, offsets and arrays.
/// @param pointArrays, cellArrays how many arrays each section must hold (so that the comparison is not vacuous).
void expectSameAsVtk(const std::string& path, bool xml, std::size_t pointArrays, std::size_t cellArrays) {
    SCOPED_TRACE(path);
    const wavamr::detail::UGrid g = wavamr::detail::readVtkGrid(path);
    ASSERT_EQ(g.pointData.size(), pointArrays);
    ASSERT_EQ(g.cellData.size(), cellArrays);
    ASSERT_GT(g.cells, 0);
    const vtkSmartPointer<vtkUnstructuredGrid> v = readWithVtk(path, xml);
    ASSERT_TRUE(v);
    ASSERT_EQ(v->GetNumberOfPoints(), g.points);
    ASSERT_EQ(v->GetNumberOfCells(), g.cells);
    vtkDataArray* pts = v->GetPoints()->GetData();
    for (vtkIdType p = 0; p < g.points; ++p)
        for (int a = 0; a < 3; ++a) ASSERT_EQ(pts->GetComponent(p, a), g.coords[std::size_t(3 * p + a)]) << "point " << p;
    vtkCellArray* cells = v->GetCells();
    ASSERT_EQ(cells->GetOffsetsArray()->GetNumberOfTuples(), vtkIdType(g.offsets.size()));
    for (std::size_t c = 0; c < g.offsets.size(); ++c) ASSERT_EQ(cells->GetOffsetsArray()->GetTuple1(vtkIdType(c)), double(g.offsets[c]));
    ASSERT_EQ(cells->GetConnectivityArray()->GetNumberOfTuples(), vtkIdType(g.connectivity.size()));
    for (std::size_t k = 0; k < g.connectivity.size(); ++k)
        ASSERT_EQ(cells->GetConnectivityArray()->GetTuple1(vtkIdType(k)), double(g.connectivity[k]));
    for (vtkIdType c = 0; c < g.cells; ++c) ASSERT_EQ(v->GetCellType(c), int(g.types[std::size_t(c)]));
    expectSameArrays(v->GetPointData(), g.pointData, g.points, "point");
    expectSameArrays(v->GetCellData(), g.cellData, g.cells, "cell");
}

}  // namespace

// {ascii, inline binary, appended raw, appended base64} x {none, zlib, LZ4,
// LZMA} x {UInt32, UInt64 headers} x {Int32, Int64 ids}; Float32 and Float64
// points, both byte orders and several compressed blocks an array among them.
TEST(VtkReader, XmlLayoutsOfVtksWriterReadAsVtkReadsThem) {
    ScratchDir dir("vtkreader");
    int n = 0;
    for (int mode = 0; mode < 4; ++mode)
        for (int comp = 0; comp < 4; ++comp)
            for (int header = 0; header < 2; ++header)
                for (int ids = 0; ids < 2; ++ids) {
                    if (mode == 0 && comp > 0) continue;  // ascii is never compressed
                    const std::string p = dir.file("l" + std::to_string(n) + ".vtu");
                    const bool f64 = n % 2 == 1;
                    vtkNew<vtkXMLUnstructuredGridWriter> w;
                    w->SetFileName(p.c_str());
                    w->SetInputData(sampleGrid(f64));
                    if (mode == 0) w->SetDataModeToAscii();
                    else if (mode == 1) w->SetDataModeToBinary();
                    else w->SetDataModeToAppended();
                    w->SetEncodeAppendedData(mode == 3);
                    if (comp == 0) w->SetCompressorTypeToNone();
                    else if (comp == 1) w->SetCompressorTypeToZLib();
                    else if (comp == 2) w->SetCompressorTypeToLZ4();
                    else w->SetCompressorTypeToLZMA();
                    if (n % 3 == 0) w->SetBlockSize(64);  // many blocks an array
                    if (n % 4 == 1) w->SetByteOrderToBigEndian();
                    header ? w->SetHeaderTypeToUInt64() : w->SetHeaderTypeToUInt32();
                    ids ? w->SetIdTypeToInt64() : w->SetIdTypeToInt32();
                    ASSERT_EQ(w->Write(), 1);
                    expectSameAsVtk(p, true, 4, 2);
                    ++n;
                }
    EXPECT_EQ(n, 52);
}

// ASCII and BINARY, versions 4.2 (cell records) and 5.1 (OFFSETS and
// CONNECTIVITY): SCALARS, VECTORS, FIELD arrays and METADATA.
TEST(VtkReader, LegacyLayoutsOfVtksWriterReadAsVtkReadsThem) {
    ScratchDir dir("vtkreader");
    for (bool binary : {false, true})
        for (bool v42 : {true, false})
            for (bool f64 : {false, true}) {
                const std::string p = dir.file(std::string(binary ? "b" : "a") + (v42 ? "42" : "51") + (f64 ? "d" : "f") + ".vtk");
                const auto grid = sampleGrid(f64);
                if (f64) {
                    // Component names and the ranges an XML write leaves in
                    // the arrays' information: METADATA blocks follow them.
                    grid->GetPointData()->GetArray("big")->SetComponentName(0, "big one");
                    vtkNew<vtkXMLUnstructuredGridWriter> x;
                    x->SetInputData(grid);
                    x->WriteToOutputStringOn();
                    ASSERT_EQ(x->Write(), 1);
                }
                vtkNew<vtkUnstructuredGridWriter> w;
                w->SetFileName(p.c_str());
                w->SetInputData(grid);
                binary ? w->SetFileTypeToBinary() : w->SetFileTypeToASCII();
                if (v42) w->SetFileVersion(vtkUnstructuredGridWriter::VTK_LEGACY_READER_VERSION_4_2);
                ASSERT_EQ(w->Write(), 1);
                expectSameAsVtk(p, false, 4, 2);
                const std::string text = wavamr::test::readText(p);
                EXPECT_NE(text.find(v42 ? "Version 4.2" : "Version 5.1"), std::string::npos);
                if (!v42) {
                    EXPECT_NE(text.find("OFFSETS"), std::string::npos);
                }
                if (f64) {
                    EXPECT_NE(text.find("METADATA"), std::string::npos);
                }
            }
}

// Hand-written legacy sections VTK's writer makes only for other data:
// field data of the dataset, lower-case keywords, NORMALS, TENSORS,
// TEXTURE_COORDINATES, GLOBAL_IDS, a LOOKUP_TABLE section, %XX names,
// several SCALARS; COLOR_SCALARS (VTK turns ascii colours into bytes: checked apart).
TEST(VtkReader, LegacyAttributeSectionsReadAsVtkReadsThem) {
    ScratchDir dir("vtkreader");
    const std::string p = dir.file("attr.vtk");
    writeText(p,
              "# vtk DataFile Version 4.2\nhand made\nASCII\nDATASET UNSTRUCTURED_GRID\nFIELD FieldData 1\nTIME 1 1 double\n2.5\n"
              "points 4 double\n0 0 0 1 0 0 0 1 0 0 0 1\n"
              "CELLS 2 8\n3 0 1 2\n3 1 2 3\nCELL_TYPES 2\n5\n5\n"
              "CELL_DATA 2\nscalars cs int 2\nLOOKUP_TABLE default\n1 2 3 4\n"
              "NORMALS cn float\n0 0 1 1 0 0\n"
              "POINT_DATA 4\nSCALARS my%20u float\nLOOKUP_TABLE mine\n0.5 1.5 2.5 3.5\n"
              "LOOKUP_TABLE mine 2\n0 0 0 1 1 1 1 1\n"
              "TENSORS t double\n"
              "1 0 0 0 1 0 0 0 1 2 0 0 0 2 0 0 0 2 3 0 0 0 3 0 0 0 3 4 0 0 0 4 0 0 0 4\n"
              "TEXTURE_COORDINATES tc 2 float\n0 0 1 0 0 1 1 1\n"
              "GLOBAL_IDS gid vtkIdType\n10 11 12 13\n"
              "SCALARS second double 1\nLOOKUP_TABLE default\n-1 -2 -3 -4\n");
    expectSameAsVtk(p, false, 5, 2);
    const wavamr::detail::UGrid g = wavamr::detail::readVtkGrid(p);
    EXPECT_EQ(g.pointData[0].name, "my u");
    EXPECT_EQ(g.pointData[1].components, 9);
    writeText(p, "# vtk DataFile Version 4.2\nt\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 1 float\n0 0 0\n"
                 "POINT_DATA 1\nCOLOR_SCALARS rgb 3\n0.25 0.5 1\n");
    const wavamr::detail::UGrid c = wavamr::detail::readVtkGrid(p);
    ASSERT_EQ(c.pointData.size(), 1u);
    EXPECT_EQ(c.pointData[0].values, (std::vector<double>{0.25, 0.5, 1}));
}

// readVtkMesh on our own writers (writeVtkMesh through VTK: zlib, LZ4, none,
// legacy; writeVtuPiece without VTK) and on VTK's, against VTK's readers.
TEST(VtkReader, MeshesOfEveryWriterReadAsVtkReadsThem) {
    ScratchDir dir("vtkreader");
    // The one-type grid as a CellMesh.
    const auto g = sampleGrid(false, true);
    CellMesh m;
    m.cellType = CellType::Tetra;
    m.nodesPerCell = 4;
    m.fieldName = "temperature";
    for (vtkIdType p = 0; p < g->GetNumberOfPoints(); ++p) {
        double x[3];
        g->GetPoint(p, x);
        m.points.insert(m.points.end(), {float(x[0]), float(x[1]), float(x[2])});
        m.values.push_back(std::cos(0.1 * double(p)));
        m.nodeLevel.push_back(std::uint8_t(p % 4));
    }
    vtkNew<vtkIdList> ids;
    for (vtkIdType c = 0; c < g->GetNumberOfCells(); ++c) {
        g->GetCellPoints(c, ids);
        for (int k = 0; k < 4; ++k) m.conn32.push_back(std::int32_t(ids->GetId(k)));
        m.cellLevel.push_back(std::uint8_t(c % 3 + 2));
    }
    std::vector<std::string> files;
    for (VtkCompression c : {VtkCompression::Zlib, VtkCompression::Lz4, VtkCompression::None}) {
        VtkWriteOptions o;
        o.compression = c;
        files.push_back(dir.file(std::string("w_") + vtkCompressionName(c) + ".vtu"));
        writeVtkMesh(files.back(), m, o);
    }
    files.push_back(dir.file("w.vtk"));
    writeVtkMesh(files.back(), m);
    files.push_back(dir.file("piece.vtu"));
    writeVtuPiece(files.back(), m, files.back());
    for (const std::string& f : files) {
        SCOPED_TRACE(f);
        const bool xml = f.substr(f.size() - 4) == ".vtu";
        expectSameAsVtk(f, xml, 2, 1);
        const CellMesh r = readVtkMesh(f);
        EXPECT_EQ(r.cellType, m.cellType);
        EXPECT_EQ(r.points, m.points);
        EXPECT_EQ(r.conn32, m.conn32);
        EXPECT_EQ(r.values, m.values);
        EXPECT_EQ(r.fieldName, m.fieldName);
        EXPECT_EQ(r.nodeLevel, m.nodeLevel);
        EXPECT_EQ(r.cellLevel, m.cellLevel);
    }
    // 64-bit ids: legacy 5.1 and Int64 connectivity.
    CellMesh wide = m;
    wide.conn64.assign(m.conn32.begin(), m.conn32.end());
    wide.conn32.clear();
    for (const char* name : {"wide.vtu", "wide.vtk"}) {
        writeVtkMesh(dir.file(name), wide);
        const CellMesh r = readVtkMesh(dir.file(name));
        EXPECT_EQ(r.conn32, m.conn32) << name;  // narrowed: the ids fit
        EXPECT_EQ(r.values, m.values) << name;
    }
    // The field by name, and a mixed grid refused as a mesh.
    VtkReadOptions ro;
    ro.fieldName = "level";
    EXPECT_EQ(readVtkMesh(files[0], ro).values[5], double(m.nodeLevel[5]));
    ro.fieldName = "nope";
    EXPECT_NE(inputErrorOf([&] { readVtkMesh(files[0], ro); }).find("no point array named 'nope'"), std::string::npos);
    vtkNew<vtkXMLUnstructuredGridWriter> w;
    w->SetFileName(dir.file("mixed.vtu").c_str());
    w->SetInputData(sampleGrid(false));
    ASSERT_EQ(w->Write(), 1);
    EXPECT_NE(inputErrorOf([&] { readVtkMesh(dir.file("mixed.vtu")); }).find("several cell types (vtkTetra (type 10) and vtkVoxel (type 11))"),
              std::string::npos);
}

// What `wavamr convert` writes for every --cells kind, .vtu and .vtk.
TEST(VtkReader, ConvertOutputsReadAsVtkReadsThem) {
    const std::string bin = wavamr::test::wavamrBinary();
    ASSERT_FALSE(bin.empty()) << "the wavamr binary is not known to the tests";
    ASSERT_TRUE(fs::exists(bin)) << bin;
    ScratchDir dir("vtkreader");
    const std::array<int, 3> n{21, 18, 13};
    std::vector<double> v(std::size_t(n[0]) * n[1] * n[2]);
    std::size_t t = 0;
    for (int k = 0; k < n[2]; ++k)
        for (int j = 0; j < n[1]; ++j)
            for (int i = 0; i < n[0]; ++i) v[t++] = std::tanh((k - 6 - 2 * std::sin(i * 0.4)) * 0.9) + 0.02 * j;
    writeNpy(dir.file("in.npy"), v, n, true);
    for (const char* cells : {"tetra", "voxel", "conforming", "delaunay"})
        for (const char* ext : {".vtu", ".vtk"}) {
            const std::string out = dir.file(std::string(cells) + ext);
            std::string log;
            ASSERT_EQ(wavamr::test::runCommand("'" + bin + "' convert '" + dir.file("in.npy") + "' -o '" + out + "' --cells " + cells + " --eps 1e-2", &log), 0)
                << log;
            expectSameAsVtk(out, std::string(ext) == ".vtu", 2, 1);
            const CellMesh r = readVtkMesh(out);
            const auto g = readWithVtk(out, std::string(ext) == ".vtu");
            ASSERT_EQ(r.nodeCount(), g->GetNumberOfPoints()) << out;
            ASSERT_EQ(r.cellCount(), g->GetNumberOfCells()) << out;
            EXPECT_EQ(int(r.cellType), g->GetCellType(0)) << out;
            vtkDataArray* u = g->GetPointData()->GetArray(r.fieldName.c_str());
            ASSERT_NE(u, nullptr) << out;
            for (vtkIdType p = 0; p < g->GetNumberOfPoints(); ++p) {
                ASSERT_EQ(r.values[std::size_t(p)], u->GetTuple1(p)) << out;
                ASSERT_EQ(double(r.nodeLevel[std::size_t(p)]), g->GetPointData()->GetArray("level")->GetTuple1(p)) << out;
            }
        }
}

// ---------------------------------------------------------------- crafted files

namespace {

std::string vtuText(const std::string& piece, const std::string& points, const std::string& cells, const std::string& extra = "") {
    return "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
           "<UnstructuredGrid>\n<Piece " + piece + ">\n" + extra +
           "<Points><DataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"ascii\">" + points + "</DataArray></Points>\n"
           "<Cells>" + cells + "</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
}
const std::string triCells =
    "<DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">0 1 2</DataArray>\n"
    "<DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">3</DataArray>\n"
    "<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">5</DataArray>";
const std::string triPoints = "0 0 0 1 0 0 0 1 0";

void expectRefused(const std::string& path, const std::string& problem) {
    const std::string m = inputErrorOf([&] { readVtkMesh(path); });
    EXPECT_NE(m.find(path), std::string::npos) << m;
    EXPECT_NE(m.find(problem), std::string::npos) << "expected '" << problem << "' in: " << m;
}

}  // namespace

TEST(VtkReader, CraftedXmlFilesAreRefused) {
    ScratchDir dir("vtkreader");
    const std::string p = dir.file("c.vtu");
    const std::string piece = "NumberOfPoints=\"3\" NumberOfCells=\"1\"";
    writeText(p, vtuText(piece, triPoints, triCells));
    EXPECT_EQ(readVtkMesh(p).cellType, CellType::Triangle);  // the good one
    const struct {
        std::string text;
        const char* problem;
    } cases[] = {
        {vtuText("NumberOfPoints=\"3\" NumberOfCells=\"-1\"", triPoints, triCells), "NumberOfCells=\"-1\""},
        {vtuText("NumberOfPoints=\"-3\" NumberOfCells=\"1\"", triPoints, triCells), "NumberOfPoints=\"-3\""},
        {vtuText("NumberOfPoints=\"30\" NumberOfCells=\"1\"", triPoints, triCells), "truncated: array '' holds at most 9 ascii values, NumberOfPoints needs 90"},
        {vtuText(piece, "0 0 0 1 0 0 0 nan 0", triCells), "point 2 has a coordinate that is not finite"},
        {vtuText(piece, "0 0 0 1 0 0 0 inf 0", triCells), "point 2 has a coordinate that is not finite"},
        {vtuText(piece, "0 0 0 1 0 0 0 1e39 0", triCells), "point 2 has a coordinate that is not finite"},  // float32 overflows
        {vtuText(piece, triPoints, "<DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">0 1 7</DataArray>\n"
                                   "<DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">3</DataArray>\n"
                                   "<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">5</DataArray>"),
         "missing point 7"},
        {vtuText(piece, triPoints, "<DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">0 1 2</DataArray>\n"
                                   "<DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">-3</DataArray>\n"
                                   "<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">5</DataArray>"),
         "the last cell ends at -3"},
        {vtuText("NumberOfPoints=\"3\" NumberOfCells=\"2\"", triPoints,
                 "<DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">0 1 2</DataArray>\n"
                 "<DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">4 3</DataArray>\n"
                 "<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">5 5</DataArray>"),
         "the offsets decrease at cell 1"},
        {vtuText(piece, triPoints, "<DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">0 1 2</DataArray>\n"
                                   "<DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">3</DataArray>\n"
                                   "<DataArray type=\"Int32\" Name=\"types\" format=\"ascii\">300</DataArray>"),
         "cell 0 has type 300"},
        {vtuText(piece, triPoints, triCells, "<PointData><DataArray type=\"String\" Name=\"s\" format=\"ascii\">a</DataArray></PointData>\n"),
         "type 'String', which is not read"},
        {vtuText(piece, triPoints, triCells) + "<Piece/>", "a second root element"},
        {vtuText(piece, triPoints, triCells).substr(0, 200), "truncated"},
        {vtuText(piece, triPoints, "<DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">0 1 2</DataArray>"), "no 'offsets' array"},
    };
    for (const auto& c : cases) {
        writeText(p, c.text);
        expectRefused(p, c.problem);
    }
    // Two pieces: one is read.
    std::string two = vtuText(piece, triPoints, triCells);
    const std::size_t at = two.find("</UnstructuredGrid>");
    const std::size_t b = two.find("<Piece "), e = two.find("</Piece>") + 9;
    two.insert(at, two.substr(b, e - b));
    writeText(p, two);
    expectRefused(p, "more than one <Piece>");
}

// Binary payloads: declared sizes against the file, compressed block tables.
TEST(VtkReader, CraftedBinaryPayloadsAreRefused) {
    ScratchDir dir("vtkreader");
    for (int comp = 0; comp < 2; ++comp) {
        const std::string good = dir.file(comp ? "zlib.vtu" : "raw.vtu");
        vtkNew<vtkXMLUnstructuredGridWriter> w;
        w->SetFileName(good.c_str());
        w->SetInputData(sampleGrid(false, true));
        w->SetDataModeToAppended();
        w->EncodeAppendedDataOff();
        w->SetHeaderTypeToUInt64();
        comp ? w->SetCompressorTypeToZLib() : w->SetCompressorTypeToNone();
        ASSERT_EQ(w->Write(), 1);
        const std::string bytes = wavamr::test::readText(good);
        const std::size_t data = bytes.find('_', bytes.find("<AppendedData")) + 1;  // the first array's header
        ASSERT_NO_THROW(readVtkMesh(good));
        const std::string p = dir.file("bad.vtu");
        auto patch = [&](std::size_t word, std::uint64_t value) {
            std::string b = bytes;
            std::memcpy(&b[data + 8 * word], &value, 8);
            writeText(p, b);
        };
        if (comp == 0) {
            patch(0, 1ull << 40);  // the byte count past the file
            expectRefused(p, "bytes, NumberOfPoints needs");
            patch(0, 8);  // fewer bytes than the points need
            expectRefused(p, "declares 8 bytes, NumberOfPoints needs");
        } else {
            patch(3, 1ull << 40);  // the first block's compressed size past the file
            expectRefused(p, "compressed bytes, the file holds fewer");
            patch(0, 1ull << 40);  // 2^40 blocks: their table past the file
            expectRefused(p, "ends inside its header");
            patch(2, 3);  // the last block's size: not what the points need
            expectRefused(p, "NumberOfPoints needs");
            patch(3, 5);  // a compressed block cut short
            expectRefused(p, "corrupt compressed block");
        }
        // Cut anywhere in the payload: refused, never read short.
        for (std::size_t cut : {bytes.size() - 40, data + 20, data + (bytes.size() - data) / 2}) {
            writeText(p, bytes.substr(0, cut));
            expectRefused(p, "truncated");
        }
    }
}

TEST(VtkReader, CraftedLegacyFilesAreRefused) {
    ScratchDir dir("vtkreader");
    const std::string p = dir.file("c.vtk");
    const std::string head = "# vtk DataFile Version 5.1\nt\nASCII\nDATASET UNSTRUCTURED_GRID\n";
    const std::string pts = "POINTS 3 float\n0 0 0 1 0 0 0 1 0\n";
    const std::string cells51 = "CELLS 2 3\nOFFSETS vtktypeint64\n0 3\nCONNECTIVITY vtktypeint64\n0 1 2\nCELL_TYPES 1\n5\n";
    writeText(p, head + pts + cells51 + "POINT_DATA 3\nSCALARS u double\nLOOKUP_TABLE default\n1 2 3\n");
    EXPECT_EQ(readVtkMesh(p).values, (std::vector<double>{1, 2, 3}));
    const struct {
        std::string text;
        const char* problem;
    } cases[] = {
        {head + "POINTS -1 float\n", "not a non-negative integer"},
        {head + "POINTS 4 float\n0 0 0 1 0 0 0 1 0\n", "truncated"},
        {head + "POINTS 3 float\n0 0 0 1 0 0 0 nan 0\n" + cells51, "point 2 has a coordinate that is not finite"},
        {head + pts + "CELLS 2 3\nOFFSETS vtktypeint64\n3 0\nCONNECTIVITY vtktypeint64\n0 1 2\nCELL_TYPES 1\n5\n", "the first cell starts at 3"},
        {head + pts + "CELLS 3 3\nOFFSETS vtktypeint64\n0 3 2\nCONNECTIVITY vtktypeint64\n0 1 2\nCELL_TYPES 2\n5 5\n", "the offsets decrease at cell 1"},
        {head + pts + "CELLS 2 3\nOFFSETS vtktypeint64\n0 3\nCONNECTIVITY vtktypeint64\n0 1 9\nCELL_TYPES 1\n5\n", "missing point 9"},
        {head + pts + "CELLS 2 3\nOFFSETS vtktypeint64\n0 3\nCONNECTIVITY vtktypeint64\n0 1 2\nCELL_TYPES 2\n5 5\n", "CELLS holds 1 cells, CELL_TYPES 2"},
        {head + pts + "CELLS 2 3\nOFFSETS string\n0 3\n", "which is not read"},
        {head + pts + cells51 + "POINT_DATA 4\n", "POINT_DATA 4 for 3 points"},
        {head + pts + cells51 + "POINT_DATA 3\nFIELD f 1\nnames 1 3 string\na b c\n", "type 'string', which is not read"},
        {head + pts + cells51 + "POINT_DATA 3\nSCALARS u double 7\nLOOKUP_TABLE default\n1 2 3\n", "components (1 to 4)"},
        {head + pts + cells51 + "POINT_DATA 3\nSCALARS u double\nLOOKUP_TABLE default\n1 2\n", "truncated"},
        {head + pts + cells51 + "POINT_DATA 3\nBOGUS u double\n", "section 'BOGUS' is not read"},
        {"# vtk DataFile Version 4.2\nt\nASCII\nDATASET POLYDATA\nPOINTS 0 float\n", "polygonal data"},
        {"# vtk DataFile Version 4.2\nt\nEBCDIC\nDATASET UNSTRUCTURED_GRID\n", "not ASCII or BINARY"},
        {"# vtk DataFile Version 4.2\nt\nASCII\nDATASET UNSTRUCTURED_GRID\n" + pts + "CELLS 1 4\n-1 0 1 2\nCELL_TYPES 1\n5\n", "has -1 points"},
    };
    for (const auto& c : cases) {
        writeText(p, c.text);
        expectRefused(p, c.problem);
    }
    // Binary files cut anywhere: refused.
    const std::string b = dir.file("b.vtk");
    vtkNew<vtkUnstructuredGridWriter> w;
    w->SetFileName(b.c_str());
    w->SetInputData(sampleGrid(false, true));
    w->SetFileTypeToBinary();
    ASSERT_EQ(w->Write(), 1);
    const std::string bytes = wavamr::test::readText(b);
    ASSERT_NO_THROW(readVtkMesh(b));
    for (std::size_t cut : {std::size_t(200), bytes.size() / 3, bytes.size() / 2, bytes.size() - 10}) {
        writeText(p, bytes.substr(0, cut));
        const std::string m = inputErrorOf([&] { readVtkMesh(p); });
        EXPECT_NE(m.find(p), std::string::npos) << "cut at " << cut << ": " << m;
    }
}
