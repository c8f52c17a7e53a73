#pragma once
/// @file stream_encode.h
/// Encoding a dense volume out of core: the input is read one z-plane at a
/// time, the finest level's details are found plane by plane, and only the
/// level-(J-1) grid (about 1/8 of the padded points in 3-D) is held whole.
///
/// The result is the field encode() (threshold.h) gives for the same samples
/// and options, bit for bit: the padding, the predictions and the details are
/// the same sums in the same order (transform.cpp's separable subdivision, x
/// then y then z, each stencil summed from q = 0 up), the norm is summed in
/// the input's order, and the kept set is closed under the same stencils. The
/// dense encode() stays the reference.
///
/// How (fine grid = padded level J, DESIGN.md):
///  1. One pass over the planes: finiteness, range and ||u|| (as encode()).
///  2. One pass over the padded planes, z ascending: a z-even plane (or every
///     plane when z is not refined at J) is subdivided in x and y; a z-odd
///     plane's prediction is the z-stencil sum of those subdivided planes.
///     Details d = u - prediction are kept where |d| > eps*||u||; the
///     plane's level-(J-1) points are copied into the level-(J-1) array.
///     Padded planes past a bounded z end are extrapolated from the last
///     `order` input planes, as padVolume does.
///  3. Levels J-1 .. 1: the dense transform on the level-(J-1) array, in
///     place; the keep marks (one byte a level-(J-1) point) are closed under
///     the stencils, seeded by the kept level-J details' stencils.
///
/// Memory: 16 bytes a level-(J-1) point at most (the array and the copy the
/// level-(J-1) subdivision works in; later the array and one mark byte), or,
/// while the finest level is streamed, the array plus 2*order + 4 padded
/// planes (and up to `order` more past a padded z end); plus the kept details:
/// encodeStreamWorkBytes. In 3-D with all axes refined that is about 2 bytes a
/// padded point, against encode()'s ~27 (input samples included).

#include <array>
#include <cstdint>

#include "wavamr/parallel.h"
#include "wavamr/wavelet/field.h"
#include "wavamr/wavelet/threshold.h"
#include "wavamr/wavelet/volume.h"

namespace wavamr {

/// A volume that is read one z-plane at a time, in any order (the encoder
/// reads planes ascending, and a few twice on periodic axes and near ends).
class PlaneSource {
public:
    virtual ~PlaneSource() = default;
    /// Dims, geometry, name and sample type of the volume; its values are empty.
    virtual const Volume& header() const = 0;
    /// Reads input plane @p z: dims[0]*dims[1] samples, x fastest, as doubles.
    /// @param z 0 .. dims[2]-1.
    /// @param out [out] room for dims[0]*dims[1] values.
    /// @throws InputError naming the file for a short read or a non-finite sample.
    virtual void readPlane(int z, double* out) = 0;
    /// Bytes the source holds while it reads (its own buffers). Default 0.
    virtual std::int64_t workBytes() const { return 0; }
};

/// A PlaneSource over a volume in memory (tests; inputs that are read whole).
class VolumePlanes : public PlaneSource {
public:
    /// @param volume [in] kept by reference: it must outlive this object.
    explicit VolumePlanes(const Volume& volume);
    explicit VolumePlanes(Volume&&) = delete;  ///< a temporary would dangle
    const Volume& header() const override { return header_; }
    void readPlane(int z, double* out) override;

private:
    const Volume& volume_;
    Volume header_;
};

/// Encodes a volume read plane by plane: the same field as encode(volume,
/// options), bit for bit, holding the level-(J-1) grid and a few planes
/// instead of the padded grid (see the file comment).
/// @param source [in] the planes; read twice (range and norm, then details).
/// @param options as for encode(); progress is called once per plane.
/// @return the field, carrying the source header's geometry, name and type.
/// @throws InputError for a non-positive eps, an empty volume or a non-finite
///         sample; RuntimeError if the progress callback asks to stop.
WaveletField encodeStream(PlaneSource& source, const EncodeOptions& options);

/// Peak bytes that encodeStream allocates for a volume of this grid, beyond
/// the source's own buffers (PlaneSource::workBytes): the level-(J-1) array
/// and its working copy (8 + 8 bytes a point), the mark bytes, the plane
/// caches (2*order + 4 padded planes of 8-byte values, up to `order` more
/// past a padded z end, and the input plane), and
/// @p keptDetails kept details at about 40 bytes each (their lists while
/// they grow, then the field). The kept count is not known before the encode;
/// 0 (the default) predicts the part that does not depend on it, which is
/// the whole of it for the sparse fields this path exists for.
/// @param grid the hierarchy the encode builds (GridHierarchy(dims, periodic, order, maxLevels)).
/// @param keptDetails expected kept details (default 0).
std::int64_t encodeStreamWorkBytes(const GridHierarchy& grid, std::int64_t keptDetails = 0);

/// The error of a field against its input, computed plane by plane: what
/// the dense check (decode(field) against the samples) sums, in the same
/// order, so the figures are bit-identical to it.
struct StreamErrors {
    double maxError = 0.0;    ///< max |decoded - input| over the input's points
    double sumSquares = 0.0;  ///< sum of squared errors, summed in input order
    std::int64_t count = 0;   ///< points compared (the input's)
};

/// Decodes @p field at the input's points one z-plane at a time (the
/// level-(J-1) grid decoded whole, the finest level plane by plane with the
/// kept level-J details) and compares with @p source.
/// @pre field.grid.dims() == source.header().dims.
/// @throws InputError if the dims differ; RuntimeError if progress asks to stop.
StreamErrors streamErrors(const WaveletField& field, PlaneSource& source, const ProgressCallback& progress = {});

/// Peak bytes streamErrors allocates beyond the field and the source: the
/// decoded level-(J-1) grid and its working copy, and the plane caches.
std::int64_t streamErrorsWorkBytes(const GridHierarchy& grid);

}  // namespace wavamr
