#pragma once
/// @file quiet.h
/// Library noise stays out of stderr (docs/reliability.md): VTK's output
/// window and log lines (vtkInformation dumps included), HDF5's error stack
/// printing and OpenVDB's log. Errors of these libraries reach the user only
/// as wavamr's own messages (the readers and writers turn a failure into an
/// InputError or RuntimeError naming the file and the cause).

namespace wavamr {

/// Silences VTK, HDF5 and OpenVDB output for the whole process; idempotent.
/// The command line calls it first. Thread-safe.
void quietLibraryMessages();

}  // namespace wavamr
