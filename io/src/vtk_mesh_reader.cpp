// readVtkMesh (vtk_read_mesh.h): a CellMesh from what our own strict .vtu and
// legacy .vtk readers give (vtk_ugrid.h); no VTK.
#include <cmath>
#include <limits>

#include "vtk_ugrid.h"
#include "wavamr/error.h"
#include "wavamr/io/vtk_read_mesh.h"

namespace wavamr {

namespace {

bool knownType(int vtkType, CellType& out) {
    switch (vtkType) {
        case 3: out = CellType::Line; return true;
        case 5: out = CellType::Triangle; return true;
        case 8: out = CellType::Pixel; return true;
        case 10: out = CellType::Tetra; return true;
        case 11: out = CellType::Voxel; return true;
        default: return false;
    }
}

}  // namespace

CellMesh readVtkMesh(const std::string& path, const VtkReadOptions& options) {
    // Only the arrays the mesh keeps are decoded: the field (named, else the
    // first one-component point array other than "level"), the point and
    // the cell "level".
    bool haveField = false, havePointLevel = false, haveCellLevel = false;
    const detail::UGridArrayFilter want = [&](bool point, const std::string& name, int components) {
        if (!point) {
            const bool take = name == "level" && !haveCellLevel;
            haveCellLevel = haveCellLevel || take;
            return take;
        }
        if (name == "level" && !havePointLevel) {
            havePointLevel = true;
            return true;
        }
        if (haveField) return false;
        const bool take = options.fieldName.empty() ? components == 1 && name != "level" : name == options.fieldName;
        if (take) haveField = true;
        return take;
    };
    const detail::UGrid g = detail::readVtkGrid(path, want);
    auto fail = [&](const std::string& what) -> void { throw InputError(fileMessage(path, what)); };

    CellMesh m;
    const std::int64_t nCells = g.cells, nPoints = g.points;
    // One cell type, known to CellMesh.
    if (nCells > 0) {
        const int first = g.types[0];
        for (std::int64_t c = 1; c < nCells; ++c)
            if (g.types[std::size_t(c)] != first)
                fail("holds several cell types (" + detail::vtkCellTypeName(first) + " and " + detail::vtkCellTypeName(g.types[std::size_t(c)]) +
                     "); one is needed");
        CellType t;
        if (!knownType(first, t)) {
            if (options.requireCellType)
                fail("holds " + detail::vtkCellTypeName(first) + " cells; " + cellTypeName(options.required) + " cells are required");
            fail("holds " + detail::vtkCellTypeName(first) + " cells, which wavamr does not read");
        }
        m.cellType = t;
    } else {
        m.cellType = options.requireCellType ? options.required : CellType::Tetra;
    }
    if (options.requireCellType && m.cellType != options.required)
        fail(std::string("holds ") + cellTypeName(m.cellType) + " cells; " + cellTypeName(options.required) + " cells are required");
    m.nodesPerCell = nodesOfCellType(m.cellType);

    // Points (finite: checked by the readers) within float's range: they become float32.
    m.points.resize(g.coords.size());
    for (std::size_t i = 0; i < g.coords.size(); ++i) {
        const double x = g.coords[i];
        if (std::abs(x) > double(std::numeric_limits<float>::max()))
            fail("point " + std::to_string(i / 3) + " has a coordinate that is not finite in float32");
        m.points[i] = float(x);
    }
    // Cells (ids within the points: checked by the readers).
    const bool wide = needsWideIds(nPoints, nCells * m.nodesPerCell);
    (wide ? m.conn64.reserve(std::size_t(nCells * m.nodesPerCell)) : m.conn32.reserve(std::size_t(nCells * m.nodesPerCell)));
    for (std::int64_t c = 0; c < nCells; ++c) {
        const std::int64_t b = g.offsets[std::size_t(c)], e = g.offsets[std::size_t(c + 1)];
        if (e - b != m.nodesPerCell) fail("cell " + std::to_string(c) + " does not have " + std::to_string(m.nodesPerCell) + " points");
        for (std::int64_t k = b; k < e; ++k) {
            const std::int64_t v = g.connectivity[std::size_t(k)];
            if (wide) m.conn64.push_back(v);
            else m.conn32.push_back(std::int32_t(v));
        }
    }
    // Arrays.
    const detail::UGridArray* field = nullptr;
    const detail::UGridArray* pointLevel = nullptr;
    const detail::UGridArray* cellLevel = nullptr;
    for (const auto& a : g.pointData) {
        if (a.name == "level" && !pointLevel) pointLevel = &a;
        else if (!field) field = &a;
    }
    // A field named "level" is the point level array itself.
    if (!field && !options.fieldName.empty() && options.fieldName == "level") field = pointLevel;
    for (const auto& a : g.cellData)
        if (a.name == "level" && !cellLevel) cellLevel = &a;
    if (!options.fieldName.empty() && !field) fail("has no point array named '" + options.fieldName + "'");
    auto levelOf = [&](double x, const char* what, std::int64_t i) {
        if (!(x >= 0 && x <= 255)) fail(std::string(what) + " 'level' " + std::to_string(i) + " is outside 0..255");
        return std::uint8_t(x);
    };
    m.values.assign(std::size_t(nPoints), 0.0);
    if (field) {
        m.fieldName = field->name;
        for (std::int64_t i = 0; i < nPoints; ++i) m.values[std::size_t(i)] = field->values[std::size_t(i) * std::size_t(field->components)];
    }
    m.nodeLevel.assign(std::size_t(nPoints), 0);
    if (pointLevel)
        for (std::int64_t i = 0; i < nPoints; ++i)
            m.nodeLevel[std::size_t(i)] = levelOf(pointLevel->values[std::size_t(i) * std::size_t(pointLevel->components)], "point", i);
    m.cellLevel.assign(std::size_t(nCells), 0);
    if (cellLevel)
        for (std::int64_t c = 0; c < nCells; ++c)
            m.cellLevel[std::size_t(c)] = levelOf(cellLevel->values[std::size_t(c) * std::size_t(cellLevel->components)], "cell", c);
    return m;
}

}  // namespace wavamr
