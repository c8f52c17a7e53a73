// What the strict .vtu and legacy .vtk readers share (vtk_ugrid.h).
#include "vtk_ugrid.h"

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>

#include "input_checks.h"
#include "readers.h"
#include "vtk_xml.h"
#include "wavamr/error.h"

namespace wavamr::detail {

std::string vtkCellTypeName(int type) {
    static const char* const names[] = {
        "vtkEmptyCell", "vtkVertex", "vtkPolyVertex", "vtkLine", "vtkPolyLine", "vtkTriangle", "vtkTriangleStrip", "vtkPolygon",
        "vtkPixel", "vtkQuad", "vtkTetra", "vtkVoxel", "vtkHexahedron", "vtkWedge", "vtkPyramid", "vtkPentagonalPrism",
        "vtkHexagonalPrism"};
    const char* n = nullptr;
    if (type >= 0 && type < int(sizeof(names) / sizeof(names[0]))) n = names[type];
    switch (type) {
        case 21: n = "vtkQuadraticEdge"; break;
        case 22: n = "vtkQuadraticTriangle"; break;
        case 23: n = "vtkQuadraticQuad"; break;
        case 24: n = "vtkQuadraticTetra"; break;
        case 25: n = "vtkQuadraticHexahedron"; break;
        case 26: n = "vtkQuadraticWedge"; break;
        case 27: n = "vtkQuadraticPyramid"; break;
        case 42: n = "vtkPolyhedron"; break;
        default: break;
    }
    return n ? std::string(n) + " (type " + std::to_string(type) + ")" : "type " + std::to_string(type);
}

std::vector<std::int64_t> integersOf(const std::string& path, const std::string& name, const unsigned char* bytes, std::uint64_t count,
                                     const std::string& dtype, bool bigEndian) {
    const int w = dtypeSize(dtype);
    const bool isSigned = dtype[0] == 'i';
    if (w == 0 || (dtype[0] != 'i' && dtype[0] != 'u')) refuse(path, "array '" + name + "' has type " + dtype + ", not an integer type");
    std::vector<std::int64_t> out(static_cast<std::size_t>(count));
    for (std::uint64_t i = 0; i < count; ++i) {
        std::uint64_t u = 0;
        const unsigned char* b = bytes + i * std::uint64_t(w);
        for (int k = 0; k < w; ++k) u |= std::uint64_t(b[bigEndian ? w - 1 - k : k]) << (8 * k);
        std::int64_t v = 0;
        if (isSigned) {
            if (w < 8 && (u >> (8 * w - 1)) & 1) u |= ~std::uint64_t(0) << (8 * w);  // sign extension
            std::memcpy(&v, &u, 8);
        } else {
            if (u > std::uint64_t(std::numeric_limits<std::int64_t>::max()))
                refuse(path, "array '" + name + "' holds " + std::to_string(u) + " at " + std::to_string(i) + ", beyond 64-bit signed ids");
            v = std::int64_t(u);
        }
        out[std::size_t(i)] = v;
    }
    return out;
}

std::vector<std::int64_t> integersOf(const std::string& path, const std::string& name, const std::vector<double>& values) {
    std::vector<std::int64_t> out(values.size());
    for (std::size_t i = 0; i < values.size(); ++i) {
        const double x = values[i];
        if (!(std::abs(x) <= 9007199254740992.0) || x != std::floor(x))
            refuse(path, "array '" + name + "' holds " + std::to_string(x) + " at " + std::to_string(i) + ", not a whole number within +-2^53");
        out[i] = std::int64_t(x);
    }
    return out;
}

void checkGrid(const std::string& path, const UGrid& g) {
    if (g.coords.size() != std::size_t(3 * g.points)) refuse(path, "the points array does not hold " + std::to_string(g.points) + " points of 3 coordinates");
    for (std::size_t i = 0; i < g.coords.size(); ++i)
        if (!std::isfinite(g.coords[i])) refuse(path, "point " + std::to_string(i / 3) + " has a coordinate that is not finite");
    if (g.offsets.size() != std::size_t(g.cells + 1) || g.types.size() != std::size_t(g.cells))
        refuse(path, "the cell arrays do not cover the " + std::to_string(g.cells) + " cells");
    if (g.offsets[0] != 0) refuse(path, "the first cell starts at " + std::to_string(g.offsets[0]) + ", not at 0");
    for (std::int64_t c = 0; c < g.cells; ++c)
        if (g.offsets[std::size_t(c + 1)] < g.offsets[std::size_t(c)])
            refuse(path, "the offsets decrease at cell " + std::to_string(c) + " (" + std::to_string(g.offsets[std::size_t(c)]) + " then " +
                             std::to_string(g.offsets[std::size_t(c + 1)]) + ")");
    if (std::uint64_t(g.offsets.back()) != g.connectivity.size())
        refuse(path, "the cells end at " + std::to_string(g.offsets.back()) + " ids, the connectivity holds " + std::to_string(g.connectivity.size()));
    for (std::size_t i = 0; i < g.connectivity.size(); ++i)
        if (g.connectivity[i] < 0 || g.connectivity[i] >= g.points)
            refuse(path, "the connectivity references a missing point " + std::to_string(g.connectivity[i]) + " (" + std::to_string(g.points) + " points)");
    for (const auto* list : {&g.pointData, &g.cellData})
        for (const UGridArray& a : *list) {
            const std::int64_t n = list == &g.pointData ? g.points : g.cells;
            if (a.values.size() != std::size_t(n) * std::size_t(a.components))
                refuse(path, std::string(list == &g.pointData ? "point" : "cell") + " array '" + a.name + "' has " + std::to_string(a.values.size()) +
                                 " values for " + std::to_string(n) + " tuples of " + std::to_string(a.components));
        }
}

UGrid readVtkGrid(const std::string& path, const UGridArrayFilter& want) {
    requireRegularFile(path);  // stat first: a FIFO would block
    std::ifstream in(path, std::ios::binary);
    if (!in) refuse(path, "cannot open the file (unreadable)");
    char head[64] = {};
    in.read(head, sizeof head);
    const std::size_t n = std::size_t(in.gcount());
    std::size_t i = 0;
    if (n >= 3 && std::memcmp(head, "\xEF\xBB\xBF", 3) == 0) i = 3;
    while (i < n && isXmlSpace(head[i])) ++i;
    if (i < n && head[i] == '<') return readVtuGrid(path, want);
    if (n >= 5 && std::memcmp(head, "# vtk", 5) == 0) return readLegacyVtkGrid(path, want);
    refuse(path, "is not a VTK file (neither XML nor legacy format)");
}

}  // namespace wavamr::detail
