// .vtu (VTK XML UnstructuredGrid) by a strict reader of our own, without VTK
// (vtk_ugrid.h): VTK's vtkXMLUnstructuredGridReader crashed on NumberOfCells="-1"
// and trusts the sizes in array headers. Here the XML head is parsed strictly
// (vtk_xml.h) and every array's length is what the piece's counts need, its
// bytes within the file, before anything is sized by it.
#include <cstring>

#include "input_checks.h"
#include "readers.h"
#include "vtk_ugrid.h"
#include "vtk_xml.h"
#include "wavamr/error.h"

namespace wavamr::detail {

namespace {

/// Decodes the DataArray @p a: @p tuples tuples of @p comps components.
/// Integers come back in @p ints (when @p asIntegers), other values in @p reals.
struct ArrayReader {
    const VtkXmlFile& f;

    int components(const Element& a) const {
        std::int64_t comps = 1;
        if (a.attrs.count("NumberOfComponents") && (!parseInt64(a.get("NumberOfComponents"), comps) || comps < 1 || comps > 64))
            refuse(f.path, "array '" + a.get("Name") + "' has NumberOfComponents '" + a.get("NumberOfComponents").substr(0, 30) + "' (1 to 64)");
        return int(comps);
    }
    std::string dtype(const Element& a) const {
        const std::string t = dtypeOfVtkName(a.get("type"));
        if (t.empty()) refuse(f.path, "array '" + a.get("Name") + "' has type '" + a.get("type").substr(0, 30) + "', which is not read (Int8..UInt64, Float32, Float64)");
        return t;
    }
    void checkFormat(const Element& a) const {
        const std::string format = a.get("format");
        if (format != "ascii" && format != "binary" && format != "appended")
            refuse(f.path, "array '" + a.get("Name") + "' has format '" + format.substr(0, 30) + "' (ascii, binary or appended)");
    }
    /// The value count: @p tuples * components; NumberOfTuples, when given, must be @p tuples.
    std::uint64_t count(const Element& a, std::uint64_t tuples, const std::string& needs) const {
        if (a.attrs.count("NumberOfTuples")) {
            std::int64_t t = -1;
            if (!parseInt64(a.get("NumberOfTuples"), t) || t < 0 || std::uint64_t(t) != tuples)
                refuse(f.path, "array '" + a.get("Name") + "' has NumberOfTuples=\"" + a.get("NumberOfTuples").substr(0, 30) + "\", " + needs + " needs " +
                                   std::to_string(tuples));
        }
        return checkedMul(f.path, tuples, std::uint64_t(components(a)), "array '" + a.get("Name") + "' length");
    }
    /// Decodes @p n values; for ascii, doubles; for binary, the raw bytes.
    void read(const Element& a, std::uint64_t n, const std::string& needs, std::vector<double>* reals, std::vector<std::int64_t>* ints) const {
        const std::string name = a.get("Name"), t = dtype(a);
        checkFormat(a);
        if (a.get("format") == "ascii") {
            std::vector<double> v;
            parseAscii(f.path, name, f.text, a.textBegin, a.textEnd, t, n, v, needs);
            if (ints) *ints = integersOf(f.path, name, v);
            else *reals = std::move(v);
            return;
        }
        ByteStream s = f.streamOf(a);
        const std::uint64_t need = checkedMul(f.path, n, std::uint64_t(dtypeSize(t)), "array '" + name + "' size");
        const std::vector<unsigned char> bytes = binaryArray(f.path, name, s, f.layout, need, needs);
        if (ints) {
            *ints = integersOf(f.path, name, bytes.data(), n, t, f.layout.bigEndian);
        } else {
            reals->resize(std::size_t(n));
            convertSamples(f.path, bytes.data(), std::size_t(n), t, f.layout.bigEndian, reals->data());
        }
    }
    /// Checks an array that is not decoded: its type, format and (binary) that its bytes lie within the file.
    void skim(const Element& a) const {
        dtype(a);
        checkFormat(a);
        components(a);
        if (a.get("format") == "ascii") return;
        ByteStream s = f.streamOf(a);
        skimBinaryArray(f.path, a.get("Name"), s, f.layout);
    }
};

}  // namespace

UGrid readVtuGrid(const std::string& path, const UGridArrayFilter& want) {
    VtkXmlFile f = readVtkXmlHead(path);
    const std::vector<Element>& el = f.elements;
    if (el.empty() || el[0].name != "VTKFile") refuse(path, "is not a VTK file (no <VTKFile> root element)");
    const std::string type = el[0].get("type");
    if (type != "UnstructuredGrid")
        refuse(path, "is a VTK XML " + (type.empty() ? std::string("file of unknown type") : type.substr(0, 40) + " file") +
                         ", not an unstructured grid (.vtu)");
    if (f.appended == std::string::npos && !f.rootClosed) refuse(path, "truncated: the <VTKFile> element does not end");
    readVtkXmlLayout(f);

    // The grid, its one piece, the piece's sections.
    std::size_t grid = std::size_t(-1), piece = std::size_t(-1);
    for (std::size_t i = 0; i < el.size(); ++i) {
        if (el[i].name == "UnstructuredGrid") {
            if (grid != std::size_t(-1) || el[i].parentIndex != 0) refuse(path, "more than one <UnstructuredGrid>, or one outside <VTKFile>");
            grid = i;
        } else if (el[i].name == "Piece") {
            if (el[i].parentIndex != grid || grid == std::size_t(-1)) refuse(path, "a <Piece> outside <UnstructuredGrid>");
            if (piece != std::size_t(-1)) refuse(path, "more than one <Piece> (one piece is read; write the grid as one piece)");
            piece = i;
        }
    }
    if (grid == std::size_t(-1)) refuse(path, "no <UnstructuredGrid> element");
    if (piece == std::size_t(-1)) refuse(path, "no <Piece> in the unstructured grid");
    UGrid g;
    auto countOf = [&](const char* key, std::uint64_t most) {
        std::int64_t n = -1;
        const auto it = el[piece].attrs.find(key);
        if (it == el[piece].attrs.end()) refuse(path, std::string("a <Piece> without ") + key);
        // A value takes a byte at the least, compressed at most 1:1100.
        if (!parseInt64(it->second, n) || n < 0 || std::uint64_t(n) > most)
            refuse(path, std::string("Piece ") + key + "=\"" + it->second.substr(0, 30) + "\" (a non-negative integer the file could hold is needed)");
        return n;
    };
    const std::uint64_t most = kMaxZlibRatio * f.fileSize + 4096;
    g.points = countOf("NumberOfPoints", most / 3);
    g.cells = countOf("NumberOfCells", most);

    // Sections of the piece (each once) and their arrays, in file order.
    std::size_t section[4] = {std::size_t(-1), std::size_t(-1), std::size_t(-1), std::size_t(-1)};
    static const char* const sectionNames[4] = {"PointData", "CellData", "Points", "Cells"};
    for (std::size_t i = 0; i < el.size(); ++i)
        for (int s = 0; s < 4; ++s)
            if (el[i].name == sectionNames[s] && el[i].parentIndex == piece) {
                if (section[s] != std::size_t(-1)) refuse(path, std::string("more than one <") + sectionNames[s] + "> in the piece");
                section[s] = i;
            }
    std::vector<const Element*> arrays[4];
    for (const Element& e : el) {
        if (e.name != "DataArray") continue;
        bool placed = false;
        for (int s = 0; s < 4; ++s)
            if (section[s] != std::size_t(-1) && e.parentIndex == section[s]) arrays[s].push_back(&e), placed = true;
        // Field data (of the grid) is not read; a DataArray anywhere else is not VTK's layout.
        if (!placed && e.parent != "FieldData") refuse(path, "a <DataArray> inside <" + e.parent + ">, not in a piece's section");
    }
    const ArrayReader r{f};

    // Points: one array of 3 components.
    if (arrays[2].size() > 1) refuse(path, "<Points> holds " + std::to_string(arrays[2].size()) + " arrays, not one");
    if (arrays[2].empty()) {
        if (g.points > 0) refuse(path, "the piece has " + std::to_string(g.points) + " points but no <Points> array");
    } else {
        const Element& a = *arrays[2][0];
        if (r.components(a) != 3) refuse(path, "the points array has " + std::to_string(r.components(a)) + " components, not 3");
        r.read(a, r.count(a, std::uint64_t(g.points), "NumberOfPoints"), "NumberOfPoints", &g.coords, nullptr);
    }

    // Cells: connectivity, offsets (the end of each cell), types.
    const Element* cellArray[3] = {nullptr, nullptr, nullptr};
    static const char* const cellNames[3] = {"connectivity", "offsets", "types"};
    for (const Element* a : arrays[3]) {
        const std::string n = a->get("Name");
        bool known = false;
        for (int k = 0; k < 3; ++k)
            if (n == cellNames[k]) {
                if (cellArray[k]) refuse(path, "two <Cells> arrays named '" + n + "'");
                cellArray[k] = a;
                known = true;
            }
        if (!known) {
            if (n != "faces" && n != "faceoffsets") refuse(path, "an unknown <Cells> array '" + n.substr(0, 40) + "'");
            r.skim(*a);  // polyhedra's faces: their type is refused below
        }
    }
    if (g.cells > 0 || cellArray[0] || cellArray[1] || cellArray[2]) {
        for (int k = 0; k < 3; ++k)
            if (!cellArray[k]) refuse(path, std::string("the <Cells> have no '") + cellNames[k] + "' array");
        for (int k = 0; k < 3; ++k)
            if (r.components(*cellArray[k]) != 1) refuse(path, std::string("the '") + cellNames[k] + "' array has more than one component");
        std::vector<std::int64_t> ends, types;
        r.read(*cellArray[1], r.count(*cellArray[1], std::uint64_t(g.cells), "NumberOfCells"), "NumberOfCells", nullptr, &ends);
        r.read(*cellArray[2], r.count(*cellArray[2], std::uint64_t(g.cells), "NumberOfCells"), "NumberOfCells", nullptr, &types);
        const std::int64_t length = ends.empty() ? 0 : ends.back();
        if (length < 0) refuse(path, "the last cell ends at " + std::to_string(length));
        r.read(*cellArray[0], r.count(*cellArray[0], std::uint64_t(length), "the last offset"), "the last offset", nullptr, &g.connectivity);
        g.offsets.reserve(ends.size() + 1);
        g.offsets.push_back(0);
        g.offsets.insert(g.offsets.end(), ends.begin(), ends.end());
        g.types.resize(types.size());
        for (std::size_t c = 0; c < types.size(); ++c) {
            if (types[c] < 0 || types[c] > 255) refuse(path, "cell " + std::to_string(c) + " has type " + std::to_string(types[c]) + " (0 to 255)");
            g.types[c] = std::uint8_t(types[c]);
        }
    } else {
        g.offsets = {0};
    }

    // Point and cell data: the arrays asked for, decoded; the others checked.
    for (int s = 0; s < 2; ++s)
        for (const Element* a : arrays[s]) {
            const bool point = s == 0;
            const std::string name = a->get("Name");
            const int comps = r.components(*a);
            if (want && !want(point, name, comps)) {
                r.skim(*a);
                continue;
            }
            UGridArray out;
            out.name = name;
            out.dtype = r.dtype(*a);
            out.components = comps;
            const char* needs = point ? "NumberOfPoints" : "NumberOfCells";
            r.read(*a, r.count(*a, std::uint64_t(point ? g.points : g.cells), needs), needs, &out.values, nullptr);
            (point ? g.pointData : g.cellData).push_back(std::move(out));
        }
    checkGrid(path, g);
    return g;
}

}  // namespace wavamr::detail
