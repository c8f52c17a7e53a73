// .vti (VTK XML ImageData) by a strict reader of our own, without VTK: VTK's
// vtkXMLImageDataReader allocates what a crafted extent or array header asks
// for before it looks at the data (the fuzz found it at 3 GB), and a check of
// the header in front of it cannot see every count it trusts. Here every count
// is compared with the bytes the file really holds before anything is sized
// by it (docs/inputs.md, ".vti").
//
// Read: one <Piece> covering the WholeExtent; point-data arrays of the types
// Int8..UInt64, Float32, Float64; format ascii, binary (inline base64) or
// appended (raw or base64); UInt32 or UInt64 headers; either byte order;
// uncompressed or compressed by vtkZLibDataCompressor, vtkLZ4DataCompressor
// or vtkLZMADataCompressor. Only the array read is decoded.
#include "vti_reader.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "input_checks.h"
#include "readers.h"
#include "wavamr/error.h"
#include "wavamr/io/volume.h"

namespace wavamr::detail {

namespace {

std::string arrayNames(const std::vector<const Element*>& arrays) {
    std::string names;
    for (const Element* a : arrays) names += std::string(names.empty() ? "" : ", ") + "'" + a->get("Name") + "'";
    return names.empty() ? "none" : names;
}


}  // namespace

Volume readVti(const std::string& path, const ReadOptions& opt) {
    VtkXmlFile f = readVtkXmlHead(path);
    const std::string& text = f.text;
    const std::vector<Element>& elements = f.elements;
    if (elements.empty() || elements[0].name != "VTKFile") refuse(path, "not a VTK XML image data file (.vti): no <VTKFile> root element");
    const Element& file = elements[0];
    if (file.get("type") != "ImageData")
        refuse(path, "a VTK XML file of type '" + file.get("type") + "', not ImageData (.vti)");
    if (f.appended == std::string::npos && !f.rootClosed) refuse(path, "truncated: the <VTKFile> element does not end");
    readVtkXmlLayout(f);
    const BinaryLayout& layout = f.layout;

    // ImageData, its one Piece, the point-data arrays.
    const Element* image = nullptr;
    const Element* piece = nullptr;
    const Element* pointData = nullptr;
    std::vector<const Element*> pointArrays;
    for (const Element& e : elements) {
        if (e.name == "ImageData") {
            if (image || e.parent != "VTKFile") refuse(path, "more than one <ImageData>, or one outside <VTKFile>");
            image = &e;
        } else if (e.name == "Piece") {
            if (piece) refuse(path, "more than one <Piece> (one whole piece is read)");
            if (e.parent != "ImageData") refuse(path, "a <Piece> outside <ImageData>");
            piece = &e;
        } else if (e.name == "PointData" && e.parent == "Piece") {
            if (pointData) refuse(path, "more than one <PointData> in the piece");
            pointData = &e;
        } else if (e.name == "DataArray" && e.parent == "PointData") {
            pointArrays.push_back(&e);
            // Every point array's type and format are checked, read or not
            // (cell and field data are not read: any type there).
            if (dtypeOfVtkName(e.get("type")).empty())
                refuse(path, "array '" + e.get("Name") + "' has an unknown type '" + e.get("type") + "'");
            const std::string format = e.get("format");
            if (format != "ascii" && format != "binary" && format != "appended")
                refuse(path, "array '" + e.get("Name") + "' has format '" + format + "' (ascii, binary or appended)");
        }
    }
    if (!image) refuse(path, "no <ImageData> element");
    const std::vector<double> ext = numbersOf(path, "WholeExtent", image->get("WholeExtent"), 6);
    std::array<std::int64_t, 3> dims{};
    for (int a = 0; a < 3; ++a) {
        for (int s = 0; s < 2; ++s) {
            const double e = ext[std::size_t(2 * a + s)];
            if (e != std::floor(e) || std::abs(e) > double(1 << 30))
                refuse(path, "WholeExtent holds " + std::to_string(e) + " (integers within +-2^30 needed)");
        }
        const std::int64_t lo = std::int64_t(ext[std::size_t(2 * a)]), hi = std::int64_t(ext[std::size_t(2 * a + 1)]);
        dims[std::size_t(a)] = hi - lo + 1;
        if (dims[std::size_t(a)] < 1)
            refuse(path, "zero-size axis " + std::string(1, char('x' + a)) + " (extent " + std::to_string(lo) + ".." + std::to_string(hi) + ")");
    }
    std::array<double, 3> origin{0, 0, 0}, spacing{1, 1, 1};
    if (image->attrs.count("Origin")) {
        const auto o = numbersOf(path, "Origin", image->get("Origin"), 3);
        std::copy(o.begin(), o.end(), origin.begin());
    }
    if (image->attrs.count("Spacing")) {
        const auto sp = numbersOf(path, "Spacing", image->get("Spacing"), 3);
        std::copy(sp.begin(), sp.end(), spacing.begin());
    }
    if (image->attrs.count("Direction")) {
        const auto d = numbersOf(path, "Direction", image->get("Direction"), 9);
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c)
                if (std::abs(d[std::size_t(3 * r + c)] - (r == c ? 1.0 : 0.0)) > 1e-12)
                    refuse(path, "rotated image data (a Direction other than the identity) is not supported");
    }
    // A whole extent that does not start at 0 moves the first sample.
    for (int a = 0; a < 3; ++a) origin[std::size_t(a)] += ext[std::size_t(2 * a)] * spacing[std::size_t(a)];
    checkGeometry(path, dims, origin, spacing);
    if (!piece) refuse(path, "no <Piece> in the image data");
    if (numbersOf(path, "Piece Extent", piece->get("Extent"), 6) != ext)
        refuse(path, "the piece's Extent differs from the WholeExtent (one whole piece is read)");
    const std::uint64_t count = std::uint64_t(dims[0]) * std::uint64_t(dims[1]) * std::uint64_t(dims[2]);

    // The array: named, else the active scalars, else the first with one component.
    auto componentsOf = [&](const Element& a) {
        std::int64_t comps = 1;
        if (a.attrs.count("NumberOfComponents") && (!parseInt64(a.get("NumberOfComponents"), comps) || comps < 1 || comps > 64))
            refuse(path, "array '" + a.get("Name") + "' has NumberOfComponents '" + a.get("NumberOfComponents") + "'");
        return comps;
    };
    const Element* array = nullptr;
    for (const Element* a : pointArrays) componentsOf(*a);
    if (!opt.array.empty()) {
        for (const Element* a : pointArrays)
            if (!array && a->get("Name") == opt.array) array = a;
        if (!array) refuse(path, "no point-data array named '" + opt.array + "' (it has " + arrayNames(pointArrays) + ")");
    } else {
        const std::string active = pointData ? pointData->get("Scalars") : "";
        for (const Element* a : pointArrays)
            if (!array && !active.empty() && a->get("Name") == active) array = a;
        for (const Element* a : pointArrays)
            if (!array && componentsOf(*a) == 1) array = a;
        if (!array)
            refuse(path, "no one-component point-data array (point arrays: " + arrayNames(pointArrays) + "; cell data is not read)");
    }
    const std::string name = array->get("Name");
    if (componentsOf(*array) != 1)
        refuse(path, "array '" + name + "' has " + std::to_string(componentsOf(*array)) + " components; a volume needs one");

    Volume v;
    for (int a = 0; a < 3; ++a) {
        v.dims[std::size_t(a)] = int(dims[std::size_t(a)]);
        v.origin[std::size_t(a)] = origin[std::size_t(a)];
        v.spacing[std::size_t(a)] = spacing[std::size_t(a)];
    }
    v.dtype = dtypeOfVtkName(array->get("type"));
    if (!name.empty()) v.name = name;
    const std::string format = array->get("format");
    const std::uint64_t need = checkedMul(path, count, std::uint64_t(dtypeSize(v.dtype)), "the array's size");
    auto streamOf = [&](const Element& a) { return f.streamOf(a); };
    // Every binary point array's header must fit in the file, read or not
    // (VTK read them all: a file truncated in another array was refused).
    for (const Element* a : pointArrays)
        if (a != array && a->get("format") != "ascii") {
            ByteStream s = streamOf(*a);
            skimBinaryArray(path, a->get("Name"), s, layout);
        }
    std::vector<unsigned char> bytes;
    if (format == "ascii") {
        parseAscii(path, name, text, array->textBegin, array->textEnd, v.dtype, count, v.values);
    } else {
        ByteStream s = streamOf(*array);
        bytes = binaryArray(path, name, s, layout, need);
    }
    if (format != "ascii") {
        v.values.resize(std::size_t(count));
        convertSamples(path, bytes.data(), std::size_t(count), v.dtype, layout.bigEndian, v.values.data());
    }
    checkFinite(path, v);
    return v;
}


}  // namespace wavamr::detail
