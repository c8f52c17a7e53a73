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

#include <cmath>
#include <fstream>
#include <limits>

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

}  // namespace

CellMesh readVtkMesh(const std::string& path, const VtkReadOptions& options) {
    {
        std::ifstream probe(path, std::ios::binary);
        if (!probe) throw InputError(fileMessage(path, "cannot open the file"));
    }
    ErrorCatcher errors;
    vtkSmartPointer<vtkUnstructuredGrid> grid;
    vtkNew<vtkXMLFileReadTester> tester;
    tester->SetFileName(path.c_str());
    if (tester->TestReadFile()) {
        const std::string type = tester->GetFileDataType() ? tester->GetFileDataType() : "";
        if (type != "UnstructuredGrid")
            throw InputError(fileMessage(path, "is a VTK XML " + (type.empty() ? std::string("file of unknown type") : type + " file") +
                                                   ", not an unstructured grid (.vtu)"));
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

    // Points.
    m.points.resize(std::size_t(3 * nPoints));
    if (nPoints > 0) {
        vtkDataArray* pd = grid->GetPoints()->GetData();
        for (vtkIdType i = 0; i < nPoints; ++i)
            for (int a = 0; a < 3; ++a) m.points[std::size_t(3 * i + a)] = float(pd->GetComponent(i, a));
    }
    // Cells.
    vtkCellArray* cells = grid->GetCells();
    vtkNew<vtkIdTypeArray> conn;
    cells->ExportLegacyFormat(conn);  // n, ids..., n, ids...
    const vtkIdType len = conn->GetNumberOfValues();
    const bool wide = nPoints >= std::numeric_limits<std::int32_t>::max() || nCells * m.nodesPerCell >= std::numeric_limits<std::int32_t>::max();
    vtkIdType at = 0;
    for (vtkIdType c = 0; c < nCells; ++c) {
        if (at >= len || conn->GetValue(at) != m.nodesPerCell)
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
    m.values.assign(std::size_t(nPoints), 0.0);
    if (field) {
        m.fieldName = field->GetName() ? field->GetName() : "";
        for (vtkIdType i = 0; i < nPoints; ++i) m.values[std::size_t(i)] = field->GetComponent(i, 0);
    }
    m.nodeLevel.assign(std::size_t(nPoints), 0);
    if (vtkDataArray* lv = pdat->GetArray("level"))
        for (vtkIdType i = 0; i < nPoints; ++i) m.nodeLevel[std::size_t(i)] = std::uint8_t(lv->GetComponent(i, 0));
    m.cellLevel.assign(std::size_t(nCells), 0);
    if (vtkDataArray* lv = grid->GetCellData()->GetArray("level"))
        for (vtkIdType c = 0; c < nCells; ++c) m.cellLevel[std::size_t(c)] = std::uint8_t(lv->GetComponent(c, 0));
    return m;
}

}  // namespace wavamr
