// Volumes read one z-plane at a time for the streaming encoder (volume.h
// openVolumePlanes): .npy (C order) and .raw by pread, HDF5 datasets by
// hyperslab. The conversions are those of the whole-volume readers.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>

#include "readers.h"
#include "wavamr/error.h"
#include "wavamr/atomic_file.h"
#include "wavamr/io/volume.h"

namespace wavamr {

namespace {

/// Non-finite samples, named as checkFinite names them (global sample index).
void checkPlane(const std::string& where, const double* v, std::int64_t n, std::int64_t first) {
    for (std::int64_t i = 0; i < n; ++i)
        if (!std::isfinite(v[i]))
            throw InputError(fileMessage(where, std::string(std::isnan(v[i]) ? "NaN" : "infinite") + " value at sample " +
                                                    std::to_string(first + i)));
}

/// Samples at a byte offset of a file, x fastest, z-planes one after another.
class FilePlanes : public PlaneSource {
public:
    FilePlanes(const std::string& path, Volume header, std::uint64_t offset, int width, bool bigEndian)
        : path_(path), header_(std::move(header)), offset_(offset), width_(width), bigEndian_(bigEndian) {
        fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
        if (fd_ < 0) throw InputError(fileMessage(path, "cannot open the file (" + std::string(std::strerror(errno)) + ")"));
        struct stat st {};
        const std::uint64_t need = offset + std::uint64_t(header_.count()) * std::uint64_t(width);
        if (::fstat(fd_, &st) != 0 || std::uint64_t(st.st_size) < need) {
            ::close(fd_);
            throw InputError(fileMessage(path, "truncated: expected " + std::to_string(need - offset) + " bytes of samples"));
        }
        bytes_.resize(std::size_t(planeCount()) * std::size_t(width));
    }
    ~FilePlanes() override { ::close(fd_); }
    const Volume& header() const override { return header_; }
    std::int64_t workBytes() const override { return std::int64_t(bytes_.size()); }

    void readPlane(int z, double* out) override {
        const std::int64_t n = planeCount();
        std::uint64_t at = offset_ + std::uint64_t(z) * std::uint64_t(n) * std::uint64_t(width_);
        std::size_t done = 0;
        while (done < bytes_.size()) {
            const ssize_t got = ::pread(fd_, bytes_.data() + done, bytes_.size() - done, off_t(at + done));
            if (got < 0 && errno == EINTR) continue;
            if (got <= 0)
                throw InputError(fileMessage(path_, "read failed at byte " + std::to_string(at + done) +
                                                        (got < 0 ? " (" + std::string(std::strerror(errno)) + ")" : " (truncated)")));
            done += std::size_t(got);
        }
        detail::convertSamples(path_, bytes_.data(), std::size_t(n), header_.dtype, bigEndian_, out);
        checkPlane(path_, out, n, std::int64_t(z) * n);
    }

private:
    std::int64_t planeCount() const { return std::int64_t(header_.dims[0]) * header_.dims[1]; }
    std::string path_;
    Volume header_;
    std::uint64_t offset_;
    int width_;
    bool bigEndian_;
    int fd_ = -1;
    std::vector<unsigned char> bytes_;
};

/// An HDF5 dataset of rank 1 to 3, read by (1, ny, nx) hyperslabs.
class Hdf5Planes : public PlaneSource {
public:
    Hdf5Planes(const std::string& file, const std::string& dataset) {
        h5::Silence quiet;
        h_ = detail::openHdf5Volume(file, dataset);
        // A chunked dataset: room for one layer of chunks, so that the planes of
        // a chunk's z-range decompress it once.
        h5::Handle dcpl(H5Dget_create_plist(h_.dataset.id()), h5::Handle::PlistK);
        if (H5Pget_layout(dcpl.id()) == H5D_CHUNKED) {
            hsize_t chunk[3] = {1, 1, 1};
            H5Pget_chunk(dcpl.id(), h_.rank, chunk);
            h5::Handle type(H5Dget_type(h_.dataset.id()), h5::Handle::DatatypeK);
            std::uint64_t chunkBytes = H5Tget_size(type.id()), chunks = 1;
            for (int a = 0; a < h_.rank; ++a) {
                chunkBytes *= chunk[a];
                if (a > 0 || h_.rank < 3) {
                    const std::uint64_t n = std::uint64_t(h_.header.dims[std::size_t(h_.rank - 1 - a)]);
                    chunks *= (n + chunk[a] - 1) / chunk[a];
                }
            }
            cacheBytes_ = std::min<std::uint64_t>(chunkBytes * chunks, std::uint64_t(256) << 20);
            h5::Handle dapl(H5Pcreate(H5P_DATASET_ACCESS), h5::Handle::PlistK);
            H5Pset_chunk_cache(dapl.id(), std::size_t(std::max<std::uint64_t>(521, chunks * 10 + 1)), std::size_t(cacheBytes_), 1.0);
            const std::string name = h_.where.substr(file.size() + 1);
            h5::Handle ds(H5Dopen2(h_.file.id(), name.c_str(), dapl.id()), h5::Handle::DatasetK);
            if (ds.valid()) h_.dataset = std::move(ds);
        }
    }
    const Volume& header() const override { return h_.header; }
    std::int64_t workBytes() const override { return std::int64_t(cacheBytes_); }

    void readPlane(int z, double* out) override {
        h5::Silence quiet;
        const auto& d = h_.header.dims;
        const std::int64_t n = std::int64_t(d[0]) * d[1];
        h5::Handle file(H5Dget_space(h_.dataset.id()), h5::Handle::DataspaceK);
        hsize_t start[3] = {0, 0, 0}, count[3];
        for (int a = 0; a < h_.rank; ++a) count[a] = hsize_t(d[std::size_t(h_.rank - 1 - a)]);
        if (h_.rank == 3) {
            start[0] = hsize_t(z);
            count[0] = 1;
        }
        H5Sselect_hyperslab(file.id(), H5S_SELECT_SET, start, nullptr, count, nullptr);
        const hsize_t m = hsize_t(n);
        h5::Handle mem(H5Screate_simple(1, &m, nullptr), h5::Handle::DataspaceK);
        if (H5Dread(h_.dataset.id(), H5T_NATIVE_DOUBLE, mem.id(), file.id(), H5P_DEFAULT, out) < 0)
            throw InputError(fileMessage(h_.where, "cannot read the values (truncated or corrupt file, or a compression filter "
                                                   "this HDF5 lacks)"));
        checkPlane(h_.where, out, n, std::int64_t(z) * n);
    }

private:
    detail::Hdf5Volume h_;
    std::uint64_t cacheBytes_ = 0;
};

}  // namespace

std::unique_ptr<PlaneSource> openVolumePlanes(const std::string& path, const ReadOptions& opt) {
    for (const char* sep : {".h5:", ".hdf5:"}) {
        const auto at = path.find(sep);
        if (at != std::string::npos) {
            const std::size_t cut = at + std::strlen(sep) - 1;
            return std::make_unique<Hdf5Planes>(path.substr(0, cut), path.substr(cut + 1));
        }
    }
    const std::string e = extensionOf(path);
    if (e == ".npy") {
        const detail::NpyLayout l = detail::readNpyHeader(path);
        if (l.fortran && l.rank > 1) return nullptr;
        return std::make_unique<FilePlanes>(path, l.header, l.dataOffset, l.width, l.bigEndian);
    }
    if (e == ".raw") {
        Volume h = detail::rawHeader(path, opt);
        const int width = detail::dtypeSize(h.dtype);
        return std::make_unique<FilePlanes>(path, std::move(h), 0, width, opt.endian == "big");
    }
    return nullptr;
}

}  // namespace wavamr
