#pragma once
/// @file volume.h
/// Uniform volumes and their readers (npy, raw, vti, nrrd/nhdr, HDF5 dataset).

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "wavamr/wavelet/stream_encode.h"
#include "wavamr/wavelet/volume.h"

namespace wavamr {

/// Options for inputs that carry no header (.raw), and overrides.
struct ReadOptions {
    std::array<int, 3> dims{0, 0, 0};  ///< required for .raw
    std::string dtype;                 ///< required for .raw: uint8 int8 uint16 int16 uint32 int32 float32 float64
    std::string endian = "little";     ///< .raw byte order: little or big. Default little.
    std::string array;                 ///< .vti: point-data array to read; empty (default): the active
                                       ///< scalars, else the first one-component point-data array
};

/// Reads a uniform volume, choosing the reader by extension: .npy, .raw, .vti,
/// .nrrd/.nhdr, or "FILE.h5:/path/to/dataset" (also .hdf5).
/// A .npy of shape (nz, ny, nx) gives dims (nx, ny, nz); 2-D (ny, nx) and 1-D too.
/// .vti: point data, options.array or the active scalars (else the first
/// one-component array); origin (shifted by the extent's start) and spacing
/// carried. .nrrd/.nhdr: samples in the file's order, x fastest; spacings or
/// space directions, space origin. HDF5: a numeric dataset of rank 1-3 in C
/// order, geometry from its optional attributes `origin` and `spacing` (one
/// value, or one per axis in x, y, z order). Details: docs/inputs.md.
/// @throws InputError naming the file and the problem: missing, truncated,
///         unknown dtype, dims that do not match the data, NaN/Inf values.
Volume readVolume(const std::string& path, const ReadOptions& options = {});

/// Opens a volume to be read one z-plane at a time (encodeStream,
/// streamErrors), where its format stores whole z-planes one after another:
/// .npy in C order and .raw (pread, no mapping: file pages never count in the
/// process' resident memory), FILE.h5:/dataset (hyperslabs; a chunked
/// dataset gets a chunk cache of one layer of chunks, at most 256 MiB). Its
/// planes are the values readVolume gives, bit for bit (same conversions).
/// @param path as for readVolume. @param options as for readVolume (.raw).
/// @return the source, or null for a format that is read whole (.vti,
///         .nrrd/.nhdr, a Fortran-order .npy): use readVolume for those.
/// @throws InputError naming the file as readVolume does for what the header
///         shows (missing, bad header, size mismatch, truncated); a non-finite
///         sample is reported when its plane is read ("NaN value at sample i").
std::unique_ptr<PlaneSource> openVolumePlanes(const std::string& path, const ReadOptions& options = {});

/// True if @p path names a uniform volume by its extension (see readVolume).
bool isVolumePath(const std::string& path);

/// Writes a headerless .raw file (x fastest, little-endian), atomically.
/// @param dtype uint8 int8 uint16 int16 uint32 int32 float32 float64; integer
///        types round to nearest and clamp to their range.
/// @throws InputError for an unknown dtype, RuntimeError if the write fails.
void writeRaw(const std::string& path, const std::vector<double>& values, const std::string& dtype);

/// Writes a .npy (little-endian float32 or float64, shape (nz, ny, nx) without
/// the unit axes of 1-D/2-D volumes), atomically.
void writeNpy(const std::string& path, const std::vector<double>& values, std::array<int, 3> dims, bool float64);

}  // namespace wavamr
