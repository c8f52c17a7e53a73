#pragma once
/// @file wavelet_file.h
/// The native wavelet file *.wlt.h5 (HDF5), documented in docs/formats.md.

#include <string>

#include "wavamr/wavelet/field.h"

namespace wavamr {

/// Writes @p field atomically. Round trip with readWaveletFile is exact.
void writeWaveletFile(const std::string& path, const WaveletField& field);

/// Reads and validates a wavelet file.
/// @throws InputError naming the file: missing, not HDF5, not a wavamr wavelet
///         file, wrong version, inconsistent content.
WaveletField readWaveletFile(const std::string& path);

/// True if @p path is an HDF5 file with wavamr's wavelet-file signature.
bool isWaveletFile(const std::string& path);

}  // namespace wavamr
