#pragma once
// Coding of the kept details of a WaveletField (wavelet file version 2; layout
// in docs/formats.md): per level j and family f, the kept points as gaps
// between their positions on the family's lattice, and the values as
// quantised integers or floats; each stream one zstd frame.
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "wavamr/wavelet/field.h"

namespace wavamr::code {

/// How the values are stored.
enum class ValueCoding { Quantised, Float32, Float64 };
const char* valueCodingName(ValueCoding c);
/// @throws InputError naming @p file for an unknown name.
ValueCoding parseValueCoding(const std::string& file, const std::string& name);

/// The lattice of the points of level j, family f: per axis the stride on the
/// fine grid, which level-j indices it holds (all, even or odd) and how many.
struct Lattice {
    int stride[3];
    int mode[3];    // 0: every level-j index, 1: even ones, 2: odd ones
    std::int64_t n[3];
    std::int64_t size() const { return n[0] * n[1] * n[2]; }
};
Lattice lattice(const GridHierarchy& g, int j, int f);


/// The index stream before compression: for each group (levels 1..J, families
/// 1..7) its count, then the gaps between its lattice positions; LEB128 varints.
std::vector<std::uint8_t> encodeIndices(const WaveletField& f);
/// Rebuilds index and groupOffset of @p f (grid set) from the decompressed
/// @p bytes, which must hold @p total kept points.
/// @throws InputError naming @p file on any inconsistency.
void decodeIndices(const std::string& file, std::int64_t total, const std::vector<std::uint8_t>& bytes, WaveletField& f);

/// Quantised integer of each value: round(d / q).
std::vector<std::int64_t> quantise(const std::vector<double>& values, double q);
/// Step of the coarse values where the details' step is @p q: the power of two
/// at or below q/1024 (the coarse values are few, and an error in them reaches
/// every point; a power of two keeps integers and other short binary fractions,
/// a constant field's samples for one, exact).
inline double coarseStep(double q) { return std::ldexp(1.0, std::ilogb(q / 1024)); }
/// The value stream before compression: the first @p head values (the coarse
/// ones) quantised with coarseStep(q), the others with q (Quantised).
std::vector<std::uint8_t> encodeValues(const std::vector<double>& values, std::size_t head, ValueCoding c, double q);
/// Values from the decompressed stream. @throws InputError naming @p file.
std::vector<double> decodeValues(const std::string& file, const std::vector<std::uint8_t>& bytes, std::int64_t count, std::size_t head,
                                 ValueCoding c, double q);

/// One zstd frame of @p bytes at @p level.
std::vector<std::uint8_t> compress(const std::vector<std::uint8_t>& bytes, int level);
/// Decompresses one frame that must hold exactly @p expected bytes; the output
/// grows as data arrive, so a frame that lies about its size allocates no more
/// than it really holds (up to @p expected).
/// @throws InputError naming @p file and @p what: not a zstd frame, truncated, wrong size.
std::vector<std::uint8_t> decompress(const std::string& file, const std::string& what, const std::vector<std::uint8_t>& frame,
                                     std::int64_t expected);

}  // namespace wavamr::code
