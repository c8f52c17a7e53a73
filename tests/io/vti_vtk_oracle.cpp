// The oracle of the .vti tests: VTK's own vtkXMLImageDataReader, as the
// volume loader used it before it got a reader of its own (io/src/vti_reader.cpp).
// Only valid files are given to it (VTK is not safe on crafted ones).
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

#include "vti_vtk_oracle.h"
#include "wavamr/error.h"

namespace wavamr::test {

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

Volume readVtiWithVtk(const std::string& path, const ReadOptions& opt) {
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

}  // namespace wavamr::test
