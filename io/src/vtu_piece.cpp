// VTK XML .vtu pieces and .pvtu without VTK (vtu_piece.h).
#include "wavamr/io/vtu_piece.h"

#include <cstdint>
#include <cstring>
#include <sstream>

#include "wavamr/error.h"
#include "wavamr/atomic_file.h"
#include "xml_util.h"

namespace wavamr {

namespace {

/// One appended array: its XML attributes and where its bytes come from.
struct Appended {
    std::string tag;   // the DataArray element without offset
    const void* data;  // nullptr: made by fill
    std::uint64_t bytes;
};

}  // namespace

void writeVtuPiece(const std::string& path, const CellMesh& m, const std::string& shownAs) {
    const std::int64_t nodes = m.nodeCount(), cells = m.cellCount(), npc = m.nodesPerCell;
    const bool wide = m.wideIds();
    const char* idType = wide ? "Int64" : "Int32";
    const std::string name = detail::xmlEscape(m.fieldName);
    // Offsets (end of each cell) and types are made in batches while writing.
    std::vector<Appended> arrays = {
        {"<DataArray type=\"Float64\" Name=\"" + name + "\" format=\"appended\"", m.values.data(), std::uint64_t(nodes) * 8},
        {"<DataArray type=\"UInt8\" Name=\"level\" format=\"appended\"", m.nodeLevel.data(), std::uint64_t(nodes)},
        {"<DataArray type=\"UInt8\" Name=\"level\" format=\"appended\"", m.cellLevel.data(), std::uint64_t(cells)},
        {"<DataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"appended\"", m.points.data(), std::uint64_t(nodes) * 12},
        {std::string("<DataArray type=\"") + idType + "\" Name=\"connectivity\" format=\"appended\"",
         wide ? static_cast<const void*>(m.conn64.data()) : static_cast<const void*>(m.conn32.data()), std::uint64_t(cells * npc) * (wide ? 8 : 4)},
        {std::string("<DataArray type=\"") + idType + "\" Name=\"offsets\" format=\"appended\"", nullptr, std::uint64_t(cells) * (wide ? 8 : 4)},
        {"<DataArray type=\"UInt8\" Name=\"types\" format=\"appended\"", nullptr, std::uint64_t(cells)},
    };
    std::vector<std::uint64_t> offset(arrays.size());
    std::uint64_t at = 0;
    for (std::size_t i = 0; i < arrays.size(); ++i) {
        offset[i] = at;
        at += 8 + arrays[i].bytes;
    }
    auto element = [&](std::size_t i) { return "        " + arrays[i].tag + " offset=\"" + std::to_string(offset[i]) + "\"/>\n"; };
    std::ostringstream x;
    x << "<?xml version=\"1.0\"?>\n"
      << "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
      << "  <UnstructuredGrid>\n"
      << "    <Piece NumberOfPoints=\"" << nodes << "\" NumberOfCells=\"" << cells << "\">\n"
      << "      <PointData Scalars=\"" << name << "\">\n" << element(0) << element(1) << "      </PointData>\n"
      << "      <CellData>\n" << element(2) << "      </CellData>\n"
      << "      <Points>\n" << element(3) << "      </Points>\n"
      << "      <Cells>\n" << element(4) << element(5) << element(6) << "      </Cells>\n"
      << "    </Piece>\n  </UnstructuredGrid>\n  <AppendedData encoding=\"raw\">\n   _";
    CheckedFile f(path, shownAs);
    f.write(x.str());
    constexpr std::int64_t batch = 1 << 20;
    std::vector<char> buf;
    for (std::size_t i = 0; i < arrays.size(); ++i) {
        const std::uint64_t n = arrays[i].bytes;
        f.write(&n, 8);
        if (arrays[i].data) {
            f.write(arrays[i].data, std::size_t(n));
        } else if (i == 5) {  // offsets: (c + 1) * npc
            for (std::int64_t c0 = 0; c0 < cells; c0 += batch) {
                const std::int64_t c1 = std::min(cells, c0 + batch);
                buf.resize(std::size_t(c1 - c0) * (wide ? 8 : 4));
                for (std::int64_t c = c0; c < c1; ++c) {
                    if (wide) {
                        const std::int64_t v = (c + 1) * npc;
                        std::memcpy(buf.data() + (c - c0) * 8, &v, 8);
                    } else {
                        const std::int32_t v = std::int32_t((c + 1) * npc);
                        std::memcpy(buf.data() + (c - c0) * 4, &v, 4);
                    }
                }
                f.write(buf.data(), buf.size());
            }
        } else {  // types
            for (std::int64_t c0 = 0; c0 < cells; c0 += batch) {
                const std::int64_t c1 = std::min(cells, c0 + batch);
                buf.assign(std::size_t(c1 - c0), char(std::uint8_t(m.cellType)));
                f.write(buf.data(), buf.size());
            }
        }
    }
    f.write(std::string("\n  </AppendedData>\n</VTKFile>\n"));
    f.close();
}

void writePvtu(const std::string& path, const CellMesh& m, const std::vector<std::string>& pieces, const std::string& shownAs) {
    const std::string name = detail::xmlEscape(m.fieldName);
    const char* idType = m.wideIds() ? "Int64" : "Int32";
    std::ostringstream x;
    x << "<?xml version=\"1.0\"?>\n"
      << "<VTKFile type=\"PUnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
      << "  <PUnstructuredGrid GhostLevel=\"0\">\n"
      << "    <PPointData Scalars=\"" << name << "\">\n"
      << "      <PDataArray type=\"Float64\" Name=\"" << name << "\"/>\n"
      << "      <PDataArray type=\"UInt8\" Name=\"level\"/>\n"
      << "    </PPointData>\n"
      << "    <PCellData>\n      <PDataArray type=\"UInt8\" Name=\"level\"/>\n    </PCellData>\n"
      << "    <PPoints>\n      <PDataArray type=\"Float32\" NumberOfComponents=\"3\"/>\n    </PPoints>\n"
      << "    <PCells>\n      <PDataArray type=\"" << idType << "\" Name=\"connectivity\"/>\n"
      << "      <PDataArray type=\"" << idType << "\" Name=\"offsets\"/>\n"
      << "      <PDataArray type=\"UInt8\" Name=\"types\"/>\n    </PCells>\n";
    for (const std::string& p : pieces) x << "    <Piece Source=\"" << detail::xmlEscape(p) << "\"/>\n";
    x << "  </PUnstructuredGrid>\n</VTKFile>\n";
    CheckedFile f(path, shownAs);
    f.write(x.str());
    f.close();
}

}  // namespace wavamr
