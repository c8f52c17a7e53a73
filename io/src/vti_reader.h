#pragma once
// Internal: the strict .vti (VTK XML ImageData) reader of our own, without VTK
// (docs/inputs.md, ".vti"). readVti (readers.h) is it; the pieces below are
// here for the tests.
#include <cstdint>
#include <string>
#include <vector>

namespace wavamr::detail {

/// The most a compressed block may expand, per compressor: deflate's limit is
/// 1032:1, LZ4's 255:1 (with a margin). LZMA is decoded as a stream, so its
/// output grows only as far as real data gives.
inline constexpr std::uint64_t kMaxZlibRatio = 1100;
inline constexpr std::uint64_t kMaxLz4Ratio = 256;

/// Reads base64 text from a position on (whitespace skipped). A padded group
/// ends one encoded stream and another may follow, as VTK encodes a
/// compression header and its data as two streams: the bytes are those of the
/// streams one after another.
class Base64Reader {
public:
    /// @param text the characters; [pos, end) the part to read.
    Base64Reader(const std::string& text, std::size_t pos, std::size_t end) : text_(text), pos_(pos), end_(end) {}
    /// Appends the next @p n bytes to @p out.
    /// @return false when the text ends first or holds a character outside
    ///         the alphabet (then @p out holds what was decoded).
    bool take(std::uint64_t n, std::vector<unsigned char>& out);
    /// An upper bound of the bytes still to come (3 for each 4 characters left).
    std::uint64_t maxLeft() const { return (end_ - pos_) / 4 * 3 + std::uint64_t(have_ - used_); }
private:
    bool refill();
    const std::string& text_;
    std::size_t pos_, end_;
    unsigned char group_[3] = {0, 0, 0};
    int have_ = 0, used_ = 0;
};

}  // namespace wavamr::detail
