#pragma once
// Internal: one reader per input format, each in its own source file.
#include <string>

#include "wavamr/io/volume.h"

namespace wavamr::detail {

Volume readNpy(const std::string& path);
Volume readRaw(const std::string& path, const ReadOptions& options);
Volume readVti(const std::string& path);
Volume readNrrd(const std::string& path);
/// @param spec "FILE.h5:/dataset"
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
