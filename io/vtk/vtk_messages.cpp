#include "vtk_messages.h"

#include <vtkLogger.h>
#include <vtkObjectFactory.h>
#include <vtkOutputWindow.h>
#include <vtkSmartPointer.h>

#include <vtkErrorCode.h>

#include <cerrno>
#include <cstring>
#include <mutex>

#include "wavamr/io/quiet.h"

namespace wavamr {

namespace {

/// Keeps the first error and warning; prints nothing.
class CollectingWindow : public vtkOutputWindow {
public:
    static CollectingWindow* New() { return new CollectingWindow; }
    void DisplayText(const char*) override {}
    void DisplayErrorText(const char* t) override {
        // The executive's "returned failure for request: vtkInformation (...)"
        // dump says only that the algorithm failed; the algorithm's own error
        // says why.
        if (firstError.empty() && t && !std::strstr(t, "returned failure for request")) firstError = t;
    }
    void DisplayWarningText(const char*) override {}
    void DisplayGenericWarningText(const char*) override {}
    void DisplayDebugText(const char*) override {}
    std::string firstError;
};

/// "ERROR: In /path/vtkXMLWriter.cxx, line 123\nvtkXMLUnstructuredGridWriter (0x55): Error writing ..." -> "Error writing ..."
std::string gist(std::string m) {
    const auto close = m.find("): ");
    if (m.compare(0, 6, "ERROR:") == 0 && close != std::string::npos) m = m.substr(close + 3);
    while (!m.empty() && (m.back() == '\n' || m.back() == ' ')) m.pop_back();
    for (char& c : m)
        if (c == '\n') c = ' ';
    return m;
}

}  // namespace

struct VtkMessages::State {
    vtkOutputWindow* previous = nullptr;
    vtkSmartPointer<CollectingWindow> window;
    vtkLogger::Verbosity verbosity = vtkLogger::VERBOSITY_OFF;
};

VtkMessages::VtkMessages() : s_(new State) {
    s_->previous = vtkOutputWindow::GetInstance();
    s_->previous->Register(nullptr);
    s_->window = vtkSmartPointer<CollectingWindow>::New();
    s_->verbosity = vtkLogger::GetCurrentVerbosityCutoff();
    vtkOutputWindow::SetInstance(s_->window);
    // VTK 9 also logs every error and warning to stderr before the window sees it.
    vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF);
}

VtkMessages::~VtkMessages() {
    vtkLogger::SetStderrVerbosity(s_->verbosity);
    vtkOutputWindow::SetInstance(s_->previous);
    s_->previous->UnRegister(nullptr);
    delete s_;
}

std::string VtkMessages::firstError() const { return gist(s_->window->firstError); }

void quietVtkMessages() {
    static std::once_flag once;
    std::call_once(once, [] {
        // A window that drops everything: a scope that wants the text
        // (VtkMessages, the readers') installs its own on top.
        vtkSmartPointer<CollectingWindow> silent = vtkSmartPointer<CollectingWindow>::New();
        vtkOutputWindow::SetInstance(silent);
        vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF);
    });
}

}  // namespace wavamr

namespace wavamr {
std::string vtkWriteFailure(unsigned long code, int err, const std::string& vtkMessage) {
    // errno is only trusted where VTK says the stream failed, and only for the
    // causes a failed write has (a stale ENOTTY or ENOENT says nothing).
    const bool writeCause = err == EFBIG || err == ENOSPC || err == EDQUOT || err == EIO;
    std::string m;
    if (code == vtkErrorCode::OutOfDiskSpaceError || (writeCause && code != vtkErrorCode::NoError))
        return std::string("cannot write the file: ") + (writeCause ? std::strerror(err) : "out of disk space");  // VTK's text names the temporary
    else if (code == vtkErrorCode::CannotOpenFileError)
        m = "cannot create the file";
    else
        m = std::string("VTK could not write the file: ") + vtkErrorCode::GetStringFromErrorCode(code);
    if (!vtkMessage.empty()) m += " (VTK: " + vtkMessage + ")";
    return m;
}
}  // namespace wavamr
