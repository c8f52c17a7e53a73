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

namespace wavamr::code {

/// Version 3 (progressive): the kept details are split into magnitude classes
/// from the top. Class c >= 0 holds the details with
/// 2^c·eps·||u|| < |d| <= 2^(c+1)·eps·||u|| (the top class everything above
/// its lower edge); kClosureClass the points kept only for the stencils'
/// closure (|d| <= eps·||u||); kCoarseClass the segment of the coarse values.
/// The file's last segment holds class 0 and the closure together (a read at
/// the file's own eps needs both).
constexpr int kClosureClass = -1;
constexpr int kCoarseClass = -2;
/// Largest class (2^62 times the threshold: more than any finite detail needs).
constexpr int kMaxClass = 62;
/// The class of a detail of magnitude @p a where the threshold is @p unit
/// (eps·||u|| > 0): the c with ldexp(unit, c) < a <= ldexp(unit, c + 1),
/// kClosureClass for a <= unit.
/// @p shift: classes 2^shift apart (class c: ldexp(unit, shift·c) < a <= ldexp(unit, shift·(c+1))).
int magnitudeClass(double a, double unit, int shift = 1);
/// Smallest |k| a quantised detail of class @p c can have (step @p q, threshold
/// @p unit), less one for rounding: |d| > ldexp(unit, c) gives
/// |round(d/q)| >= round(ldexp(unit, c)/q) in exact arithmetic.
std::int64_t classFloor(int c, double unit, double q, int shift = 1);
/// Quantised integers of one class as varints of 2·(|k| − floor) + sign.
/// @pre |k| >= floor for every k.
std::vector<std::uint8_t> encodeClassValues(const std::vector<std::int64_t>& k, std::int64_t floor);
/// Inverse of encodeClassValues, times @p q. @throws InputError naming @p file.
std::vector<double> decodeClassValues(const std::string& file, const std::vector<std::uint8_t>& bytes, std::int64_t count,
                                      std::int64_t floor, double q);

/// One zstd frame written in parts: part p of the output is what the
/// compressor emits once the p-th input is in and flushed (ZSTD_e_flush), so
/// parts 0..p alone decompress to inputs 0..p. The last part ends the frame
/// (content size and checksum). One history for the whole frame: the parts
/// compress as one stream would, up to a block header per flush.
std::vector<std::vector<std::uint8_t>> compressInParts(const std::vector<std::vector<std::uint8_t>>& inputs, int level);

/// Decompresses the parts of a compressInParts frame one after the other.
class PartDecoder {
public:
    /// @p what names the stream in messages; @p total: the bytes the whole
    /// frame must hold (checked against the frame's header on the first part).
    PartDecoder(std::string file, std::string what, std::int64_t total);
    ~PartDecoder();
    PartDecoder(const PartDecoder&) = delete;
    PartDecoder& operator=(const PartDecoder&) = delete;
    /// The next part, which must decompress to exactly @p expected bytes;
    /// @p last: it must end the frame (its checksum then checked).
    /// @throws InputError naming the file and the stream: not zstd, damaged,
    ///         more or fewer bytes than expected, a frame that ends early or late.
    std::vector<std::uint8_t> next(const std::uint8_t* part, std::size_t size, std::int64_t expected, bool last);

private:
    std::string file_, what_;
    void* ctx_ = nullptr;
    std::int64_t total_ = 0;
    bool ended_ = false, first_ = true;
};

}  // namespace wavamr::code
