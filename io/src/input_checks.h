#pragma once
// Internal: the checks every reader makes before it allocates or hands bytes
// to a library (docs/inputs.md, "What the readers refuse").
#include <array>
#include <cstdint>
#include <map>
#include <string>

namespace wavamr::detail {

/// The largest magnitude a coordinate (origin, origin + spacing * points) may
/// have, and the smallest spacing: squares and reciprocals of coordinates stay
/// finite in double precision, as the samplers and exporters need.
inline constexpr double kMaxCoordinate = 1e100;
inline constexpr double kMinSpacing = 1e-100;
/// The most samples a volume (or a dataset read whole) may declare: 2^40.
inline constexpr std::uint64_t kMaxSamples = std::uint64_t(1) << 40;

/// Stats @p path without opening it (a FIFO would block an open).
/// @return its size in bytes.
/// @throws InputError naming the file: missing, not a regular file (FIFO,
///         device, folder), unreadable.
std::uint64_t requireRegularFile(const std::string& path);

/// a * b, or an InputError naming @p file and @p what when it overflows 64 bits.
std::uint64_t checkedMul(const std::string& file, std::uint64_t a, std::uint64_t b, const std::string& what);

/// Checks dims (1..INT_MAX each, product <= kMaxSamples when @p dense), and
/// origin and spacing: finite, spacing in [kMinSpacing, kMaxCoordinate], and
/// every coordinate origin + spacing * (dims - 1) within +-kMaxCoordinate.
/// @param dense false for sparse data (a *.wlt.h5 at 16384^3 holds what it
///        keeps, not the grid): no limit on the product.
/// @throws InputError naming @p file and the axis.
void checkGeometry(const std::string& file, const std::array<std::int64_t, 3>& dims, const std::array<double, 3>& origin,
                   const std::array<double, 3>& spacing, bool dense = true);
void checkGeometry(const std::string& file, const std::array<int, 3>& dims, const std::array<double, 3>& origin,
                   const std::array<double, 3>& spacing, bool dense = true);

/// Parses a whole decimal integer (optional sign, digits, nothing else).
/// @return false when @p text is not one or it overflows 64 bits.
bool parseInt64(const std::string& text, std::int64_t& out);
/// Parses a whole finite or non-finite double (strtod over the whole text).
bool parseDouble(const std::string& text, double& out);

/// The attributes of the first tag <name ...> in @p text at or after @p from,
/// as written (no entity decoding). @param at [out] where the tag starts, or
/// npos when there is none. @throws InputError naming @p path for a tag that
/// does not end or a malformed attribute.
std::map<std::string, std::string> xmlTagAttributes(const std::string& path, const std::string& text, const std::string& name,
                                                    std::size_t from, std::size_t& at);

}  // namespace wavamr::detail
