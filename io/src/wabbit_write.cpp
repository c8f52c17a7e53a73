// Writer of synthetic WABBIT files (wabbit_write.h): a graded tree around a
// sphere, and blocks streamed to the file in batches.
#include "wavamr/io/wabbit_write.h"

#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <unordered_set>

#include "hdf5_util.h"
#include "wavamr/error.h"
#include "wavamr/atomic_file.h"
#include "wavamr/parallel.h"

namespace wavamr {

namespace {

/// Key of a block: level in the top bits, then z, y, x (20 bits each).
std::uint64_t blockKey(int level, const std::array<int, 3>& i) {
    return (std::uint64_t(level) << 60) | (std::uint64_t(i[2]) << 40) | (std::uint64_t(i[1]) << 20) | std::uint64_t(i[0]);
}

/// Numeric tree code (docs/formats.md): digit_l = (tc >> ((maxLevel - l) dim)) & (2^dim - 1),
/// bit 0 is y, bit 1 is x, bit 2 is z.
std::int64_t treecode(const WabbitBlockId& b, int dim, int maxLevel) {
    std::int64_t tc = 0;
    for (int l = 1; l <= b.level; ++l) {
        const int sh = b.level - l;
        const int bx = (b.index[0] >> sh) & 1, by = (b.index[1] >> sh) & 1, bz = (b.index[2] >> sh) & 1;
        const int digit = by | (bx << 1) | (dim == 3 ? bz << 2 : 0);
        tc += std::int64_t(digit) << ((maxLevel - l) * dim);
    }
    return tc;
}

void sortByTreecode(std::vector<WabbitBlockId>& blocks, int dim) {
    int maxLevel = 0;
    for (const auto& b : blocks) maxLevel = std::max(maxLevel, b.level);
    std::sort(blocks.begin(), blocks.end(), [&](const WabbitBlockId& a, const WabbitBlockId& b) {
        const std::int64_t ta = treecode(a, dim, maxLevel), tb = treecode(b, dim, maxLevel);
        return ta != tb ? ta < tb : a.level < b.level;
    });
}

/// Does the sphere's surface meet the closed box [lo, hi]?
bool surfaceMeets(const WabbitShellOptions& o, const std::array<double, 3>& lo, const std::array<double, 3>& hi) {
    double near = 0.0, far = 0.0;
    for (int a = 0; a < o.dim; ++a) {
        const double c = o.centre[std::size_t(a)];
        const double dn = std::max({lo[std::size_t(a)] - c, 0.0, c - hi[std::size_t(a)]});
        const double df = std::max(std::abs(c - lo[std::size_t(a)]), std::abs(hi[std::size_t(a)] - c));
        near += dn * dn;
        far += df * df;
    }
    const double r2 = o.radius * o.radius;
    return near <= r2 && far >= r2;
}

}  // namespace

std::vector<WabbitBlockId> wabbitShellTree(const WabbitShellOptions& o) {
    if (o.dim != 2 && o.dim != 3) throw InputError("wabbit-shell: dim must be 2 or 3 (got " + std::to_string(o.dim) + ")");
    if (o.level < 0 || o.level > 20) throw InputError("wabbit-shell: the level must be in 0..20 (got " + std::to_string(o.level) + ")");
    if (o.minLevel < 0 || o.minLevel > o.level)
        throw InputError("wabbit-shell: the minimum level must be in 0.." + std::to_string(o.level) + " (got " + std::to_string(o.minLevel) + ")");
    if (!(o.radius > 0) || !std::isfinite(o.radius)) throw InputError("wabbit-shell: the radius must be a positive number");
    for (int a = 0; a < o.dim; ++a)
        if (!(o.domain[std::size_t(a)] > 0)) throw InputError("wabbit-shell: the domain size must be positive");
    const int D = o.dim;
    const int nchild = 1 << D;

    // Refine from the root: to minLevel everywhere, to level where the surface crosses.
    std::unordered_set<std::uint64_t> leaves;
    std::vector<WabbitBlockId> stack{WabbitBlockId{}};
    while (!stack.empty()) {
        const WabbitBlockId b = stack.back();
        stack.pop_back();
        bool split = b.level < o.minLevel;
        if (!split && b.level < o.level) {
            std::array<double, 3> lo{0, 0, 0}, hi{0, 0, 0};
            for (int a = 0; a < D; ++a) {
                const double w = o.domain[std::size_t(a)] / double(1 << b.level);
                lo[std::size_t(a)] = b.index[std::size_t(a)] * w;
                hi[std::size_t(a)] = lo[std::size_t(a)] + w;
            }
            split = surfaceMeets(o, lo, hi);
        }
        if (!split) {
            leaves.insert(blockKey(b.level, b.index));
            continue;
        }
        for (int c = 0; c < nchild; ++c) {
            WabbitBlockId k;
            k.level = b.level + 1;
            for (int a = 0; a < D; ++a) k.index[std::size_t(a)] = 2 * b.index[std::size_t(a)] + ((c >> a) & 1);
            stack.push_back(k);
        }
    }

    // Grade: a leaf's neighbour region (faces, edges, corners) may not lie in a
    // leaf more than one level coarser; split such leaves until none is left.
    std::deque<std::uint64_t> queue(leaves.begin(), leaves.end());
    std::sort(queue.begin(), queue.end());  // the result is a set, but keep the work order fixed too
    auto decode = [](std::uint64_t k, int& L, std::array<int, 3>& i) {
        L = int(k >> 60);
        i = {int(k & 0xFFFFF), int((k >> 20) & 0xFFFFF), int((k >> 40) & 0xFFFFF)};
    };
    while (!queue.empty()) {
        const std::uint64_t k = queue.front();
        queue.pop_front();
        if (!leaves.count(k)) continue;
        int L;
        std::array<int, 3> i;
        decode(k, L, i);
        if (L < 2) continue;
        const int n = 1 << L;
        const int span[3] = {1, 1, D == 3 ? 1 : 0};
        for (int dz = -span[2]; dz <= span[2]; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    if (dx == 0 && dy == 0 && dz == 0) continue;
                    std::array<int, 3> nb{i[0] + dx, i[1] + dy, i[2] + dz};
                    bool inside = true;
                    for (int a = 0; a < D; ++a) {
                        int& x = nb[std::size_t(a)];
                        if (x < 0 || x >= n) {
                            if (!o.periodic[std::size_t(a)]) inside = false;
                            x = (x % n + n) % n;
                        }
                    }
                    if (!inside) continue;
                    // Coarsest first: split the leaf holding the neighbour while it is too coarse.
                    for (int l = 0; l < L - 1; ++l) {
                        std::array<int, 3> a{nb[0] >> (L - l), nb[1] >> (L - l), nb[2] >> (L - l)};
                        const std::uint64_t ak = blockKey(l, a);
                        if (!leaves.erase(ak)) continue;
                        for (int c = 0; c < nchild; ++c) {
                            std::array<int, 3> ci{0, 0, 0};
                            for (int ax = 0; ax < D; ++ax) ci[std::size_t(ax)] = 2 * a[std::size_t(ax)] + ((c >> ax) & 1);
                            const std::uint64_t ck = blockKey(l + 1, ci);
                            leaves.insert(ck);
                            queue.push_back(ck);
                        }
                    }
                }
    }
    std::vector<WabbitBlockId> out;
    out.reserve(leaves.size());
    for (std::uint64_t k : leaves) {
        WabbitBlockId b;
        decode(k, b.level, b.index);
        out.push_back(b);
    }
    sortByTreecode(out, D);
    return out;
}

std::int64_t wabbitShellTreeWorkBytes(std::int64_t blocks) {
    // Leaf set (hash nodes of ~32 bytes plus buckets), work queue, result.
    return blocks * (48 + 8 + 16 + std::int64_t(sizeof(WabbitBlockId)));
}

bool isGradedTree(const std::vector<WabbitBlockId>& blocks, int dim, std::array<bool, 3> periodic, std::string* why) {
    auto fail = [&](const std::string& m) {
        if (why) *why = m;
        return false;
    };
    if (blocks.empty()) return fail("no block");
    int Lmax = 0;
    for (const auto& b : blocks) Lmax = std::max(Lmax, b.level);
    if (Lmax * dim > 30) return fail("too fine to check by fine cells");
    const int n = 1 << Lmax;
    const std::int64_t cells = std::int64_t(1) << (Lmax * dim);
    std::vector<std::int8_t> level(std::size_t(cells), -1);
    const int nz = dim == 3 ? n : 1;
    for (std::size_t k = 0; k < blocks.size(); ++k) {
        const WabbitBlockId& b = blocks[k];
        if (b.level < 0) return fail("block " + std::to_string(k) + " has a negative level");
        const int s = 1 << (Lmax - b.level);
        for (int a = 0; a < dim; ++a)
            if (b.index[std::size_t(a)] < 0 || b.index[std::size_t(a)] >= (1 << b.level)) return fail("block " + std::to_string(k) + " lies outside the domain");
        for (int z = 0; z < (dim == 3 ? s : 1); ++z)
            for (int y = 0; y < s; ++y)
                for (int x = 0; x < s; ++x) {
                    const std::int64_t cx = std::int64_t(b.index[0]) * s + x, cy = std::int64_t(b.index[1]) * s + y,
                                       cz = dim == 3 ? std::int64_t(b.index[2]) * s + z : 0;
                    std::int8_t& slot = level[std::size_t(cx + n * (cy + std::int64_t(n) * cz))];
                    if (slot >= 0) return fail("block " + std::to_string(k) + " overlaps another");
                    slot = std::int8_t(b.level);
                }
    }
    for (std::int64_t c = 0; c < cells; ++c)
        if (level[std::size_t(c)] < 0) return fail("the blocks leave a hole");
    for (int z = 0; z < nz; ++z)
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                const int here = level[std::size_t(x + std::int64_t(n) * (y + std::int64_t(n) * z))];
                for (int dz = (dim == 3 ? -1 : 0); dz <= (dim == 3 ? 1 : 0); ++dz)
                    for (int dy = -1; dy <= 1; ++dy)
                        for (int dx = -1; dx <= 1; ++dx) {
                            int q[3] = {x + dx, y + dy, z + dz};
                            bool inside = true;
                            for (int a = 0; a < dim; ++a) {
                                if (q[a] >= 0 && q[a] < n) continue;
                                if (!periodic[std::size_t(a)]) inside = false;
                                q[a] = (q[a] + n) % n;
                            }
                            if (!inside) continue;
                            const int there = level[std::size_t(q[0] + std::int64_t(n) * (q[1] + std::int64_t(n) * q[2]))];
                            if (std::abs(here - there) > 1)
                                return fail("levels " + std::to_string(here) + " and " + std::to_string(there) + " touch at fine cell (" +
                                            std::to_string(x) + ", " + std::to_string(y) + ", " + std::to_string(z) + ")");
                        }
            }
    return true;
}

namespace {

void writeSlab(hid_t ds, const std::vector<hsize_t>& shape, hsize_t first, hsize_t count, const double* data) {
    std::vector<hsize_t> start(shape.size(), 0), cnt = shape;
    start[0] = first;
    cnt[0] = count;
    h5::Handle file(H5Dget_space(ds), h5::Handle::DataspaceK);
    h5::Handle mem(H5Screate_simple(int(cnt.size()), cnt.data(), nullptr), h5::Handle::DataspaceK);
    if (H5Sselect_hyperslab(file.id(), H5S_SELECT_SET, start.data(), nullptr, cnt.data(), nullptr) < 0 ||
        H5Dwrite(ds, H5T_NATIVE_DOUBLE, mem.id(), file.id(), H5P_DEFAULT, data) < 0)
        throw RuntimeError("cannot write blocks " + std::to_string(first) + ".." + std::to_string(first + count - 1) + h5::causeSuffix());
}

}  // namespace

std::int64_t writeWabbitWorkBytes(std::int64_t blocks, const WabbitWriteOptions& o) {
    const std::int64_t n = o.bs + 2 * o.ghosts + 1;
    std::int64_t nodes = 1;
    for (int a = 0; a < o.dim; ++a) nodes *= n;
    const std::int64_t batch = std::min<std::int64_t>(std::max(o.batchBlocks, 1), std::max<std::int64_t>(blocks, 1));
    // One batch of values; per block: origin and spacing (2 dim doubles), tree code,
    // level, status, procs, ids; the sorted copy of the block list.
    return batch * nodes * 8 + blocks * (2 * o.dim * 8 + 8 + 4 * 4 + 16);
}

WabbitWriteSummary writeWabbit(const std::string& path, const std::vector<WabbitBlockId>& blocks, const WabbitWriteOptions& o,
                               const WabbitFunction& f) {
    const int D = o.dim;
    if (D != 2 && D != 3) throw InputError("WABBIT writer: dim must be 2 or 3 (got " + std::to_string(D) + ")");
    if (o.bs < 2 || o.bs > 4096) throw InputError("WABBIT writer: the block size must be in 2..4096 cells (got " + std::to_string(o.bs) + ")");
    if (o.ghosts < 0 || o.ghosts > o.bs) throw InputError("WABBIT writer: the ghost count must be in 0..Bs (got " + std::to_string(o.ghosts) + ")");
    if (o.batchBlocks < 1) throw InputError("WABBIT writer: the batch must hold at least one block");
    if (blocks.empty()) throw InputError("WABBIT writer: no block to write");
    if (!f) throw InputError("WABBIT writer: no field function");
    for (int a = 0; a < D; ++a)
        if (!(o.domain[std::size_t(a)] > 0)) throw InputError("WABBIT writer: the domain size must be positive");
    int finest = 0;
    for (std::size_t k = 0; k < blocks.size(); ++k) {
        const WabbitBlockId& b = blocks[k];
        if (b.level < 0 || b.level > 30) throw InputError("WABBIT writer: block " + std::to_string(k) + " has level " + std::to_string(b.level));
        for (int a = 0; a < D; ++a)
            if (b.index[std::size_t(a)] < 0 || b.index[std::size_t(a)] >= (1 << b.level))
                throw InputError("WABBIT writer: block " + std::to_string(k) + " lies outside the domain");
        finest = std::max(finest, b.level);
    }
    const int maxLevel = o.maxLevel < 0 ? finest : o.maxLevel;
    if (maxLevel < finest) throw InputError("WABBIT writer: max_level " + std::to_string(maxLevel) + " is below the finest block level " + std::to_string(finest));
    if (maxLevel * D > 62) throw InputError("WABBIT writer: max_level " + std::to_string(maxLevel) + " does not fit a 64-bit tree code");
    if (double(o.bs) * double(1 << std::min(finest, 30)) > 2.0e9) throw InputError("WABBIT writer: more than 2e9 fine cells per axis");

    const std::int64_t N = std::int64_t(blocks.size());
    const int g = o.ghosts, n = o.bs + 2 * g + 1;
    std::int64_t nodes = 1;
    for (int a = 0; a < D; ++a) nodes *= n;
    const std::array<std::int64_t, 3> fineCells{std::int64_t(o.bs) << finest, std::int64_t(o.bs) << finest, std::int64_t(o.bs) << finest};
    std::array<double, 3> h{0, 0, 0};
    for (int a = 0; a < D; ++a) h[std::size_t(a)] = o.domain[std::size_t(a)] / double(fineCells[std::size_t(a)]);

    AtomicOutput out(path);
    h5::writeFile(out.tempPath(), path, [&](const hid_t root) {
        std::vector<hsize_t> shape{hsize_t(N)};
        for (int a = 0; a < D; ++a) shape.push_back(hsize_t(n));
        h5::Handle space(H5Screate_simple(int(shape.size()), shape.data(), nullptr), h5::Handle::DataspaceK);
        h5::Handle plist(H5Pcreate(H5P_DATASET_CREATE), h5::Handle::PlistK);
        H5Pset_obj_track_times(plist.id(), 0);
        std::vector<hsize_t> chunk = shape;
        chunk[0] = 1;
        H5Pset_chunk(plist.id(), int(chunk.size()), chunk.data());
        h5::Handle ds(H5Dcreate2(root, "blocks", H5T_NATIVE_DOUBLE, space.id(), H5P_DEFAULT, plist.id(), H5P_DEFAULT), h5::Handle::DatasetK);
        if (!ds.valid()) throw RuntimeError(fileMessage(path, "cannot create dataset 'blocks'"));
        const int bsAttr = o.bs + 2 * g;
        h5::writeAttr(ds.id(), "block-size", std::vector<int>{bsAttr, bsAttr, D == 3 ? bsAttr : 1});
        h5::writeAttr(ds.id(), "domain-size", std::vector<double>(o.domain.begin(), o.domain.begin() + D));
        h5::writeAttr(ds.id(), "time", std::vector<double>{o.time});
        h5::writeAttr(ds.id(), "iteration", std::vector<int>{o.iteration});
        h5::writeAttr(ds.id(), "total_number_blocks", std::vector<int>{int(N)});
        h5::writeAttr(ds.id(), "periodic_BC", std::vector<int>{int(o.periodic[0]), int(o.periodic[1]), int(o.periodic[2])});
        h5::writeAttr(ds.id(), "symmetry_BC", std::vector<int>{0, 0, 0});
        h5::writeAttr(ds.id(), "version", std::vector<int>{o.version});
        h5::writeAttr(ds.id(), "max_level", std::vector<int>{maxLevel});
        h5::writeAttr(ds.id(), "dim", std::vector<int>{D});

        // Block values, one batch at a time.
        const std::int64_t batch = std::min<std::int64_t>(o.batchBlocks, N);
        std::vector<double> buf(std::size_t(batch * nodes));
        for (std::int64_t b0 = 0; b0 < N; b0 += batch) {
            const std::int64_t cnt = std::min(batch, N - b0);
            parallelFor(0, cnt * (D == 3 ? n : 1), [&](std::int64_t t) {
                const std::int64_t k = b0 + t / (D == 3 ? n : 1);
                const int z = D == 3 ? int(t % n) : 0;
                const WabbitBlockId& b = blocks[std::size_t(k)];
                const std::int64_t s = std::int64_t(1) << (finest - b.level);
                auto world = [&](int a, int i) {
                    std::int64_t fi = (std::int64_t(b.index[std::size_t(a)]) * o.bs + i) * s;
                    if (o.periodic[std::size_t(a)]) fi = (fi % fineCells[std::size_t(a)] + fineCells[std::size_t(a)]) % fineCells[std::size_t(a)];
                    return double(fi) * h[std::size_t(a)];
                };
                const double wz = D == 3 ? world(2, z - g) : 0.0;
                double* dst = buf.data() + (k - b0) * nodes + std::int64_t(z) * n * n;
                for (int y = 0; y < n; ++y) {
                    const double wy = world(1, y - g);
                    for (int x = 0; x < n; ++x) dst[std::int64_t(y) * n + x] = f(world(0, x - g), wy, wz);
                }
            });
            writeSlab(ds.id(), shape, hsize_t(b0), hsize_t(cnt), buf.data());
        }

        // Per-block metadata (small: O(blocks)).
        const std::size_t nb = static_cast<std::size_t>(N), nd = static_cast<std::size_t>(N * D);
        std::vector<double> origin(nd), spacing(nd);
        std::vector<std::int64_t> tc(nb);
        std::vector<int> level(nb), zeros(nb, 0), ids(nb);
        for (std::int64_t k = 0; k < N; ++k) {
            const WabbitBlockId& b = blocks[std::size_t(k)];
            for (int a = 0; a < D; ++a) {
                const double width = o.domain[std::size_t(a)] / double(1 << b.level);
                const double dx = width / o.bs;
                const std::size_t col = std::size_t(D - 1 - a);  // columns reversed: (z, y, x)
                origin[std::size_t(k * D) + col] = b.index[std::size_t(a)] * width - g * dx;
                spacing[std::size_t(k * D) + col] = dx;
            }
            tc[std::size_t(k)] = treecode(b, D, maxLevel);
            level[std::size_t(k)] = b.level;
            ids[std::size_t(k)] = int(k);
        }
        ds.closeChecked("dataset 'blocks'");
        h5::writeDataset(root, "coords_origin", origin, {hsize_t(N), hsize_t(D)});
        h5::writeDataset(root, "coords_spacing", spacing, {hsize_t(N), hsize_t(D)});
        h5::writeDataset(root, "block_treecode_num", tc, {hsize_t(N)});
        h5::writeDataset(root, "level", level, {hsize_t(N)});
        h5::writeDataset(root, "refinement_status", zeros, {hsize_t(N)});
        h5::writeDataset(root, "procs", zeros, {hsize_t(N)});
        h5::writeDataset(root, "lgt_ids", ids, {hsize_t(N)});
    });
    out.commit();

    WabbitWriteSummary sum;
    sum.blocks = N;
    sum.blocksPerLevel.assign(std::size_t(finest + 1), 0);
    for (const auto& b : blocks) ++sum.blocksPerLevel[std::size_t(b.level)];
    sum.bytes = fileBytes(path);
    sum.workBytes = writeWabbitWorkBytes(N, o);
    return sum;
}

}  // namespace wavamr
