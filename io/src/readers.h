#pragma once
// Internal: one reader per input format, each in its own source file.
#include <string>

#include "wavamr/io/volume.h"

namespace wavamr::detail {

Volume readNpy(const std::string& path);
/// Headerless samples, x fastest; options.dims, dtype and endian say how to read them.
Volume readRaw(const std::string& path, const ReadOptions& options);
/// VTK XML image data: point data, options.array or the first scalar array.
Volume readVti(const std::string& path, const ReadOptions& options);
/// NRRD, attached (.nrrd) or detached (.nhdr) header, through vtkNrrdReader.
Volume readNrrd(const std::string& path);
/// One numeric dataset of rank 1 to 3, C order (nz, ny, nx) (see volume_hdf5.cpp
/// for the origin/spacing attributes it honours).
Volume readHdf5Dataset(const std::string& file, const std::string& dataset);

/// Converts raw samples of a named dtype ("uint8", "int16", "float32", ...,
/// with the byte order given) to doubles. @throws InputError for an unknown dtype.
void convertSamples(const std::string& file, const unsigned char* bytes, std::size_t count, const std::string& dtype,
                    bool bigEndian, double* out);
/// Bytes per sample of a dtype name; 0 if unknown.
int dtypeSize(const std::string& dtype);
/// Rejects NaN and Inf values, naming the file and the first bad index.
void checkFinite(const std::string& file, const Volume& v);

}  // namespace wavamr::detail
