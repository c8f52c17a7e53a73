#pragma once
// STAND-IN for wavelet/include/wavamr/wavelet/sparse.h (branch h1), which is
// not committed yet: the same signatures, so the exporters switch by changing
// one include. Delete this file (and sparse_standin.cpp) once h1's valuesAt is
// merged. It evaluates the requested points level by level from the coarse
// grid up, keeping only the points each level's prediction needs, with the
// dense inverse's arithmetic (transform.cpp subdivideKernel: separable x, then
// y, then z, each sum from 0 in stencil order, then detail + prediction), so
// the values are bit-identical to decode().
#include <cstdint>
#include <vector>

#include "wavamr/wavelet/field.h"

namespace wavamr {

/// Options of valuesAt() (stand-in: none yet).
struct SparseInverseOptions {};

/// Decoded values of @p field at @p points (padded linear fine indices,
/// GridHierarchy::linear; periodic coordinates already wrapped), in input order.
std::vector<double> valuesAt(const WaveletField& field, const std::vector<std::uint64_t>& points,
                             const SparseInverseOptions& options = {});

/// Peak bytes valuesAt(field, points) allocates (its result included).
std::int64_t valuesAtWorkBytes(const WaveletField& field, const std::vector<std::uint64_t>& points);

}  // namespace wavamr
