#pragma once
// Internal: VTK's error and warning output captured while a writer runs, so
// that it never reaches stderr and its gist can go into our own message.
#include <string>

namespace wavamr {

/// While alive, VTK's output window and its logger's stderr sink are replaced
/// by a collector (nested scopes restore what they found).
class VtkMessages {
public:
    VtkMessages();
    ~VtkMessages();
    VtkMessages(const VtkMessages&) = delete;
    VtkMessages& operator=(const VtkMessages&) = delete;
    /// The first error VTK reported, without its "ERROR: In FILE, line N / vtkClass (0x...):" prefix; "" if none.
    std::string firstError() const;

private:
    struct State;
    State* s_;
};

}  // namespace wavamr

namespace wavamr {
/// The message of a failed VTK write: "cannot write the file: CAUSE" where VTK
/// ran out of disk space (CAUSE from @p err, the errno after the write), else
/// "VTK could not write the file: CODE"; VTK's own first error appended.
std::string vtkWriteFailure(unsigned long vtkErrorCode, int err, const std::string& vtkMessage);
}  // namespace wavamr
