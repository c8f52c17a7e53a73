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

/// Array sizes of a wavelet file, read from its header (no data read).
struct WaveletFileSizes {
    std::int64_t coarse = 0;   ///< coarse values
    std::int64_t details = 0;  ///< kept details
    /// Bytes a WaveletField of this file holds: 8 per coarse value, 16 per detail.
    std::int64_t fieldBytes() const { return 8 * coarse + 16 * details; }
};
/// @throws InputError if @p path is not a readable wavelet file.
WaveletFileSizes waveletFileSizes(const std::string& path);

/// True if @p path is an HDF5 file with wavamr's wavelet-file signature.
bool isWaveletFile(const std::string& path);

}  // namespace wavamr
