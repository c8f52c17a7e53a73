// Reader for WABBIT's HDF5 block files (layout in docs/formats.md).
#include "wavamr/io/wabbit.h"

#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <unordered_map>
#include <unordered_set>

#include "hdf5_util.h"
#include "wabbit_detail.h"
#include "wavamr/parallel.h"
#include "wavamr/error.h"
#include "wavamr/wavelet/lifting.h"

namespace wavamr {

std::array<int, 3> WabbitData::finePoints() const {
    std::array<int, 3> n{1, 1, 1};
    for (int a = 0; a < dim; ++a) n[std::size_t(a)] = fineCells[std::size_t(a)] + (periodic[std::size_t(a)] ? 0 : 1);
    return n;
}

namespace {

std::string blockName(int b) { return "block " + std::to_string(b); }

/// Field name from a WABBIT file name: "phi1_000000000000.h5" -> "phi1"; the
/// shared test files' "TESTING__...__ux_000015000000.h5" -> "ux".
std::string fieldNameFromPath(const std::string& path) {
    std::string stem = std::filesystem::path(path).stem().string();
    const auto dd = stem.rfind("__");
    if (dd != std::string::npos) stem = stem.substr(dd + 2);
    const auto us = stem.rfind('_');
    if (us != std::string::npos && us + 1 < stem.size() &&
        stem.find_first_not_of("0123456789", us + 1) == std::string::npos)
        stem = stem.substr(0, us);
    return stem.empty() ? "u" : stem;
}

struct RawFile {
    int dim = 0, version = 0, treeMaxLevel = -1, iteration = 0;
    std::array<int, 3> blockSize{1, 1, 1};
    std::vector<double> domain;
    std::array<bool, 3> periodic{false, false, false};
    double time = 0;
    std::vector<hsize_t> shape;          // blocks dataset (read later, in chunks of blocks)
    std::vector<double> origin, spacing;  // (N, dim), reversed columns
    std::vector<int> level;
    std::vector<std::array<int, 3>> index;  // per block, (x, y, z) on its level
    std::vector<std::int64_t> treecode;
};

RawFile readRaw(const std::string& path) {
    h5::Silence quiet;
    h5::File file = h5::File::openChecked(path);
    const hid_t root = file.id();
    if (!h5::hasLink(root, "blocks"))
        throw InputError(fileMessage(path, "an HDF5 file, but neither a WABBIT file (no 'blocks' dataset) nor a wavamr wavelet file"));
    RawFile r;
    {
        h5::Handle ds(H5Dopen2(root, "blocks", H5P_DEFAULT), h5::Handle::DatasetK);
        if (!ds.valid()) throw InputError(fileMessage(path, "'blocks' is not a readable dataset"));
        h5::Handle space(H5Dget_space(ds.id()), h5::Handle::DataspaceK);
        const int rank = H5Sget_simple_extent_ndims(space.id());
        r.shape.assign(std::size_t(std::max(rank, 0)), 0);
        if (rank > 0) H5Sget_simple_extent_dims(space.id(), r.shape.data(), nullptr);
        h5::Handle type(H5Dget_type(ds.id()), h5::Handle::DatatypeK);
        const H5T_class_t cls = H5Tget_class(type.id());
        if (cls != H5T_INTEGER && cls != H5T_FLOAT) throw InputError(fileMessage(path, "dataset 'blocks' is not numeric"));
        // Extents checked before anything is sized by them: blocks of at most
        // 2^12 points per axis, and values the file really stores.
        std::uint64_t total = 1;
        for (std::size_t a = 0; a < r.shape.size(); ++a) {
            if (a > 0 && (r.shape[a] < 1 || r.shape[a] > 4096))
                throw InputError(fileMessage(path, "dataset 'blocks' has " + std::to_string(r.shape[a]) +
                                                       " points per block along an axis (1 to 4096 supported)"));
            if (__builtin_mul_overflow(total, std::uint64_t(r.shape[a]), &total))
                throw InputError(fileMessage(path, "dataset 'blocks' has a shape whose size overflows 64 bits"));
        }
        if (r.shape.size() == 3 || r.shape.size() == 4) h5::checkDatasetStorage(path, ds.id(), "blocks", total);
    }
    if (r.shape.size() != 3 && r.shape.size() != 4)
        throw InputError(fileMessage(path, "dataset 'blocks' has rank " + std::to_string(r.shape.size()) + " (expected 3 for 2-D, 4 for 3-D)"));
    r.dim = int(r.shape.size()) - 1;
    const std::size_t N = std::size_t(r.shape[0]);
    if (N == 0) throw InputError(fileMessage(path, "dataset 'blocks' holds no block"));
    if (N > (std::size_t(1) << 31) - 1) throw InputError(fileMessage(path, "dataset 'blocks' holds more than 2^31 - 1 blocks"));
    h5::Handle ds(H5Dopen2(root, "blocks", H5P_DEFAULT), h5::Handle::DatasetK);
    const hid_t b = ds.id();
    for (const char* need : {"block-size", "domain-size"})
        if (!h5::hasAttr(b, need))
            throw InputError(fileMessage(path, std::string("dataset 'blocks' has no attribute '") + need + "' (not a WABBIT file?)"));
    const auto bsAttr = h5::readVectorAttr<int>(path, b, "block-size");
    for (std::size_t a = 0; a < bsAttr.size() && a < 3; ++a) r.blockSize[a] = bsAttr[a];
    r.domain = h5::readVectorAttr<double>(path, b, "domain-size");
    for (double x : r.domain)
        if (!std::isfinite(x) || !(x > 0) || x > 1e100)
            throw InputError(fileMessage(path, "attribute 'domain-size' of 'blocks' holds " + std::to_string(x) + " (positive and at most 1e100 needed)"));
    if (int(r.domain.size()) < r.dim)
        throw InputError(fileMessage(path, "attribute 'domain-size' of 'blocks' has " + std::to_string(r.domain.size()) + " values for a " +
                                               std::to_string(r.dim) + "-D file"));
    if (h5::hasAttr(b, "dim")) {
        const int d = h5::readAttr<int>(path, b, "dim");
        if (d != r.dim) throw InputError(fileMessage(path, "attribute 'dim' = " + std::to_string(d) + " but 'blocks' is " + std::to_string(r.dim) + "-D"));
    }
    if (h5::hasAttr(b, "version")) r.version = h5::readAttr<int>(path, b, "version");
    if (h5::hasAttr(b, "time")) r.time = h5::readAttr<double>(path, b, "time");
    if (h5::hasAttr(b, "iteration")) r.iteration = h5::readAttr<int>(path, b, "iteration");
    if (h5::hasAttr(b, "max_level")) r.treeMaxLevel = h5::readAttr<int>(path, b, "max_level");
    if (h5::hasAttr(b, "periodic_BC")) {
        const auto p = h5::readVectorAttr<int>(path, b, "periodic_BC");
        for (std::size_t a = 0; a < p.size() && a < 3; ++a) r.periodic[a] = p[a] != 0;
    }
    // Shapes checked against the blocks before anything is read.
    const std::vector<hsize_t> want = {hsize_t(N), hsize_t(r.dim)};
    r.origin = h5::readDataset<double>(path, root, "coords_origin", nullptr, &want);
    r.spacing = h5::readDataset<double>(path, root, "coords_spacing", nullptr, &want);
    for (std::size_t k = 0; k < r.origin.size(); ++k)
        if (!std::isfinite(r.origin[k]) || !std::isfinite(r.spacing[k]))
            throw InputError(fileMessage(path, std::string("dataset '") + (std::isfinite(r.origin[k]) ? "coords_spacing" : "coords_origin") +
                                                   "': " + blockName(int(k / std::size_t(r.dim))) + " holds a non-finite value"));
    if (h5::hasAttr(b, "max_level") && (r.treeMaxLevel < 0 || r.treeMaxLevel > 30 || r.treeMaxLevel * r.dim > 63))
        throw InputError(fileMessage(path, "attribute 'max_level' of 'blocks' is " + std::to_string(r.treeMaxLevel) +
                                               " (0 to 30, and at most 63 tree-code bits)"));
    // A 1-D dataset of N entries, checked before it is read.
    auto perBlock = [&](const char* name) {
        const std::vector<hsize_t> s = h5::datasetShape(path, root, name);
        std::uint64_t n = 1;
        for (hsize_t x : s) n = x == 0 || n > (std::uint64_t(1) << 40) / x ? (x == 0 ? 0 : std::uint64_t(1) << 41) : n * x;
        if (n != N)
            throw InputError(fileMessage(path, std::string("dataset '") + name + "' has " + std::to_string(n) + " entries for " +
                                                   std::to_string(N) + " blocks"));
        return s;
    };

    // Tree codes: numeric (current) or digit rows (version 20231602).
    r.index.assign(N, {0, 0, 0});
    r.level.assign(N, 0);
    r.treecode.assign(N, -1);
    const int D = r.dim;
    auto addDigit = [&](std::size_t blk, int digit, int l, int L) {
        // bit 0 is y, bit 1 is x, bit 2 is z
        const int bx = (digit >> 1) & 1, by = digit & 1, bz = (digit >> 2) & 1;
        r.index[blk][0] += bx << (L - l);
        r.index[blk][1] += by << (L - l);
        if (D == 3) r.index[blk][2] += bz << (L - l);
    };
    if (h5::hasLink(root, "block_treecode_num")) {
        const std::vector<hsize_t> tshape = perBlock("block_treecode_num");
        r.treecode = h5::readDataset<std::int64_t>(path, root, "block_treecode_num", nullptr, &tshape);
        if (r.treecode.size() != N) throw InputError(fileMessage(path, "dataset 'block_treecode_num' has " + std::to_string(r.treecode.size()) + " entries for " + std::to_string(N) + " blocks"));
        if (!h5::hasLink(root, "level")) throw InputError(fileMessage(path, "dataset 'block_treecode_num' without dataset 'level'"));
        const std::vector<hsize_t> lshape = perBlock("level");
        r.level = h5::readDataset<int>(path, root, "level", nullptr, &lshape);
        if (r.level.size() != N) throw InputError(fileMessage(path, "dataset 'level' has " + std::to_string(r.level.size()) + " entries for " + std::to_string(N) + " blocks"));
        if (r.treeMaxLevel < 0) throw InputError(fileMessage(path, "dataset 'blocks' has no attribute 'max_level' for its numeric tree codes"));
        for (std::size_t k = 0; k < N; ++k) {
            const int L = r.level[k];
            if (L < 0 || L > r.treeMaxLevel || L > 30)
                throw InputError(fileMessage(path, "dataset 'level': " + blockName(int(k)) + " has level " + std::to_string(L) + " outside 0.." + std::to_string(r.treeMaxLevel)));
            if (r.treecode[k] < 0 || (r.treeMaxLevel * D < 63 && (r.treecode[k] >> (r.treeMaxLevel * D)) != 0))
                throw InputError(fileMessage(path, "dataset 'block_treecode_num': the tree code " + std::to_string(r.treecode[k]) + " places " +
                                                       blockName(int(k)) + " outside the domain"));
            for (int l = 1; l <= L; ++l) {
                const int digit = int((r.treecode[k] >> ((r.treeMaxLevel - l) * D)) & ((1 << D) - 1));
                addDigit(k, digit, l, L);
            }
        }
    } else if (h5::hasLink(root, "block_treecode")) {
        const std::vector<hsize_t> tshape = h5::datasetShape(path, root, "block_treecode");
        if (tshape.size() != 2 || tshape[0] != N || tshape[1] > 30)
            throw InputError(fileMessage(path, "dataset 'block_treecode' is not (N, Jmax) with Jmax at most 30"));
        const std::vector<int> tc = h5::readDataset<int>(path, root, "block_treecode", nullptr, &tshape);
        const std::size_t J = std::size_t(tshape[1]);
        for (std::size_t k = 0; k < N; ++k) {
            int L = 0;
            while (std::size_t(L) < J && tc[k * J + std::size_t(L)] >= 0) ++L;
            for (std::size_t l = std::size_t(L); l < J; ++l)
                if (tc[k * J + l] >= 0) throw InputError(fileMessage(path, "dataset 'block_treecode': " + blockName(int(k)) + " has a digit after the -1 padding"));
            r.level[k] = L;
            for (int l = 1; l <= L; ++l) {
                const int digit = tc[k * J + std::size_t(l - 1)];
                if (digit >= (1 << D))
                    throw InputError(fileMessage(path, "dataset 'block_treecode': the digit " + std::to_string(digit) + " places " + blockName(int(k)) +
                                                           " outside the domain"));
                addDigit(k, digit, l, L);
            }
        }
    } else {
        throw InputError(fileMessage(path, "no tree codes: neither 'block_treecode_num' nor 'block_treecode'"));
    }
    return r;
}

}  // namespace

std::string sharedNodeWarning(const WabbitData& d) {
    if (!(d.sharedNodeMismatch > 0)) return "";
    return d.path + ": blocks disagree on shared nodes by up to " + std::to_string(d.sharedNodeMismatch) + " (" + d.sharedNodeMismatchAt + ")";
}

double wabbitTime(const std::string& path) {
    h5::Silence quiet;
    h5::File f = h5::File::openChecked(path);
    if (!h5::hasLink(f.id(), "blocks")) throw InputError(fileMessage(path, "not a WABBIT file (no 'blocks' dataset)"));
    h5::Handle ds(H5Dopen2(f.id(), "blocks", H5P_DEFAULT), h5::Handle::DatasetK);
    return h5::hasAttr(ds.id(), "time") ? h5::readAttr<double>(path, ds.id(), "time") : 0.0;
}

bool isWabbitFile(const std::string& path) {
    h5::Silence quiet;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) return false;  // a FIFO would block H5Fis_hdf5
    if (H5Fis_hdf5(path.c_str()) <= 0) return false;
    try {
        h5::File f = h5::File::open(path);
        if (!h5::hasLink(f.id(), "blocks")) return false;
        h5::Handle ds(H5Dopen2(f.id(), "blocks", H5P_DEFAULT), h5::Handle::DatasetK);
        return ds.valid() && h5::hasAttr(ds.id(), "block-size") && h5::hasAttr(ds.id(), "domain-size");
    } catch (const std::exception&) {
        return false;
    }
}

namespace {
/// The layout of a file: blocks placed, checked, no values read.
struct Layout {
    WabbitData d;
    RawFile r;
    std::array<int, 3> stored{1, 1, 1};
};

Layout readLayout(const std::string& path) {
    Layout out;
    WabbitData& d = out.d;
    d.path = path;
    d.fieldNames.push_back(fieldNameFromPath(path));
    out.r = readRaw(path);
    const RawFile& r = out.r;
    const int D = r.dim;
    const std::size_t N = std::size_t(r.shape[0]);
    d.dim = D;
    d.version = r.version;
    d.time = r.time;
    d.iteration = r.iteration;
    d.periodic = {r.periodic[0], D > 1 && r.periodic[1], D > 2 && r.periodic[2]};
    for (int a = 0; a < D; ++a) {
        d.domain[std::size_t(a)] = r.domain[std::size_t(a)];
        if (!(r.domain[std::size_t(a)] > 0)) throw InputError(fileMessage(path, "attribute 'domain-size' is not positive"));
    }
    // Stored points per axis (x, y, z): the dataset is (N, [z,] y, x).
    std::array<int, 3>& stored = out.stored;
    for (int a = 0; a < D; ++a) stored[std::size_t(a)] = int(r.shape[std::size_t(D - a)]);

    // Cells per block and ghosts from spacing and origin, checked on every block.
    std::array<int, 3> cells{0, 0, 0};
    int ghosts = -1;
    d.maxLevel = 0;
    d.minLevel = 1 << 30;
    for (std::size_t k = 0; k < N; ++k) {
        const int L = r.level[k];
        d.maxLevel = std::max(d.maxLevel, L);
        d.minLevel = std::min(d.minLevel, L);
        for (int a = 0; a < D; ++a) {
            const std::size_t col = std::size_t(D - 1 - a);  // columns reversed
            const double dx = r.spacing[k * std::size_t(D) + col];
            const double x0 = r.origin[k * std::size_t(D) + col];
            if (!(dx > 0)) throw InputError(fileMessage(path, "dataset 'coords_spacing': " + blockName(int(k)) + " has a non-positive spacing"));
            const double width = d.domain[std::size_t(a)] / double(1 << L);
            const double ratio = width / dx;
            if (!(ratio >= 0.5 && ratio < 4096.5))
                throw InputError(fileMessage(path, "dataset 'coords_spacing': " + blockName(int(k)) + " spacing " + std::to_string(dx) +
                                                       " gives " + std::to_string(ratio) + " cells per block (1 to 4096 supported)"));
            const int c = int(std::lround(ratio));
            if (c < 1 || std::abs(c * dx - width) > 1e-6 * width)
                throw InputError(fileMessage(path, "dataset 'coords_spacing': " + blockName(int(k)) + " spacing " + std::to_string(dx) +
                                                       " does not divide its level-" + std::to_string(L) + " width " + std::to_string(width)));
            if (cells[std::size_t(a)] == 0) cells[std::size_t(a)] = c;
            else if (cells[std::size_t(a)] != c)
                throw InputError(fileMessage(path, "dataset 'coords_spacing': " + blockName(int(k)) + " has " + std::to_string(c) +
                                                       " cells per block, others " + std::to_string(cells[std::size_t(a)])));
            if (r.index[k][std::size_t(a)] >= (1 << L))
                throw InputError(fileMessage(path, "tree code places " + blockName(int(k)) + " outside the domain (index " +
                                                       std::to_string(r.index[k][std::size_t(a)]) + " on level " + std::to_string(L) + ")"));
            const double expected = r.index[k][std::size_t(a)] * width;
            const double shift = (expected - x0) / dx;
            if (!(std::abs(shift) < 4096))
                throw InputError(fileMessage(path, "dataset 'coords_origin': " + blockName(int(k)) + " origin " + std::to_string(x0) +
                                                       " does not match its tree code (expected " + std::to_string(expected) + ")"));
            const int g = int(std::lround(shift));
            if (std::abs(shift - g) > 1e-6 || g < 0)
                throw InputError(fileMessage(path, "dataset 'coords_origin': " + blockName(int(k)) + " origin " + std::to_string(x0) +
                                                       " does not match its tree code (expected " + std::to_string(expected) + ")"));
            if (ghosts < 0) ghosts = g;
            else if (ghosts != g) throw InputError(fileMessage(path, "dataset 'coords_origin': " + blockName(int(k)) + " has " + std::to_string(g) + " ghost points, others " + std::to_string(ghosts)));
        }
    }
    d.ghosts = ghosts;
    for (int a = 0; a < D; ++a) {
        d.bs[std::size_t(a)] = cells[std::size_t(a)];
        if (ghosts + cells[std::size_t(a)] + 1 > stored[std::size_t(a)])
            throw InputError(fileMessage(path, "dataset 'blocks' holds " + std::to_string(stored[std::size_t(a)]) + " points per block along " +
                                                   std::string(1, "xyz"[a]) + ", fewer than " + std::to_string(ghosts) + " ghosts + " +
                                                   std::to_string(cells[std::size_t(a)]) + " cells + 1"));
        if (std::int64_t(cells[std::size_t(a)]) << d.maxLevel > (std::int64_t(1) << 30))
            throw InputError(fileMessage(path, "the finest grid has " + std::to_string(std::int64_t(cells[std::size_t(a)]) << d.maxLevel) +
                                                   " cells along " + std::string(1, "xyz"[a]) + " (at most 2^30)"));
        d.fineCells[std::size_t(a)] = cells[std::size_t(a)] << d.maxLevel;
    }

    // Overlaps: a block and one of its ancestors, or two blocks at the same place.
    std::unordered_map<std::uint64_t, int> where;
    auto key = [](int L, const std::array<int, 3>& i) {
        return (std::uint64_t(L) << 58) | (std::uint64_t(i[2]) << 38) | (std::uint64_t(i[1]) << 19) | std::uint64_t(i[0]);
    };
    for (std::size_t k = 0; k < N; ++k) {
        const auto ins = where.emplace(key(r.level[k], r.index[k]), int(k));
        if (!ins.second)
            throw InputError(fileMessage(path, blockName(int(k)) + " and " + blockName(ins.first->second) + " are the same block (level " +
                                                   std::to_string(r.level[k]) + ")"));
    }
    double covered = 0;
    for (std::size_t k = 0; k < N; ++k) {
        std::array<int, 3> i = r.index[k];
        for (int L = r.level[k] - 1; L >= 0; --L) {
            for (auto& c : i) c >>= 1;
            const auto it = where.find(key(L, i));
            if (it != where.end())
                throw InputError(fileMessage(path, "overlapping blocks: " + blockName(int(k)) + " (level " + std::to_string(r.level[k]) +
                                                       ") lies inside " + blockName(it->second) + " (level " + std::to_string(L) + ")"));
        }
        covered += std::pow(0.5, double(D * r.level[k]));
    }
    d.pruned = covered < 1.0 - 1e-12;

    // Blocks on the fine index space, values without ghosts.
    d.blocks.resize(N);
    for (std::size_t k = 0; k < N; ++k) {
        WabbitBlock& b = d.blocks[k];
        b.level = r.level[k];
        b.index = r.index[k];
        b.stride = 1 << (d.maxLevel - b.level);
        b.treecode = r.treecode[k];
        for (int a = 0; a < D; ++a) b.lower[std::size_t(a)] = b.index[std::size_t(a)] * cells[std::size_t(a)] * b.stride;
    }
    d.fileBlocks = std::int64_t(N);
    return out;
}

/// True if the closed intervals [a0, a1] and [b0, b1] meet, on a periodic axis
/// of period @p period (> 0) also after a shift by one period either way.
bool intervalsMeet(double a0, double a1, double b0, double b1, double period) {
    for (int k = period > 0 ? -1 : 0; k <= (period > 0 ? 1 : 0); ++k)
        if (a0 + k * period <= b1 && a1 + k * period >= b0) return true;
    return false;
}

/// Indices of the blocks of @p d that a region needs (WabbitRegion), ascending.
std::vector<std::size_t> regionBlocks(const WabbitData& d, const WabbitRegion& region) {
    std::array<double, 3> lo{0, 0, 0}, hi{0, 0, 0}, period{0, 0, 0};
    for (int a = 0; a < d.dim; ++a) {
        const double perFine = double(d.fineCells[std::size_t(a)]) / d.domain[std::size_t(a)];
        lo[std::size_t(a)] = region.lo[std::size_t(a)] * perFine;
        hi[std::size_t(a)] = region.hi[std::size_t(a)] * perFine;
        if (d.periodic[std::size_t(a)]) period[std::size_t(a)] = d.fineCells[std::size_t(a)];
    }
    auto meets = [&](const WabbitBlock& b, double margin) {
        for (int a = 0; a < d.dim; ++a) {
            const double b0 = b.lower[std::size_t(a)], b1 = b0 + double(d.bs[std::size_t(a)]) * b.stride;
            if (!intervalsMeet(b0, b1, lo[std::size_t(a)] - margin, hi[std::size_t(a)] + margin, period[std::size_t(a)])) return false;
        }
        return true;
    };
    // The halo: 16 cells of the finest block that meets the region. A value
    // depends on the blocks within about 9 cells of the coarsest level it is
    // predicted from (three order-4 stencils of half-widths 1.5 cells, down a
    // graded level jump); 16 cells leave room for a jump of two levels.
    int finest = -1;
    for (const WabbitBlock& b : d.blocks)
        if (meets(b, 0.0)) finest = std::max(finest, b.level);
    if (finest < 0) return {};
    const double margin = 16.0 * double(1 << (d.maxLevel - finest));
    std::vector<std::size_t> out;
    for (std::size_t k = 0; k < d.blocks.size(); ++k)
        if (meets(d.blocks[k], margin)) out.push_back(k);
    return out;
}

WabbitData readOne(const std::string& path, const WabbitRegion* region, const std::vector<std::size_t>* chosen = nullptr) {
    Layout layout = readLayout(path);
    WabbitData& d = layout.d;
    const RawFile& r = layout.r;
    const std::array<int, 3>& stored = layout.stored;
    const int D = d.dim;
    const int ghosts = d.ghosts;
    // The blocks to read, in file order (all, or the region's).
    std::vector<std::size_t> pick;
    if (chosen) {
        pick = *chosen;
        for (std::size_t k = 0; k < pick.size(); ++k)
            if (pick[k] >= d.blocks.size() || (k > 0 && pick[k] <= pick[k - 1]))
                throw InputError(fileMessage(path, "internal error: the blocks to read are not ascending indices of the file's blocks"));
    } else if (region) {
        pick = regionBlocks(d, *region);
        if (pick.empty())
            throw InputError(fileMessage(path, "--region: no block of the file meets the region (the tree is pruned there, or the region is outside the domain)"));
    } else {
        pick.resize(d.blocks.size());
        for (std::size_t k = 0; k < pick.size(); ++k) pick[k] = k;
    }
    const std::size_t N = pick.size();
    if (N != d.blocks.size()) {
        std::vector<WabbitBlock> kept;
        kept.reserve(N);
        for (std::size_t k : pick) kept.push_back(d.blocks[k]);
        d.blocks = std::move(kept);
    }
    // Values without ghosts, read a chunk of blocks at a time (hyperslabs over
    // runs of consecutive picked blocks), so the stored dataset with its ghost
    // layers is never held whole.
    const std::int64_t npb = d.nodesPerBlock();
    const std::int64_t sx = stored[0], sy = stored[1], sz = stored[2];
    const std::int64_t stride = sx * sy * sz;
    const int nx = d.bs[0] + 1, ny = D > 1 ? d.bs[1] + 1 : 1, nz = D > 2 ? d.bs[2] + 1 : 1;
    const int g = ghosts, gy = D > 1 ? ghosts : 0, gz = D > 2 ? ghosts : 0;
    {
        h5::Silence quiet;
        h5::File file = h5::File::openChecked(path);
        h5::Handle ds(H5Dopen2(file.id(), "blocks", H5P_DEFAULT), h5::Handle::DatasetK);
        h5::Handle space(H5Dget_space(ds.id()), h5::Handle::DataspaceK);
        std::vector<double> v(std::size_t(npb) * N);
        const std::size_t chunkBlocks = std::max<std::size_t>(1, std::size_t((std::int64_t(32) << 20) / (8 * stride)));
        std::vector<double> buf;
        for (std::size_t k0 = 0; k0 < N;) {
            // A run of picked blocks consecutive in the file, at most a chunk.
            std::size_t kn = 1;
            while (k0 + kn < N && kn < chunkBlocks && pick[k0 + kn] == pick[k0] + kn) ++kn;
            std::vector<hsize_t> start(r.shape.size(), 0), count = r.shape;
            start[0] = hsize_t(pick[k0]);
            count[0] = hsize_t(kn);
            H5Sselect_hyperslab(space.id(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr);
            h5::Handle mem(H5Screate_simple(int(count.size()), count.data(), nullptr), h5::Handle::DataspaceK);
            buf.resize(kn * std::size_t(stride));
            if (H5Dread(ds.id(), H5T_NATIVE_DOUBLE, mem.id(), space.id(), H5P_DEFAULT, buf.data()) < 0)
                throw InputError(fileMessage(path, "cannot read dataset 'blocks' (corrupt or truncated)"));
            for (std::size_t q = 0; q < kn; ++q) {
                const std::size_t k = k0 + q;
                for (int z = 0; z < nz; ++z)
                    for (int y = 0; y < ny; ++y)
                        for (int x = 0; x < nx; ++x) {
                            const double val = buf[std::size_t(std::int64_t(q) * stride + (x + g) + sx * ((y + gy) + sy * (z + gz)))];
                            if (!std::isfinite(val))
                                throw InputError(fileMessage(path, "dataset 'blocks': " + blockName(int(pick[k])) + " holds a non-finite value"));
                            v[std::size_t(std::int64_t(k) * npb + x + nx * (y + std::int64_t(ny) * z))] = val;
                        }
            }
            k0 += kn;
        }
        d.values.push_back(std::move(v));
    }

    // Nodes shared by two blocks must agree: each face node of each block is
    // compared with every later block that has it as a node (found through the
    // block hash, so nothing of the size of all face nodes is held).
    const detail::BlockLocator locate(d);
    const std::array<int, 3> fc = d.fineCells;
    for (std::size_t c = 0; c < d.values.size(); ++c) {
        struct Worst {
            double diff = 0;
            int a = -1, b = -1;
            std::array<int, 3> at{0, 0, 0};
        };
        std::vector<Worst> worst(N);
        const std::vector<double>& val = d.values[c];
        parallelFor(0, std::int64_t(N), [&](std::int64_t k) {
            const WabbitBlock& b = d.blocks[std::size_t(k)];
            Worst& w = worst[std::size_t(k)];
            for (int z = 0; z < nz; ++z)
                for (int y = 0; y < ny; ++y)
                    for (int x = 0; x < nx; ++x) {
                        const bool face = x == 0 || x == nx - 1 || (D > 1 && (y == 0 || y == ny - 1)) || (D > 2 && (z == 0 || z == nz - 1));
                        if (!face) continue;
                        std::array<int, 3> f = {b.lower[0] + x * b.stride, b.lower[1] + y * b.stride, b.lower[2] + z * b.stride};
                        for (int a = 0; a < D; ++a)
                            if (d.periodic[std::size_t(a)]) f[std::size_t(a)] %= fc[std::size_t(a)];
                        const double mine = val[std::size_t(k * npb + x + nx * (y + std::int64_t(ny) * z))];
                        for (int L = d.maxLevel; L >= d.minLevel; --L) {
                            const int s = 1 << (d.maxLevel - L);
                            bool on = true;
                            for (int a = 0; a < D; ++a) on &= f[std::size_t(a)] % s == 0;
                            if (!on) break;
                            locate.forCandidates(L, f, [&](int o, const std::array<int, 3>& off) {
                                if (o <= int(k)) return;
                                const std::int64_t local = off[0] / s + std::int64_t(nx) * (off[1] / s + std::int64_t(ny) * (off[2] / s));
                                const double diff = std::abs(val[std::size_t(std::int64_t(o) * npb + local)] - mine);
                                if (diff > w.diff) w = {diff, int(k), o, f};
                            });
                        }
                    }
        }, 1);
        for (const Worst& w : worst)
            if (w.diff > d.sharedNodeMismatch) {
                d.sharedNodeMismatch = w.diff;
                d.sharedNodeMismatchAt = d.fieldNames[c] + ": " + blockName(w.a) + " and " + blockName(w.b) + " at fine node (" +
                                         std::to_string(w.at[0]) + ", " + std::to_string(w.at[1]) + ", " + std::to_string(w.at[2]) + ")";
            }
    }
    return std::move(layout.d);  // d names a member: a plain return would copy the values
}
}  // namespace

WabbitShape wabbitShape(const std::string& path, const WabbitRegion* region) {
    h5::Silence quiet;
    h5::File f = h5::File::openChecked(path);
    if (!h5::hasLink(f.id(), "blocks")) throw InputError(fileMessage(path, "not a WABBIT file (no 'blocks' dataset)"));
    h5::Handle ds(H5Dopen2(f.id(), "blocks", H5P_DEFAULT), h5::Handle::DatasetK);
    if (!ds.valid()) throw InputError(fileMessage(path, "'blocks' is not a readable dataset"));
    h5::Handle space(H5Dget_space(ds.id()), h5::Handle::DataspaceK);
    const int rank = H5Sget_simple_extent_ndims(space.id());
    if (rank != 3 && rank != 4) throw InputError(fileMessage(path, "dataset 'blocks' has rank " + std::to_string(rank) + " (expected 3 for 2-D, 4 for 3-D)"));
    std::vector<hsize_t> dims(static_cast<std::size_t>(rank), 0);
    H5Sget_simple_extent_dims(space.id(), dims.data(), nullptr);
    WabbitShape s;
    s.dim = rank - 1;
    s.blocks = std::int64_t(dims[0]);
    s.storedPerBlock = 1;
    for (int a = 1; a < rank; ++a) s.storedPerBlock *= std::int64_t(dims[std::size_t(a)]);
    if (region) s.blocks = std::int64_t(regionBlocks(readLayout(path).d, *region).size());
    return s;
}

WabbitData wabbitLayout(const std::string& path) { return std::move(readLayout(path).d); }

WabbitData readWabbitBlocks(const std::string& path, const std::vector<std::size_t>& blocks) { return readOne(path, nullptr, &blocks); }

WabbitData readWabbit(const std::vector<std::string>& paths, const WabbitRegion* region) {
    if (paths.empty()) throw InputError("no WABBIT file given");
    WabbitData d = readOne(paths.front(), region);
    for (std::size_t f = 1; f < paths.size(); ++f) {
        WabbitData o = readOne(paths[f], region);
        bool same = o.dim == d.dim && o.bs == d.bs && o.blocks.size() == d.blocks.size();
        for (std::size_t k = 0; same && k < d.blocks.size(); ++k)
            same = o.blocks[k].level == d.blocks[k].level && o.blocks[k].index == d.blocks[k].index;
        if (!same) throw InputError(fileMessage(paths[f], "not the same grid as " + paths.front() + " (block sizes, levels or places differ)"));
        d.fieldNames.push_back(o.fieldNames.front());
        d.values.push_back(std::move(o.values.front()));
        if (o.sharedNodeMismatch > d.sharedNodeMismatch) {
            d.sharedNodeMismatch = o.sharedNodeMismatch;
            d.sharedNodeMismatchAt = o.sharedNodeMismatchAt;
        }
    }
    return d;
}

Volume wabbitToVolume(const WabbitData& d, int component, std::vector<std::uint8_t>* covered) {
    if (component < 0 || component >= int(d.values.size())) throw InputError(fileMessage(d.path, "no component " + std::to_string(component)));
    Volume v;
    v.dims = d.finePoints();
    v.name = d.fieldNames[std::size_t(component)];
    v.dtype = "float64";
    for (int a = 0; a < d.dim; ++a) v.spacing[std::size_t(a)] = d.domain[std::size_t(a)] / d.fineCells[std::size_t(a)];
    v.values.assign(std::size_t(v.count()), 0.0);
    if (covered) covered->assign(v.values.size(), 0);
    // Coarse blocks first, so finer blocks overwrite the prolongated values.
    std::vector<std::size_t> order(d.blocks.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return d.blocks[a].level < d.blocks[b].level; });
    const std::int64_t npb = d.nodesPerBlock();
    for (std::size_t k : order) {
        const WabbitBlock& b = d.blocks[k];
        std::array<int, 3> n = {d.bs[0] + 1, d.dim > 1 ? d.bs[1] + 1 : 1, d.dim > 2 ? d.bs[2] + 1 : 1};
        std::vector<double> vals(d.values[std::size_t(component)].begin() + std::int64_t(k) * npb,
                                 d.values[std::size_t(component)].begin() + std::int64_t(k + 1) * npb);
        for (int s = b.stride; s > 1; s >>= 1)
            for (int a = 0; a < d.dim; ++a) vals = detail::refineBlockAxis(vals, n, a);
        for (int z = 0; z < n[2]; ++z)
            for (int y = 0; y < n[1]; ++y)
                for (int x = 0; x < n[0]; ++x) {
                    std::array<int, 3> f = {b.lower[0] + x, b.lower[1] + y, b.lower[2] + z};
                    // The periodic upper node is the same point as node 0: a finer
                    // block's value there (a hanging node across the seam) wins
                    // over a coarser block's prolongation, as anywhere else.
                    for (int a = 0; a < 3; ++a)
                        if (f[std::size_t(a)] >= v.dims[std::size_t(a)]) f[std::size_t(a)] -= v.dims[std::size_t(a)];
                    const std::size_t at = std::size_t(f[0] + std::int64_t(v.dims[0]) * (f[1] + std::int64_t(v.dims[1]) * f[2]));
                    v.values[at] = vals[std::size_t(x + n[0] * (y + std::int64_t(n[1]) * z))];
                    if (covered) (*covered)[at] = 1;
                }
    }
    return v;
}

}  // namespace wavamr
