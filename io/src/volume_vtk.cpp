// .vti and .nrrd/.nhdr volumes through VTK's own readers (vtkXMLImageDataReader,
// vtkNrrdReader). VTK reports problems through error events rather than
// exceptions, and leaves garbage in the output when it does: every error event
// of the reader and its executive is caught here and turned into an InputError.
#include <vtkCommand.h>
#include <vtkDataArray.h>
#include <vtkExecutive.h>
#include <vtkImageData.h>
#include <vtkLogger.h>
#include <vtkMatrix3x3.h>
#include <vtkNrrdReader.h>
#include <vtkOutputWindow.h>
#include <vtkPointData.h>
#include <vtkSmartPointer.h>
#include <vtkXMLImageDataReader.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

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

void checkReadable(const std::string& path) {
    std::error_code ec;
    const auto st = std::filesystem::status(path, ec);
    if (ec || !std::filesystem::exists(st)) throw InputError(fileMessage(path, "cannot open the file (missing)"));
    if (!std::filesystem::is_regular_file(st)) throw InputError(fileMessage(path, "not a regular file"));
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) throw InputError(fileMessage(path, "cannot open the file (unreadable)"));
    std::fclose(f);
}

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
    checkReadable(path);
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

namespace {

/// The few header fields VTK's NRRD reader reinterprets (see readNrrd).
struct NrrdHeader {
    int dimension = 0;
    std::vector<long long> sizes;
    std::vector<double> spacing;  // per axis; 0 where the header gives none
    std::string space;
};

std::vector<std::string> splitWords(const std::string& s) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    std::string w;
    while (ss >> w) out.push_back(w);
    return out;
}

NrrdHeader parseNrrdHeader(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    NrrdHeader h;
    std::string line;
    std::size_t bytes = 0;
    while (std::getline(in, line) && bytes < (1u << 20)) {
        bytes += line.size() + 1;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.empty()) break;  // end of an attached header
        const auto colon = line.find(": ");
        if (line[0] == '#' || colon == std::string::npos) continue;
        const std::string field = line.substr(0, colon), value = line.substr(colon + 2);
        if (field == "dimension") h.dimension = std::atoi(value.c_str());
        else if (field == "sizes")
            for (const auto& w : splitWords(value)) h.sizes.push_back(std::atoll(w.c_str()));
        else if (field == "spacings")
            for (const auto& w : splitWords(value)) h.spacing.push_back(w == "nan" || w == "NaN" ? 0.0 : std::atof(w.c_str()));
        else if (field == "space directions") {
            h.spacing.clear();
            for (const auto& w : splitWords(value)) {
                if (w == "none") {
                    h.spacing.push_back(0.0);
                    continue;
                }
                std::string t = w;
                for (char& c : t)
                    if (c == '(' || c == ')' || c == ',') c = ' ';
                double sum = 0;
                for (const auto& x : splitWords(t)) sum += std::atof(x.c_str()) * std::atof(x.c_str());
                h.spacing.push_back(std::sqrt(sum));
            }
        } else if (field == "space") h.space = value;
    }
    return h;
}

}  // namespace

// vtkNrrdReader reinterprets two things, both undone here so that the volume
// holds the samples in the file's order, x fastest, as the NRRD format defines:
//  - it takes a fastest axis of 9 samples or fewer as vector components: for a
//    header of dimension <= 3 those are the x axis of a scalar volume;
//  - for the spaces left-anterior-superior / LAS / 3D-left-handed it reads the
//    rows bottom-up (FileLowerLeft off), mirroring y: the rows are put back.
Volume readNrrd(const std::string& path) {
    checkReadable(path);
    QuietScope quiet;
    auto reader = vtkSmartPointer<vtkNrrdReader>::New();
    auto errors = vtkSmartPointer<ErrorCatcher>::New();
    errors->watch(reader);
    if (!reader->CanReadFile(path.c_str())) throw InputError(fileMessage(path, "not a NRRD file (no NRRD000x magic line)"));
    const NrrdHeader header = parseNrrdHeader(path);
    // Checked here because vtkNrrdReader crashes on some of these.
    if (header.dimension < 1 || header.dimension > 4 || header.sizes.size() != std::size_t(header.dimension))
        throw InputError(fileMessage(path, "the header needs 'dimension' 1 to 3 and as many 'sizes'"));
    for (long long n : header.sizes)
        if (n < 1) throw InputError(fileMessage(path, "zero-size axis in 'sizes'"));
    if (header.dimension == 4) throw InputError(fileMessage(path, "4-D or vector samples; a volume needs 1 to 3 scalar axes"));
    if (header.dimension == 1 || (header.dimension == 2 && header.sizes[0] <= 9))
        throw InputError(fileMessage(path, "VTK's NRRD reader cannot read 1-D data (nor 2-D data with 9 samples or fewer "
                                           "along x); write it as .npy or .raw instead"));
    reader->SetFileName(path.c_str());
    reader->Update();
    // vtkImageReader's words, as an error or only a warning, for a data file
    // shorter than the header says.
    const std::array<const std::string*, 4> messages{&errors->firstError, &errors->firstWarning, &quiet.firstError(), &quiet.firstWarning()};
    for (const std::string* m : messages)
        if (m->find("File operation failed") != std::string::npos)
            throw InputError(fileMessage(path, "truncated: the data is shorter than the header's sizes and type need"));
    if (!errors->firstError.empty()) throw InputError(fileMessage(path, errors->firstError));
    if (reader->GetErrorCode() != 0 || !quiet.firstError().empty())
        throw InputError(fileMessage(path, "VTK could not read the file (corrupt or truncated)"));
    vtkImageData* img = reader->GetOutput();
    vtkDataArray* array = img && img->GetPointData() ? img->GetPointData()->GetScalars() : nullptr;
    if (!array) throw InputError(fileMessage(path, "no samples in the file"));

    const int comps = array->GetNumberOfComponents();
    if (comps > 1 && !(header.dimension >= 1 && header.dimension <= 3 && header.sizes.size() == std::size_t(header.dimension) &&
                       header.sizes[0] == comps))
        throw InputError(fileMessage(path, "vector samples (" + std::to_string(comps) + " components); a volume needs one"));
    // Geometry and values as VTK sees them, then back to the file's frame.
    Volume v;
    int ext[6];
    img->GetExtent(ext);
    std::array<int, 3> vtkDims{};
    for (int a = 0; a < 3; ++a) vtkDims[a] = ext[2 * a + 1] - ext[2 * a] + 1;
    v.dtype = dtypeOf(path, array->GetDataType());
    const std::size_t n = std::size_t(array->GetNumberOfTuples()) * std::size_t(comps);
    if (n != std::size_t(vtkDims[0]) * vtkDims[1] * vtkDims[2] * comps || n == 0)
        throw InputError(fileMessage(path, "zero-size axis or sample count that does not match the sizes"));
    v.values.resize(n);
    switch (array->GetDataType()) {
        vtkTemplateMacro(copyValues(static_cast<const VTK_TT*>(array->GetVoidPointer(0)), n, v.values.data()));
    }
    std::string space = header.space;
    for (char& c : space) c = char(std::tolower(static_cast<unsigned char>(c)));
    if (space == "left-anterior-superior" || space == "las" || space == "3d-left-handed") {
        const std::size_t row = std::size_t(vtkDims[0]) * comps;
        for (int k = 0; k < vtkDims[2]; ++k)
            for (int j = 0; j < vtkDims[1] / 2; ++j) {
                double* a = v.values.data() + (std::size_t(k) * vtkDims[1] + j) * row;
                double* b = v.values.data() + (std::size_t(k) * vtkDims[1] + (vtkDims[1] - 1 - j)) * row;
                std::swap_ranges(a, a + row, b);
            }
    }
    const double* o = img->GetOrigin();
    const double* s = img->GetSpacing();
    if (comps == 1) {
        v.dims = vtkDims;
        for (int a = 0; a < 3; ++a) v.spacing[a] = s[a], v.origin[a] = o[a];
    } else {
        // x came out as components: sizes and spacings from the header itself.
        v.dims = {1, 1, 1};
        for (int a = 0; a < header.dimension; ++a) {
            v.dims[a] = int(header.sizes[std::size_t(a)]);
            const double sp = std::size_t(a) < header.spacing.size() ? header.spacing[std::size_t(a)] : 0.0;
            v.spacing[a] = sp > 0 ? sp : 1.0;
        }
        for (int a = 0; a < 3; ++a) v.origin[a] = o[a];
    }
    for (int a = 0; a < 3; ++a)
        if (!(v.spacing[a] > 0) || !std::isfinite(v.spacing[a]) || !std::isfinite(v.origin[a]))
            throw InputError(fileMessage(path, "spacing must be positive and finite"));
    checkFinite(path, v);
    return v;
}

}  // namespace wavamr::detail
