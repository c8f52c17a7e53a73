// .vti volumes through VTK's own reader (vtkXMLImageDataReader), after a
// strict check of the XML header (checkVtiHeader); NRRD has its own reader
// (volume_nrrd.cpp). VTK reports problems through error events rather than
// exceptions, and leaves garbage in the output when it does: every error event
// of the reader and its executive is caught here and turned into an InputError.
#include <vtkCommand.h>
#include <vtkDataArray.h>
#include <vtkExecutive.h>
#include <vtkImageData.h>
#include <vtkLogger.h>
#include <vtkMatrix3x3.h>
#include <vtkOutputWindow.h>
#include <vtkPointData.h>
#include <vtkSmartPointer.h>
#include <vtkXMLImageDataReader.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "input_checks.h"
#include "readers.h"
#include "wavamr/error.h"
#include "wavamr/io/volume.h"

namespace wavamr::detail {

namespace {

/// Collects the error (and swallows the warning) events of a VTK object, so
/// that nothing is printed and the first error becomes our message.
class ErrorCatcher : public vtkCommand {
public:
    static ErrorCatcher* New() { return new ErrorCatcher; }
    void Execute(vtkObject*, unsigned long event, void* data) override {
        const std::string text = data ? cleanMessage(static_cast<const char*>(data)) : "";
        if (event == vtkCommand::WarningEvent) {
            if (firstWarning.empty()) firstWarning = text;
            return;
        }
        if (firstError.empty()) firstError = text.empty() ? "unknown VTK error" : text;
    }
    void watch(vtkAlgorithm* alg) {
        for (vtkObject* o : {static_cast<vtkObject*>(alg), static_cast<vtkObject*>(alg->GetExecutive())}) {
            o->AddObserver(vtkCommand::ErrorEvent, this);
            o->AddObserver(vtkCommand::WarningEvent, this);
        }
    }
    std::string firstError, firstWarning;

private:
    // "ERROR: In file.cxx, line N\nvtkClass (0x...): text\n\n" -> "text"
    static std::string cleanMessage(std::string m) {
        const auto paren = m.find("): ");
        if (paren != std::string::npos) m = m.substr(paren + 3);
        while (!m.empty() && (m.back() == '\n' || m.back() == ' ')) m.pop_back();
        for (char& c : m)
            if (c == '\n') c = ' ';
        return m;
    }
};

/// While alive, VTK's global output window is one that keeps quiet: messages of
/// objects the reader creates inside (the XML parser, generic warnings) would
/// otherwise go to the terminal. Their first error is kept.
class QuietOutputWindow : public vtkOutputWindow {
public:
    static QuietOutputWindow* New() { return new QuietOutputWindow; }
    void DisplayText(const char*) override {}
    void DisplayErrorText(const char* t) override {
        if (firstError.empty() && t) firstError = t;
    }
    void DisplayWarningText(const char* t) override {
        if (firstWarning.empty() && t) firstWarning = t;
    }
    void DisplayGenericWarningText(const char* t) override { DisplayWarningText(t); }
    void DisplayDebugText(const char*) override {}
    std::string firstError, firstWarning;
};

class QuietScope {
public:
    QuietScope()
        : previous_(vtkOutputWindow::GetInstance()),
          quiet_(vtkSmartPointer<QuietOutputWindow>::New()),
          verbosity_(vtkLogger::GetCurrentVerbosityCutoff()) {
        previous_->Register(nullptr);
        vtkOutputWindow::SetInstance(quiet_);
        // VTK 9 also logs every error and warning to stderr before the window sees it.
        vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF);
    }
    ~QuietScope() {
        vtkLogger::SetStderrVerbosity(verbosity_);
        vtkOutputWindow::SetInstance(previous_);
        previous_->UnRegister(nullptr);
    }
    const std::string& firstError() const { return quiet_->firstError; }
    const std::string& firstWarning() const { return quiet_->firstWarning; }
private:
    vtkOutputWindow* previous_;
    vtkSmartPointer<QuietOutputWindow> quiet_;
    vtkLogger::Verbosity verbosity_;
};

std::string dtypeOf(const std::string& path, int vtkType) {
    switch (vtkType) {
        case VTK_UNSIGNED_CHAR: return "uint8";
        case VTK_CHAR:
        case VTK_SIGNED_CHAR: return "int8";
        case VTK_UNSIGNED_SHORT: return "uint16";
        case VTK_SHORT: return "int16";
        case VTK_UNSIGNED_INT: return "uint32";
        case VTK_INT: return "int32";
        case VTK_UNSIGNED_LONG:
        case VTK_UNSIGNED_LONG_LONG: return "uint64";
        case VTK_LONG:
        case VTK_LONG_LONG:
        case VTK_ID_TYPE: return "int64";
        case VTK_FLOAT: return "float32";
        case VTK_DOUBLE: return "float64";
        default: throw InputError(fileMessage(path, "unsupported VTK sample type " + std::to_string(vtkType)));
    }
}

template <class T>
void copyValues(const T* in, std::size_t n, double* out) {
    for (std::size_t i = 0; i < n; ++i) out[i] = double(in[i]);
}

/// Geometry, values and sample type of one point-data array of an image.
Volume toVolume(const std::string& path, vtkImageData* img, vtkDataArray* array) {
    int ext[6];
    img->GetExtent(ext);
    Volume v;
    for (int a = 0; a < 3; ++a) {
        v.dims[a] = ext[2 * a + 1] - ext[2 * a] + 1;
        if (v.dims[a] <= 0)
            throw InputError(fileMessage(path, "zero-size axis " + std::string(1, char('x' + a)) + " (extent " +
                                                   std::to_string(ext[2 * a]) + ".." + std::to_string(ext[2 * a + 1]) + ")"));
    }
    vtkMatrix3x3* dir = img->GetDirectionMatrix();
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            if (dir && std::abs(dir->GetElement(r, c) - (r == c ? 1.0 : 0.0)) > 1e-12)
                throw InputError(fileMessage(path, "rotated image data (a Direction other than the identity) is not supported"));
    const double* o = img->GetOrigin();
    const double* s = img->GetSpacing();
    for (int a = 0; a < 3; ++a) {
        if (!(s[a] > 0) || !std::isfinite(s[a]) || !std::isfinite(o[a]))
            throw InputError(fileMessage(path, "spacing must be positive and finite (axis " + std::string(1, char('x' + a)) +
                                                   " has " + std::to_string(s[a]) + ")"));
        v.spacing[a] = s[a];
        // A whole extent that does not start at 0 moves the first sample.
        v.origin[a] = o[a] + ext[2 * a] * s[a];
    }
    if (array->GetNumberOfComponents() != 1)
        throw InputError(fileMessage(path, std::string("array '") + (array->GetName() ? array->GetName() : "") + "' has " +
                                               std::to_string(array->GetNumberOfComponents()) +
                                               " components; a volume needs one"));
    if (array->GetNumberOfTuples() != v.count())
        throw InputError(fileMessage(path, "array has " + std::to_string(array->GetNumberOfTuples()) + " values, the extent needs " +
                                               std::to_string(v.count())));
    v.dtype = dtypeOf(path, array->GetDataType());
    if (array->GetName() && *array->GetName()) v.name = array->GetName();
    v.values.resize(std::size_t(v.count()));
    if (array->HasStandardMemoryLayout()) {
        switch (array->GetDataType()) {
            vtkTemplateMacro(copyValues(static_cast<const VTK_TT*>(array->GetVoidPointer(0)), v.values.size(), v.values.data()));
        }
    } else {
        for (std::size_t i = 0; i < v.values.size(); ++i) v.values[i] = array->GetTuple1(vtkIdType(i));
    }
    checkFinite(path, v);
    return v;
}

std::vector<double> numbersOf(const std::string& path, const std::string& what, const std::string& value, std::size_t n) {
    std::vector<double> out;
    std::stringstream ss(value);
    std::string w;
    while (ss >> w) {
        double x = 0;
        if (!parseDouble(w, x) || !std::isfinite(x))
            throw InputError(fileMessage(path, what + " holds '" + w.substr(0, 30) + "', not a finite number"));
        out.push_back(x);
    }
    if (out.size() != n) throw InputError(fileMessage(path, what + " has " + std::to_string(out.size()) + " values, expected " + std::to_string(n)));
    return out;
}

int vtkTypeWidth(const std::string& t) {
    if (t == "Int8" || t == "UInt8" || t == "Char" || t == "UChar") return 1;
    if (t == "Int16" || t == "UInt16") return 2;
    if (t == "Int32" || t == "UInt32" || t == "Float32") return 4;
    if (t == "Int64" || t == "UInt64" || t == "Float64") return 8;
    return 0;
}

/// The checks of docs/inputs.md (.vti) on the XML text, before VTK sees the
/// file: extents within +-2^30 and sane, geometry finite, one piece that
/// covers the whole extent, point arrays of known types, and each raw
/// appended array's declared length (and, compressed, its blocks) within the
/// file and equal to what the extent needs.
void checkVtiHeader(const std::string& path, std::uint64_t fileSize) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(fileMessage(path, "cannot open the file (unreadable)"));
    std::string text(static_cast<std::size_t>(std::min<std::uint64_t>(fileSize, std::uint64_t(1) << 20)), '\0');
    in.read(text.data(), std::streamsize(text.size()));
    const std::size_t appended = text.find("<AppendedData");
    const std::string head = text.substr(0, appended);
    std::size_t at = 0;
    const auto file = xmlTagAttributes(path, head, "VTKFile", 0, at);
    if (at == std::string::npos) throw InputError(fileMessage(path, "not a VTK XML image data file (.vti): no <VTKFile> tag in its first MiB"));
    auto get = [](const std::map<std::string, std::string>& m, const char* k, const std::string& dflt = "") {
        const auto it = m.find(k);
        return it == m.end() ? dflt : it->second;
    };
    const std::string headerType = get(file, "header_type", "UInt32");
    if (headerType != "UInt32" && headerType != "UInt64") throw InputError(fileMessage(path, "header_type '" + headerType + "' (UInt32 or UInt64)"));
    const bool bigEndian = get(file, "byte_order", "LittleEndian") == "BigEndian";
    const bool compressed = !get(file, "compressor").empty();
    const auto image = xmlTagAttributes(path, head, "ImageData", 0, at);
    if (at == std::string::npos) throw InputError(fileMessage(path, "no <ImageData> tag in its first MiB"));
    const std::vector<double> ext = numbersOf(path, "WholeExtent", get(image, "WholeExtent"), 6);
    std::array<std::int64_t, 3> dims{};
    for (int a = 0; a < 3; ++a) {
        for (int s = 0; s < 2; ++s) {
            const double e = ext[std::size_t(2 * a + s)];
            if (e != std::floor(e) || std::abs(e) > double(1 << 30))
                throw InputError(fileMessage(path, "WholeExtent holds " + std::to_string(e) + " (integers within +-2^30 needed)"));
        }
        dims[std::size_t(a)] = std::int64_t(ext[std::size_t(2 * a + 1)]) - std::int64_t(ext[std::size_t(2 * a)]) + 1;
        if (dims[std::size_t(a)] < 1)
            throw InputError(fileMessage(path, "zero-size axis " + std::string(1, char('x' + a)) + " (extent " +
                                                   std::to_string(std::int64_t(ext[std::size_t(2 * a)])) + ".." +
                                                   std::to_string(std::int64_t(ext[std::size_t(2 * a + 1)])) + ")"));
    }
    std::array<double, 3> origin{0, 0, 0}, spacing{1, 1, 1};
    if (image.count("Origin")) {
        const auto o = numbersOf(path, "Origin", get(image, "Origin"), 3);
        std::copy(o.begin(), o.end(), origin.begin());
    }
    if (image.count("Spacing")) {
        const auto sp = numbersOf(path, "Spacing", get(image, "Spacing"), 3);
        std::copy(sp.begin(), sp.end(), spacing.begin());
    }
    if (image.count("Direction")) numbersOf(path, "Direction", get(image, "Direction"), 9);
    for (int a = 0; a < 3; ++a) origin[std::size_t(a)] += ext[std::size_t(2 * a)] * spacing[std::size_t(a)];
    checkGeometry(path, dims, origin, spacing);
    std::size_t pieceAt = 0;
    const auto piece = xmlTagAttributes(path, head, "Piece", 0, pieceAt);
    if (pieceAt == std::string::npos) throw InputError(fileMessage(path, "no <Piece> in the image data"));
    if (numbersOf(path, "Piece Extent", get(piece, "Extent"), 6) != ext)
        throw InputError(fileMessage(path, "the piece's Extent differs from the WholeExtent (one whole piece is read)"));
    std::size_t second = 0;
    xmlTagAttributes(path, head, "Piece", pieceAt + 1, second);
    if (second != std::string::npos) throw InputError(fileMessage(path, "more than one <Piece> (one whole piece is read)"));
    const std::uint64_t count = std::uint64_t(dims[0]) * std::uint64_t(dims[1]) * std::uint64_t(dims[2]);

    // The appended section: '_' then the arrays' bytes.
    std::uint64_t dataStart = 0;
    bool rawAppended = false;
    if (appended != std::string::npos) {
        std::size_t aa = 0;
        const auto ad = xmlTagAttributes(path, text, "AppendedData", appended, aa);
        rawAppended = get(ad, "encoding") == "raw";
        const auto underscore = text.find('_', text.find('>', aa));
        if (underscore == std::string::npos) throw InputError(fileMessage(path, "truncated: no '_' starts the appended data"));
        dataStart = underscore + 1;
    }
    const int hw = headerType == "UInt64" ? 8 : 4;
    auto readWord = [&](std::uint64_t pos) -> std::uint64_t {
        unsigned char b[8] = {};
        if (pos + std::uint64_t(hw) > fileSize)
            throw InputError(fileMessage(path, "truncated: the appended data ends inside an array's header"));
        in.clear();
        in.seekg(std::streamoff(pos));
        in.read(reinterpret_cast<char*>(b), hw);
        std::uint64_t v = 0;
        for (int k = 0; k < hw; ++k) v |= std::uint64_t(b[bigEndian ? hw - 1 - k : k]) << (8 * k);
        return v;
    };
    for (std::size_t from = 0;;) {
        std::size_t da = 0;
        const auto arr = xmlTagAttributes(path, head, "DataArray", from, da);
        if (da == std::string::npos) break;
        from = da + 1;
        const std::string name = get(arr, "Name");
        const int width = vtkTypeWidth(get(arr, "type"));
        if (width == 0) throw InputError(fileMessage(path, "array '" + name + "' has an unknown type '" + get(arr, "type") + "'"));
        std::int64_t comps = 1;
        if (arr.count("NumberOfComponents") && (!parseInt64(get(arr, "NumberOfComponents"), comps) || comps < 1 || comps > 64))
            throw InputError(fileMessage(path, "array '" + name + "' has NumberOfComponents '" + get(arr, "NumberOfComponents") + "'"));
        const std::string format = get(arr, "format");
        if (format != "ascii" && format != "binary" && format != "appended")
            throw InputError(fileMessage(path, "array '" + name + "' has format '" + format + "' (ascii, binary or appended)"));
        if (format != "appended") continue;
        if (appended == std::string::npos) throw InputError(fileMessage(path, "array '" + name + "' is appended but there is no <AppendedData>"));
        std::int64_t offset = -1;
        if (!parseInt64(get(arr, "offset"), offset) || offset < 0)
            throw InputError(fileMessage(path, "array '" + name + "' has offset '" + get(arr, "offset") + "'"));
        if (!rawAppended) continue;  // base64: VTK's decoder counts what it gets (checked after the read)
        // Only point arrays need to match the extent; cell arrays have one value less per axis.
        const std::uint64_t need = checkedMul(path, checkedMul(path, count, std::uint64_t(comps), "an array's size"),
                                              std::uint64_t(width), "an array's size");
        const std::uint64_t pos = dataStart + std::uint64_t(offset);
        std::uint64_t stored = 0, expanded = 0, headerBytes = std::uint64_t(hw);
        if (!compressed) {
            expanded = stored = readWord(pos);
        } else {
            const std::uint64_t blocks = readWord(pos), blockSize = readWord(pos + hw), last = readWord(pos + 2 * std::uint64_t(hw));
            if (blocks > (fileSize / std::uint64_t(hw)))
                throw InputError(fileMessage(path, "truncated: array '" + name + "' declares " + std::to_string(blocks) + " compressed blocks"));
            headerBytes = std::uint64_t(hw) * (3 + blocks);
            for (std::uint64_t b = 0; b < blocks; ++b) {
                const std::uint64_t c = readWord(pos + std::uint64_t(hw) * (3 + b));
                if (c > fileSize) throw InputError(fileMessage(path, "truncated: array '" + name + "' has a block longer than the file"));
                stored += c;
            }
            expanded = blocks == 0 ? 0 : (blocks - 1) * blockSize + (last ? last : blockSize);
            if (blockSize > (std::uint64_t(1) << 40) || last > blockSize)
                throw InputError(fileMessage(path, "array '" + name + "' has a bad compression header"));
        }
        const bool pointArray = head.rfind("<PointData", da) != std::string::npos &&
                                head.rfind("<PointData", da) > (head.rfind("</PointData", da) == std::string::npos ? 0 : head.rfind("</PointData", da));
        if (pointArray && expanded != need)
            throw InputError(fileMessage(path, "array '" + name + "' declares " + std::to_string(expanded) + " bytes, the extent needs " +
                                                   std::to_string(need)));
        if (pos + headerBytes + stored > fileSize)
            throw InputError(fileMessage(path, "truncated: array '" + name + "' needs " + std::to_string(stored) + " bytes at byte " +
                                                   std::to_string(pos + headerBytes) + ", the file has " + std::to_string(fileSize)));
    }
}

std::string arrayNames(vtkPointData* pd) {
    std::string names;
    for (int i = 0; i < pd->GetNumberOfArrays(); ++i) {
        const char* n = pd->GetArrayName(i);
        names += std::string(names.empty() ? "" : ", ") + "'" + (n ? n : "") + "'";
    }
    return names.empty() ? "none" : names;
}

}  // namespace

Volume readVti(const std::string& path, const ReadOptions& opt) {
    checkVtiHeader(path, requireRegularFile(path));
    QuietScope quiet;
    auto reader = vtkSmartPointer<vtkXMLImageDataReader>::New();
    auto errors = vtkSmartPointer<ErrorCatcher>::New();
    errors->watch(reader);
    if (!reader->CanReadFile(path.c_str()))
        throw InputError(fileMessage(path, "not a VTK XML image data file (.vti)"));
    reader->SetFileName(path.c_str());
    reader->Update();
    if (!errors->firstError.empty()) throw InputError(fileMessage(path, errors->firstError));
    if (reader->GetErrorCode() != 0 || !quiet.firstError().empty())
        throw InputError(fileMessage(path, "VTK could not read the file (corrupt or truncated)"));
    vtkImageData* img = reader->GetOutput();
    vtkPointData* pd = img ? img->GetPointData() : nullptr;
    if (!pd) throw InputError(fileMessage(path, "no image data in the file"));
    vtkDataArray* array = nullptr;
    if (!opt.array.empty()) {
        array = pd->GetArray(opt.array.c_str());
        if (!array)
            throw InputError(fileMessage(path, "no point-data array named '" + opt.array + "' (it has " + arrayNames(pd) + ")"));
    } else {
        array = pd->GetScalars();
        for (int i = 0; !array && i < pd->GetNumberOfArrays(); ++i)
            if (pd->GetArray(i) && pd->GetArray(i)->GetNumberOfComponents() == 1) array = pd->GetArray(i);
        if (!array)
            throw InputError(fileMessage(path, "no one-component point-data array (point arrays: " + arrayNames(pd) +
                                                   "; cell data is not read)"));
    }
    return toVolume(path, img, array);
}

}  // namespace wavamr::detail
