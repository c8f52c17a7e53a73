#pragma once
// Internal: one reader per input format, each in its own source file.
#include <cstdint>
#include <string>

#include "wavamr/io/volume.h"

namespace wavamr::detail {

/// Where a .npy's samples are and how they are laid out.
struct NpyLayout {
    Volume header;            ///< dims and dtype; no values
    int rank = 3;             ///< axes in the file's shape
    int width = 4;            ///< bytes a sample
    bool bigEndian = false;
    bool fortran = false;     ///< fortran_order: True (z fastest)
    std::uint64_t dataOffset = 0;  ///< first sample's byte
};
/// Parses a .npy header. @throws InputError as readNpy does.
NpyLayout readNpyHeader(const std::string& path);
Volume readNpy(const std::string& path);
/// Headerless samples, x fastest; options.dims, dtype and endian say how to read them.
Volume readRaw(const std::string& path, const ReadOptions& options);
/// Checks a .raw file against options (dims, dtype, endian, size) as readRaw
/// does. @return dims and dtype; no values.
Volume rawHeader(const std::string& path, const ReadOptions& options);
/// VTK XML image data: point data, options.array or the first scalar array.
Volume readVti(const std::string& path, const ReadOptions& options);
/// NRRD, attached (.nrrd) or detached (.nhdr) header, by our own strict reader (volume_nrrd.cpp).
Volume readNrrd(const std::string& path);
/// One numeric dataset of rank 1 to 3, C order (nz, ny, nx) (see volume_hdf5.cpp
/// for the origin/spacing attributes it honours).
Volume readHdf5Dataset(const std::string& file, const std::string& dataset);

}  // namespace wavamr::detail

#include "hdf5_util.h"

namespace wavamr::detail {

/// An opened volume dataset: the checks and the header of readHdf5Dataset.
struct Hdf5Volume {
    h5::File file;
    h5::Handle dataset;
    Volume header;      ///< dims, dtype, name, origin, spacing; no values
    std::string where;  ///< "FILE:/dataset" for messages
    int rank = 3;
};
/// Opens and checks FILE:/dataset. @throws InputError as readHdf5Dataset does.
Hdf5Volume openHdf5Volume(const std::string& file, const std::string& dataset);

/// Converts raw samples of a named dtype ("uint8", "int16", "float32", ...,
/// with the byte order given) to doubles. @throws InputError for an unknown dtype.
void convertSamples(const std::string& file, const unsigned char* bytes, std::size_t count, const std::string& dtype,
                    bool bigEndian, double* out);
/// Bytes per sample of a dtype name; 0 if unknown.
int dtypeSize(const std::string& dtype);
/// Rejects NaN and Inf values, naming the file and the first bad index.
void checkFinite(const std::string& file, const Volume& v);

}  // namespace wavamr::detail
