#pragma once
// Internal: our own strict readers of VTK unstructured grids, XML .vtu
// (vtu_reader.cpp) and legacy .vtk (vtk_legacy_reader.cpp), without VTK:
// VTK's readers crashed on mutated files (docs/results.md, issue 15 part A),
// and no check in front of them could see every count they trust. Every
// count and size is checked against the bytes the file really holds before
// anything is sized by it (docs/inputs.md, "Meshes read by check").
// readVtkMesh (wavamr/io/vtk_read_mesh.h) makes a CellMesh of what they read.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace wavamr::detail {

/// One point-data or cell-data array, decoded.
struct UGridArray {
    std::string name;
    std::string dtype;           ///< as in the file: "uint8", "int32", "float64"...
    int components = 1;
    std::vector<double> values;  ///< tuples * components, tuple-major
};

/// An unstructured grid as the file holds it (ids 0-based, cells as VTK's
/// offsets and connectivity).
struct UGrid {
    std::int64_t points = 0, cells = 0;
    std::vector<double> coords;               ///< x, y, z per point, as read (Float32 or Float64 widened)
    std::vector<std::int64_t> offsets;        ///< cells + 1 values: cell c is connectivity[offsets[c], offsets[c+1])
    std::vector<std::int64_t> connectivity;   ///< point ids, checked non-negative (not yet against points)
    std::vector<std::uint8_t> types;          ///< VTK cell type per cell
    std::vector<UGridArray> pointData, cellData;  ///< the arrays asked for, in file order
};

/// Which arrays to decode, asked in file order (point data and cell data each
/// in the order the file gives them). Empty: every array.
/// @param pointData true for point data, false for cell data.
/// @param components the array's component count; @param name its name.
using UGridArrayFilter = std::function<bool(bool pointData, const std::string& name, int components)>;

/// Reads a VTK XML UnstructuredGrid (.vtu): one <Piece>; DataArray formats
/// ascii, binary (inline base64), appended (raw or base64); UInt32 or UInt64
/// headers; either byte order; no compression or zlib, LZ4, LZMA; any
/// integer type for ids, offsets and types, any numeric type for points and
/// arrays. @throws InputError naming the file and the problem.
UGrid readVtuGrid(const std::string& path, const UGridArrayFilter& want = {});

/// Reads a legacy VTK file of DATASET UNSTRUCTURED_GRID, ASCII or BINARY,
/// version 1.0 to 5.x: CELLS as records (before 5.0) or OFFSETS and
/// CONNECTIVITY (5.x), CELL_TYPES, POINT_DATA/CELL_DATA with SCALARS, VECTORS,
/// NORMALS, TENSORS, TEXTURE_COORDINATES, GLOBAL_IDS, COLOR_SCALARS,
/// LOOKUP_TABLE and FIELD arrays of numeric types; METADATA skipped.
/// @throws InputError naming the file and the problem.
UGrid readLegacyVtkGrid(const std::string& path, const UGridArrayFilter& want = {});

/// By content: XML (first non-blank byte '<') or legacy ("# vtk").
/// @throws InputError for anything else, or what the reader throws.
UGrid readVtkGrid(const std::string& path, const UGridArrayFilter& want = {});

/// "vtkHexahedron (type 12)" and the like, for messages.
std::string vtkCellTypeName(int type);

// ---- shared by the two readers

/// Converts @p count integers of @p dtype ("int8".."uint64") stored in
/// @p bytes (either byte order) to int64. @throws InputError naming @p path
/// and array @p name for a uint64 above INT64_MAX.
std::vector<std::int64_t> integersOf(const std::string& path, const std::string& name, const unsigned char* bytes, std::uint64_t count,
                                     const std::string& dtype, bool bigEndian);
/// Whole doubles to int64 (ascii arrays). @throws InputError for a value that
/// is not a whole number within +-2^53.
std::vector<std::int64_t> integersOf(const std::string& path, const std::string& name, const std::vector<double>& values);
/// The checks both readers make on what they read: offsets start at 0, never
/// decrease and end at the connectivity's length; ids non-negative; one
/// type a cell; coordinates finite; array lengths.
/// @throws InputError naming @p path.
void checkGrid(const std::string& path, const UGrid& g);

}  // namespace wavamr::detail
