// VTK unstructured-grid reader (VTK headers stay in this file).
#include "wavamr/io/vtk_read_mesh.h"

#include <vtkAlgorithm.h>
#include <vtkCallbackCommand.h>
#include <vtkExecutive.h>
#include <vtkCellArray.h>
#include <vtkCellTypes.h>
#include <vtkCommand.h>
#include <vtkDataArray.h>
#include <vtkGenericDataObjectReader.h>
#include <vtkIdTypeArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkCellData.h>
#include <vtkPoints.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkUnstructuredGridReader.h>
#include <vtkXMLFileReadTester.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "input_checks.h"
#include "wavamr/error.h"

namespace wavamr {

namespace {

/// Collects the first error VTK reports through a reader's events (an observed
/// error is not printed by VTK; VTK only raises it while warnings are displayed,
/// so they are left on).
struct ErrorCatcher {
    std::string message;
    vtkNew<vtkCallbackCommand> cb;
    ErrorCatcher() {
        cb->SetClientData(this);
        cb->SetCallback([](vtkObject*, unsigned long, void* client, void* call) {
            auto* self = static_cast<ErrorCatcher*>(client);
            if (!self->message.empty() || !call) return;
            // "ERROR: In FILE, line N\nvtkClass (0x...): what\n": keep "what".
            std::string m = static_cast<const char*>(call);
            const std::size_t at = m.rfind("): ");
            if (at != std::string::npos) m = m.substr(at + 3);
            while (!m.empty() && (m.back() == '\n' || m.back() == ' ')) m.pop_back();
            self->message = m;
        });
    }
    void watch(vtkAlgorithm* o) {
        o->AddObserver(vtkCommand::ErrorEvent, cb);
        o->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, cb);
    }
};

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

std::string vtkTypeName(int t) {
    const char* n = vtkCellTypes::GetClassNameFromTypeId(t);
    return n ? std::string(n) + " (type " + std::to_string(t) + ")" : "type " + std::to_string(t);
}

std::string dataObjectName(int t) {
    switch (t) {
        case VTK_POLY_DATA: return "polygonal data (vtkPolyData)";
        case VTK_STRUCTURED_POINTS: return "structured points";
        case VTK_STRUCTURED_GRID: return "a structured grid";
        case VTK_RECTILINEAR_GRID: return "a rectilinear grid";
        case VTK_UNSTRUCTURED_GRID: return "an unstructured grid";
        case VTK_IMAGE_DATA: return "image data";
        default: return "data object type " + std::to_string(t);
    }
}

std::vector<std::string> wordsOf(const std::string& s) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    std::string w;
    while (ss >> w) out.push_back(w);
    return out;
}

/// The legacy (pre-5.0) cell list after "CELLS n size": n records "k id1 ..
/// idk" that must fill exactly size values. VTK copies each record's k ids
/// unchecked (a k past the list read out of bounds; found by fuzz_vtk_mesh).
/// Version 5 files (OFFSETS and CONNECTIVITY follow) are not walked.
void walkLegacyCells(const std::string& path, std::ifstream& in, bool binary, std::int64_t n, std::int64_t size) {
    auto fail = [&](const std::string& what) { throw InputError(fileMessage(path, "CELLS " + std::to_string(n) + " " + std::to_string(size) + ": " + what)); };
    auto next = [&](std::int64_t& v) {
        if (binary) {
            unsigned char b[4];
            if (!in.read(reinterpret_cast<char*>(b), 4)) return false;
            v = std::int32_t(std::uint32_t(b[0]) << 24 | std::uint32_t(b[1]) << 16 | std::uint32_t(b[2]) << 8 | b[3]);
            return true;
        }
        std::string t;
        return bool(in >> t) && detail::parseInt64(t, v);
    };
    std::int64_t used = 0;
    for (std::int64_t c = 0; c < n; ++c) {
        std::int64_t k = 0;
        if (!next(k)) fail("the cell list ends early (truncated?)");
        if (k < 0 || used + 1 + k > size) fail("cell " + std::to_string(c) + " has " + std::to_string(k) + " points, past the list's " + std::to_string(size) + " values");
        for (std::int64_t i = 0; i < k; ++i) {
            std::int64_t id = 0;
            if (!next(id)) fail("the cell list ends early (truncated?)");
        }
        used += 1 + k;
    }
    if (used != size) fail("the cells fill " + std::to_string(used) + " values, not " + std::to_string(size));
    std::string rest;
    std::getline(in, rest);  // the end of the last line
}

/// Legacy .vtk: VTK's reader trusts every count it reads (POINTS -1 crashes
/// it, a huge one allocates before it reads). Every line that starts with a
/// section keyword has its counts parsed here as whole non-negative integers
/// that the file's bytes could hold (one byte a value at the least) before
/// VTK opens it.
void checkLegacyCounts(const std::string& path, std::uint64_t fileSize) {
    std::ifstream in(path, std::ios::binary);
    std::string line;
    auto fail = [&](const std::string& what) { throw InputError(fileMessage(path, what)); };
    // keyword -> which words (1-based) are counts, and how many values each counts
    struct Rule {
        std::vector<int> countWords;
        std::uint64_t valuesPer;
    };
    static const std::map<std::string, Rule> rules = {
        {"POINTS", {{1}, 3}}, {"CELLS", {{1, 2}, 1}}, {"CELL_TYPES", {{1}, 1}}, {"POINT_DATA", {{1}, 1}},
        {"CELL_DATA", {{1}, 1}}, {"OFFSETS", {{}, 1}}, {"CONNECTIVITY", {{}, 1}}, {"FIELD", {{2}, 1}},
        {"SCALARS", {{3}, 1}}, {"COLOR_SCALARS", {{2}, 1}}, {"TEXTURE_COORDINATES", {{2}, 1}}, {"LOOKUP_TABLE", {{2}, 4}}};
    int lines = 0;
    std::int64_t cellsCount = -1, typesCount = -1;
    bool binary = false, version5 = false;
    while (std::getline(in, line)) {
        if (++lines > 1 << 22) break;  // enough: the binary payload follows the keywords
        if (!line.empty() && line.back() == '\r') line.pop_back();
        const auto w = wordsOf(line);
        if (w.empty()) continue;
        if (line.find('\0') != std::string::npos && lines <= 4) fail("a NUL byte in the legacy VTK header");
        if (lines == 1) {
            // VTK reads the cells in the pre-5.0 layout whenever it cannot
            // parse the version (found by fuzz_vtk_mesh: "Version 5.)" with
            // 5.0 OFFSETS crashed it): the version must be N.M.
            const std::string tag = "# vtk DataFile Version ";
            const std::string ver = line.rfind(tag, 0) == 0 ? line.substr(tag.size()) : "";
            const auto dot = ver.find('.');
            std::int64_t major = 0, minor = 0;
            if (dot == std::string::npos || !detail::parseInt64(ver.substr(0, dot), major) || !detail::parseInt64(ver.substr(dot + 1), minor) ||
                major < 1 || minor < 0)
                fail("not a VTK file: the first line is not '# vtk DataFile Version N.M'");
            version5 = major >= 5;
        }
        if (lines == 3) binary = w[0] == "BINARY";
        const auto it = rules.find(w[0]);
        if (it == rules.end()) continue;
        for (int k : it->second.countWords) {
            if (std::size_t(k) >= w.size()) {
                if (w[0] == "SCALARS" || w[0] == "LOOKUP_TABLE") continue;  // optional component count / table name only
                fail("the legacy VTK line '" + line.substr(0, 60) + "' lacks its count");
            }
            std::int64_t n = 0;
            if (w[0] == "LOOKUP_TABLE" && !detail::parseInt64(w[std::size_t(k)], n)) continue;  // "LOOKUP_TABLE default"
            if (!detail::parseInt64(w[std::size_t(k)], n) || n < 0)
                fail("the legacy VTK line '" + line.substr(0, 60) + "' has a count that is not a non-negative integer");
            if (double(n) * double(it->second.valuesPer) > double(fileSize))
                fail("the legacy VTK line '" + line.substr(0, 60) + "' declares more values than the file's " + std::to_string(fileSize) +
                     " bytes can hold (truncated?)");
        }
        std::int64_t first = 0;
        if (w[0] == "CELLS" && cellsCount < 0 && detail::parseInt64(w[1], first)) {
            cellsCount = first;
            std::int64_t size = 0;
            if (!version5 && w.size() >= 3 && detail::parseInt64(w[2], size)) walkLegacyCells(path, in, binary, first, size);
        }
        if (w[0] == "CELL_TYPES" && typesCount < 0 && detail::parseInt64(w[1], first)) typesCount = first;
        if (w[0] == "SCALARS" && w.size() >= 4) {
            std::int64_t c = 0;
            if (!detail::parseInt64(w[3], c) || c < 1 || c > 4) fail("the legacy VTK line '" + line.substr(0, 60) + "' has 1 to 4 components");
        }
    }
    // Version 5 files count offsets (cells + 1) in CELLS, older ones cells.
    if (typesCount > 0 && cellsCount < 0) fail("CELL_TYPES " + std::to_string(typesCount) + " without a CELLS section");
    if (typesCount >= 0 && cellsCount >= 0 && cellsCount != typesCount && cellsCount != typesCount + 1)
        fail("CELLS " + std::to_string(cellsCount) + " does not match CELL_TYPES " + std::to_string(typesCount));
}

/// XML .vtu: the counts VTK sizes its arrays by (NumberOfPoints and
/// NumberOfCells of each piece, NumberOfComponents/NumberOfTuples of each
/// array) are checked as whole non-negative integers that the file could hold,
/// compressed at most 1:1100.
void checkVtuCounts(const std::string& path, std::uint64_t fileSize) {
    std::ifstream in(path, std::ios::binary);
    std::string text(static_cast<std::size_t>(std::min<std::uint64_t>(fileSize, std::uint64_t(1) << 20)), '\0');
    in.read(text.data(), std::streamsize(text.size()));
    const std::string head = text.substr(0, text.find("<AppendedData"));
    const double limit = 1100.0 * double(fileSize) + 4096;
    auto count = [&](const std::map<std::string, std::string>& tag, const char* key, const char* tagName, bool required, double most) {
        const auto it = tag.find(key);
        if (it == tag.end()) {
            if (required) throw InputError(fileMessage(path, std::string("a <") + tagName + "> without " + key));
            return;
        }
        std::int64_t n = 0;
        if (!detail::parseInt64(it->second, n) || n < 0 || double(n) > most)
            throw InputError(fileMessage(path, std::string(tagName) + " " + key + "=\"" + it->second.substr(0, 30) +
                                                   "\" (a non-negative integer the file could hold is needed)"));
    };
    for (std::size_t from = 0;;) {
        std::size_t at = 0;
        const auto piece = detail::xmlTagAttributes(path, head, "Piece", from, at);
        if (at == std::string::npos) break;
        from = at + 1;
        count(piece, "NumberOfPoints", "Piece", true, limit / 3);
        count(piece, "NumberOfCells", "Piece", true, limit);
    }
    for (std::size_t from = 0;;) {
        std::size_t at = 0;
        const auto arr = detail::xmlTagAttributes(path, head, "DataArray", from, at);
        if (at == std::string::npos) break;
        from = at + 1;
        count(arr, "NumberOfComponents", "DataArray", false, 64);
        count(arr, "NumberOfTuples", "DataArray", false, limit);
        count(arr, "offset", "DataArray", false, double(fileSize));
        const auto c = arr.find("NumberOfComponents");
        if (c != arr.end() && c->second == "0") throw InputError(fileMessage(path, "a DataArray with NumberOfComponents=\"0\""));
    }
}

}  // namespace

CellMesh readVtkMesh(const std::string& path, const VtkReadOptions& options) {
    const std::uint64_t fileSize = detail::requireRegularFile(path);  // stat first: a FIFO would block
    ErrorCatcher errors;
    vtkSmartPointer<vtkUnstructuredGrid> grid;
    vtkNew<vtkXMLFileReadTester> tester;
    tester->SetFileName(path.c_str());
    if (tester->TestReadFile()) {
        const std::string type = tester->GetFileDataType() ? tester->GetFileDataType() : "";
        if (type != "UnstructuredGrid")
            throw InputError(fileMessage(path, "is a VTK XML " + (type.empty() ? std::string("file of unknown type") : type + " file") +
                                                   ", not an unstructured grid (.vtu)"));
        checkVtuCounts(path, fileSize);
        vtkNew<vtkXMLUnstructuredGridReader> r;
        errors.watch(r);
        // XML and data errors are raised by the reader's internal parser.
        r->SetReaderErrorObserver(errors.cb);
        r->SetParserErrorObserver(errors.cb);
        r->SetFileName(path.c_str());
        r->Update();
        if (!errors.message.empty() || r->GetErrorCode() != 0)
            throw InputError(fileMessage(path, "VTK could not read it: " + (errors.message.empty() ? std::string("read error") : errors.message)));
        grid = r->GetOutput();
    } else {
        checkLegacyCounts(path, fileSize);
        vtkNew<vtkGenericDataObjectReader> g;
        g->SetFileName(path.c_str());
        const int type = g->ReadOutputType();
        if (type < 0) throw InputError(fileMessage(path, "is not a VTK file (neither XML nor legacy format)"));
        if (type != VTK_UNSTRUCTURED_GRID)
            throw InputError(fileMessage(path, "is a legacy VTK file of " + dataObjectName(type) + ", not an unstructured grid"));
        vtkNew<vtkUnstructuredGridReader> r;
        errors.watch(r);
        r->SetFileName(path.c_str());
        r->Update();
        if (!errors.message.empty())
            throw InputError(fileMessage(path, "VTK could not read it: " + errors.message));
        grid = r->GetOutput();
    }
    if (!grid) throw InputError(fileMessage(path, "VTK returned no unstructured grid"));

    CellMesh m;
    const vtkIdType nCells = grid->GetNumberOfCells();
    const vtkIdType nPoints = grid->GetNumberOfPoints();
    // One cell type, known to CellMesh.
    if (nCells > 0) {
        vtkUnsignedCharArray* types = grid->GetCellTypesArray();
        if (!types || types->GetNumberOfValues() < nCells)
            throw InputError(fileMessage(path, "the cell types do not cover the " + std::to_string(nCells) + " cells"));
        const int first = types->GetValue(0);
        for (vtkIdType c = 1; c < nCells; ++c)
            if (types->GetValue(c) != first)
                throw InputError(fileMessage(path, "holds several cell types (" + vtkTypeName(first) + " and " +
                                                       vtkTypeName(types->GetValue(c)) + "); one is needed"));
        CellType t;
        if (!knownType(first, t)) {
            if (options.requireCellType)
                throw InputError(fileMessage(path, "holds " + vtkTypeName(first) + " cells; " + cellTypeName(options.required) + " cells are required"));
            throw InputError(fileMessage(path, "holds " + vtkTypeName(first) + " cells, which wavamr does not read"));
        }
        m.cellType = t;
    } else {
        m.cellType = options.requireCellType ? options.required : CellType::Tetra;
    }
    if (options.requireCellType && m.cellType != options.required)
        throw InputError(fileMessage(path, std::string("holds ") + cellTypeName(m.cellType) + " cells; " + cellTypeName(options.required) + " cells are required"));
    m.nodesPerCell = nodesOfCellType(m.cellType);

    // Points: finite, and within float's range (they become float32).
    m.points.resize(std::size_t(3 * nPoints));
    if (nPoints > 0) {
        vtkDataArray* pd = grid->GetPoints() ? grid->GetPoints()->GetData() : nullptr;
        if (!pd || pd->GetNumberOfTuples() < nPoints || pd->GetNumberOfComponents() != 3)
            throw InputError(fileMessage(path, "the points array does not hold " + std::to_string(nPoints) + " points of 3 coordinates"));
        for (vtkIdType i = 0; i < nPoints; ++i)
            for (int a = 0; a < 3; ++a) {
                const double x = pd->GetComponent(i, a);
                if (!std::isfinite(x) || std::abs(x) > double(std::numeric_limits<float>::max()))
                    throw InputError(fileMessage(path, "point " + std::to_string(i) + " has a coordinate that is not finite in float32"));
                m.points[std::size_t(3 * i + a)] = float(x);
            }
    }
    // Cells.
    vtkCellArray* cells = grid->GetCells();
    vtkNew<vtkIdTypeArray> conn;
    // A grid without cells may have no cell array at all (found by fuzz_vtk_mesh).
    if (!cells && nCells > 0) throw InputError(fileMessage(path, "declares " + std::to_string(nCells) + " cells but holds no connectivity"));
    if (cells) cells->ExportLegacyFormat(conn);  // n, ids..., n, ids...
    const vtkIdType len = conn->GetNumberOfValues();
    const bool wide = needsWideIds(nPoints, nCells * m.nodesPerCell);
    vtkIdType at = 0;
    for (vtkIdType c = 0; c < nCells; ++c) {
        if (at + m.nodesPerCell >= len || conn->GetValue(at) != m.nodesPerCell)
            throw InputError(fileMessage(path, "cell " + std::to_string(c) + " does not have " + std::to_string(m.nodesPerCell) + " points"));
        for (int k = 1; k <= m.nodesPerCell; ++k) {
            const vtkIdType v = conn->GetValue(at + k);
            if (v < 0 || v >= nPoints) throw InputError(fileMessage(path, "cell " + std::to_string(c) + " references a missing point " + std::to_string(v)));
            if (wide) m.conn64.push_back(v);
            else m.conn32.push_back(std::int32_t(v));
        }
        at += m.nodesPerCell + 1;
    }
    // Arrays.
    vtkPointData* pdat = grid->GetPointData();
    vtkDataArray* field = nullptr;
    if (!options.fieldName.empty()) {
        field = pdat->GetArray(options.fieldName.c_str());
        if (!field) throw InputError(fileMessage(path, "has no point array named '" + options.fieldName + "'"));
    } else {
        for (int k = 0; k < pdat->GetNumberOfArrays() && !field; ++k) {
            vtkDataArray* a = pdat->GetArray(k);
            if (a && a->GetNumberOfComponents() == 1 && std::string(a->GetName() ? a->GetName() : "") != "level") field = a;
        }
    }
    // Arrays VTK read shorter than the points (a truncated or inconsistent file).
    auto checkLength = [&](vtkDataArray* a, vtkIdType n, const char* what) {
        if (a && (a->GetNumberOfTuples() < n || a->GetNumberOfComponents() < 1))
            throw InputError(fileMessage(path, std::string(what) + " array '" + (a->GetName() ? a->GetName() : "") + "' has " +
                                                   std::to_string(a->GetNumberOfTuples()) + " values for " + std::to_string(n)));
    };
    auto levelOf = [&](double x, const char* what, vtkIdType i) {
        if (!(x >= 0 && x <= 255)) throw InputError(fileMessage(path, std::string(what) + " 'level' " + std::to_string(i) + " is outside 0..255"));
        return std::uint8_t(x);
    };
    checkLength(field, nPoints, "point");
    checkLength(pdat->GetArray("level"), nPoints, "point");
    checkLength(grid->GetCellData()->GetArray("level"), nCells, "cell");
    m.values.assign(std::size_t(nPoints), 0.0);
    if (field) {
        m.fieldName = field->GetName() ? field->GetName() : "";
        for (vtkIdType i = 0; i < nPoints; ++i) m.values[std::size_t(i)] = field->GetComponent(i, 0);
    }
    m.nodeLevel.assign(std::size_t(nPoints), 0);
    if (vtkDataArray* lv = pdat->GetArray("level"))
        for (vtkIdType i = 0; i < nPoints; ++i) m.nodeLevel[std::size_t(i)] = levelOf(lv->GetComponent(i, 0), "point", i);
    m.cellLevel.assign(std::size_t(nCells), 0);
    if (vtkDataArray* lv = grid->GetCellData()->GetArray("level"))
        for (vtkIdType c = 0; c < nCells; ++c) m.cellLevel[std::size_t(c)] = levelOf(lv->GetComponent(c, 0), "cell", c);
    return m;
}

}  // namespace wavamr
