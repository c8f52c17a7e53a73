#pragma once
/// @file quiet.h
/// Library noise stays out of stderr (docs/reliability.md): VTK's output
/// window and log lines (vtkInformation dumps included), HDF5's error stack
/// printing and OpenVDB's log. Errors of these libraries reach the user only
/// as wavamr's own messages (the readers and writers turn a failure into an
/// InputError or RuntimeError naming the file and the cause).
/// Each function is idempotent and thread-safe; each lives in the target that
/// links its library.

namespace wavamr {

/// HDF5's automatic error-stack printing off (wavamr::io).
void quietHdf5Messages();
/// VTK's output window replaced by a silent one and its stderr log off (wavamr::io_vtk).
void quietVtkMessages();
/// OpenVDB's log at Fatal only (wavamr::io_vdb).
void quietOpenVdbMessages();
/// All three (wavamr::pipeline, which links every format). The command line
/// calls it first.
void quietLibraryMessages();

}  // namespace wavamr
