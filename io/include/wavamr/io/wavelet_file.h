#pragma once
/// @file wavelet_file.h
/// The native wavelet file *.wlt.h5 (HDF5), documented in docs/formats.md.
///
/// Version 1 stores each kept detail as a uint64 index and a float64 value.
/// Version 2 (the default) codes them: per level and family, the kept points
/// as gaps between their positions on the family's lattice (LEB128 varints),
/// the values as integers of a quantisation step (zigzag varints) or as
/// float32/float64, each stream one zstd frame (quantised details that round
/// to 0 are not stored; the reader closes the set again). Version 3 (the
/// default) codes them as version 2 does, progressively: the coarse values,
/// then the details in magnitude classes from the largest down (class c:
/// 2^c eps||u|| < |d| <= 2^(c+1) eps||u||), then the points kept only for the
/// closure, each a segment; every prefix of segments is a prefix of the file's
/// 'code' dataset, and a reader that wants a larger eps reads that prefix only.
/// All three versions are read.

#include <cstdint>
#include <string>
#include <vector>

#include "wavamr/wavelet/field.h"

namespace wavamr {

/// How writeWaveletFile codes the details.
struct WaveletFileOptions {
    /// Layout version: 1 (uint64 index + float64 value per detail, the layout of
    /// wavamr before issue 16), 2 (coded) or 3 (coded, progressive by eps).
    /// Default 3.
    int version = 3;
    /// Quantisation, versions 2 and 3: each kept detail d is stored as k*q with
    /// k = round(d/q) and step q = 2*quantisation*eps*||u||, so the stored value
    /// is off by at most quantisation*eps*||u|| (the magnitude of a dropped
    /// detail when quantisation = 1). 0 keeps the values unquantised. The field's
    /// eps and normValue give eps*||u||; where that is 0 the values are not
    /// quantised. Default 0 (exact round trip).
    double quantisation = 0.0;
    /// Versions 2 and 3 with no quantisation: store values as float32 (round to
    /// nearest) instead of float64. Default false.
    bool float32Values = false;
    /// zstd compression level of the coded streams (1..19). Default 9.
    int zstdLevel = 9;
    /// Version 3: the magnitude classes are 2^classStepLog2 apart (1..8): class
    /// c holds 2^(s c) eps||u|| < |d| <= 2^(s (c+1)) eps||u||, and the prefixes
    /// complete eps, 2^s eps, 2^(2s) eps, ... Smaller steps give more prefixes,
    /// larger ones a smaller file (the split costs bits). Default 3 (factor 8).
    int classStepLog2 = 3;
};

/// The step q of @p opt for @p field (0: values not quantised).
double quantisationStep(const WaveletField& field, const WaveletFileOptions& opt);

/// The field that readWaveletFile returns for a file written from @p field
/// with @p opt: values quantised (or rounded to float32) as the file stores
/// them; with quantisation, the details that round to 0 are left out and the
/// set closed under the stencils again (the same points for quantisation <= 1,
/// possibly fewer, all of value 0, above). Its decode equals that of every kept
/// detail quantised in place. Use it to measure the error of what is written.
WaveletField codedField(const WaveletField& field, const WaveletFileOptions& opt);

/// Writes @p field atomically. Round trip with readWaveletFile is exact for
/// version 1 and for version 2 without quantisation or float32; otherwise it
/// gives codedField(field, opt).
/// @throws InputError for an unsupported version or option.
void writeWaveletFile(const std::string& path, const WaveletField& field, const WaveletFileOptions& opt = {});

/// Reads and validates a wavelet file (version 1, 2 or 3). Memory follows the
/// kept details: every allocation is checked against counts the file's own
/// sizes bound before it is made.
/// @throws InputError naming the file: missing, not HDF5, not a wavamr wavelet
///         file, unknown version, inconsistent content, corrupt coded streams.
WaveletField readWaveletFile(const std::string& path);

/// What readWaveletFile reads.
struct WaveletReadOptions {
    /// Read only what a field thresholded at this relative eps needs: for a
    /// version-3 file the shortest prefix of segments whose eps (the largest
    /// eps every detail above which it holds) is <= this one; the field then
    /// has that eps (between this one and the file's), the details of the
    /// segments not read left out (0 where the stencils still need a point).
    /// Versions 1 and 2 are read whole. 0 or at most the file's eps: all of it.
    /// Default 0.
    double eps = 0.0;
};

/// What a read read.
struct WaveletReadStats {
    std::int64_t codeBytesRead = 0;  ///< bytes of the 'code' dataset read (version 1: 0)
    std::int64_t codeBytes = 0;      ///< bytes 'code' holds
    int segmentsRead = 1, segments = 1;  ///< version 3's segments read and held (1 for versions 1 and 2)
    double eps = 0.0;                ///< eps of the field read
};

/// Reads @p path as @p opt says (a prefix of a version-3 file for a larger
/// eps). The field read at eps E from a prefix equals, bit for bit, the field
/// of the file's details with |d| > E'·||u|| (E' the prefix's eps, d the
/// encoder's detail), each quantised with the file's step, closed with zeros
/// (proof and bound in docs/algorithms.md). @param stats [out] what was read, if given.
/// @throws InputError as readWaveletFile, and for a negative or non-finite eps.
WaveletField readWaveletFile(const std::string& path, const WaveletReadOptions& opt, WaveletReadStats* stats = nullptr);

/// Array sizes of a wavelet file, read from its header (no detail data read).
struct WaveletFileSizes {
    std::int64_t coarse = 0;   ///< coarse values
    std::int64_t details = 0;  ///< kept details
    int version = 1;           ///< layout version
    /// Version 2: how the values are stored ("quantised", "float32", "float64";
    /// "float64" for version 1) and the quantisation step (0: none).
    std::string valueCoding = "float64";
    double quantStep = 0.0;
    /// Stored bytes of the coded index and value streams (version 2; 0 for 1).
    std::int64_t indexCodeBytes = 0, valueCodeBytes = 0;
    /// Version 3: per prefix of segments (the first holds the coarse values
    /// only, the last is the whole file), the eps it completes, the stored
    /// details it holds and the bytes of 'code' it takes (cumulative).
    struct Prefix {
        double eps = 0.0;
        std::int64_t details = 0, codeBytes = 0;
    };
    std::vector<Prefix> prefixes;
    /// Bytes of the file outside 'code' (header, attributes, the segment table):
    /// a prefix read needs these and its codeBytes.
    std::int64_t headerBytes = 0;
    /// Bytes a WaveletField of this file holds: 8 per coarse value, 16 per detail.
    std::int64_t fieldBytes() const { return 8 * coarse + 16 * details; }
};
/// @throws InputError if @p path is not a readable wavelet file.
WaveletFileSizes waveletFileSizes(const std::string& path);

/// True if @p path is an HDF5 file with wavamr's wavelet-file signature.
bool isWaveletFile(const std::string& path);

}  // namespace wavamr
