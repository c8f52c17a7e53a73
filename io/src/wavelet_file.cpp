// The native wavelet file *.wlt.h5; layout in docs/formats.md.
#include "wavamr/io/wavelet_file.h"

#include <hdf5.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <filesystem>
#include <vector>

#include "detail_code.h"
#include "hdf5_util.h"
#include "input_checks.h"
#include "wavamr/error.h"
#include "wavamr/atomic_file.h"
#include "wavamr/wavelet/sparse.h"

namespace wavamr {

namespace {
constexpr const char* kFormat = "wavamr-wavelet";
constexpr int kLatestVersion = 3;

/// Largest |d|/q the quantised coding takes (the integers stay exact in a double).
constexpr double kMaxQuantised = 4503599627370496.0;  // 2^52

/// The value coding a version-2 file of @p f with @p opt uses, and its step.
code::ValueCoding valueCoding(const WaveletField& f, const WaveletFileOptions& opt, double& q) {
    q = quantisationStep(f, opt);
    if (q > 0) {
        double maxAbs = 0;
        for (double v : f.value) maxAbs = std::max(maxAbs, std::abs(v));
        double maxCoarse = 0;
        for (double v : f.coarse) maxCoarse = std::max(maxCoarse, std::abs(v));
        if (maxAbs / q < kMaxQuantised && maxCoarse / code::coarseStep(q) < kMaxQuantised) return code::ValueCoding::Quantised;
        q = 0;  // a step too fine for the values: keep them as floats
    }
    return opt.float32Values ? code::ValueCoding::Float32 : code::ValueCoding::Float64;
}

void checkOptions(const std::string& path, const WaveletFileOptions& opt) {
    if (opt.version < 1 || opt.version > 3)
        throw InputError(fileMessage(path, "wavelet file version " + std::to_string(opt.version) + " cannot be written (1, 2 or 3)"));
    if (!(opt.quantisation >= 0) || !std::isfinite(opt.quantisation))
        throw InputError(fileMessage(path, "the quantisation must be a finite number >= 0"));
    if (opt.version == 1 && (opt.quantisation > 0 || opt.float32Values))
        throw InputError(fileMessage(path, "version 1 stores float64 values only (no quantisation, no float32)"));
    if (opt.zstdLevel < 1 || opt.zstdLevel > 19) throw InputError(fileMessage(path, "the zstd level must be in 1..19"));
    if (opt.classStepLog2 < 1 || opt.classStepLog2 > 8) throw InputError(fileMessage(path, "the class step must be 2^1..2^8"));
}
}  // namespace

namespace {
std::int64_t datasetLength(const std::string& path, hid_t root, const char* name) {
    if (!h5::hasLink(root, name)) throw InputError(fileMessage(path, std::string("missing dataset '") + name + "'"));
    h5::Handle ds(H5Dopen2(root, name, H5P_DEFAULT), h5::Handle::DatasetK);
    if (!ds.valid()) throw InputError(fileMessage(path, std::string("'") + name + "' is not a readable dataset"));
    h5::Handle space(H5Dget_space(ds.id()), h5::Handle::DataspaceK);
    const hssize_t n = H5Sget_simple_extent_npoints(space.id());
    if (n < 0) throw InputError(fileMessage(path, std::string("cannot read the size of '") + name + "'"));
    return std::int64_t(n);
}
}  // namespace

namespace {
/// The details a quantised file stores: those whose value is not 0 (their
/// order kept). The others are points kept only for the closure whose
/// detail rounds to 0; the reader gets them back by closing the set again.
WaveletField nonzeroDetails(const WaveletField& f) {
    WaveletField s;
    s.grid = f.grid;
    const int groups = (f.grid.maxLevel() + 1) * 8;
    s.groupOffset.assign(std::size_t(groups + 1), 0);
    for (int gi = 0; gi < groups; ++gi) {
        for (std::int64_t t = f.groupOffset[std::size_t(gi)]; t < f.groupOffset[std::size_t(gi + 1)]; ++t)
            if (f.value[std::size_t(t)] != 0) {
                s.index.push_back(f.index[std::size_t(t)]);
                s.value.push_back(f.value[std::size_t(t)]);
            }
        s.groupOffset[std::size_t(gi + 1)] = std::int64_t(s.index.size());
    }
    return s;
}

/// Closes the kept set of @p f under the prediction stencils again; points it
/// adds get detail 0 (closeUnderStencils: memory follows the details).
void closeWithZeros(WaveletField& f) {
    std::vector<std::int64_t> offsets;
    std::vector<std::uint64_t> all = sortToFieldOrder(f.grid, closeUnderStencils(f.grid, f.index), offsets);
    if (all.size() == f.index.size()) return;
    std::vector<double> values(all.size(), 0.0);
    // Both lists in field order, the stored ones a subset: one merge per group.
    const int groups = (f.grid.maxLevel() + 1) * 8;
    for (int gi = 0; gi < groups; ++gi) {
        std::int64_t t = f.groupOffset[std::size_t(gi)];
        const std::int64_t e = f.groupOffset[std::size_t(gi + 1)];
        for (std::int64_t u = offsets[std::size_t(gi)]; u < offsets[std::size_t(gi + 1)] && t < e; ++u)
            if (all[std::size_t(u)] == f.index[std::size_t(t)]) values[std::size_t(u)] = f.value[std::size_t(t++)];
    }
    f.index = std::move(all);
    f.value = std::move(values);
    f.groupOffset = std::move(offsets);
}
}  // namespace

double quantisationStep(const WaveletField& f, const WaveletFileOptions& opt) {
    if (opt.version < 2 || !(opt.quantisation > 0)) return 0.0;
    const double q = 2 * opt.quantisation * f.eps * f.normValue;
    return q > 0 && std::isfinite(q) ? q : 0.0;
}

WaveletField codedField(const WaveletField& field, const WaveletFileOptions& opt) {
    WaveletField f = field;
    if (opt.version < 2) return f;
    double q = 0;
    const code::ValueCoding c = valueCoding(field, opt, q);
    for (std::vector<double>* v : {&f.coarse, &f.value}) {
        if (c == code::ValueCoding::Quantised) {
            const double step = v == &f.coarse ? code::coarseStep(q) : q;
            const std::vector<std::int64_t> k = code::quantise(*v, step);
            for (std::size_t t = 0; t < k.size(); ++t) (*v)[t] = double(k[t]) * step;
        } else if (c == code::ValueCoding::Float32) {
            for (double& x : *v) x = double(float(x));
        }
    }
    if (c == code::ValueCoding::Quantised) {
        // What the reader rebuilds: the non-zero details, closed again.
        WaveletField s = nonzeroDetails(f);
        closeWithZeros(s);
        f.index = std::move(s.index);
        f.value = std::move(s.value);
        f.groupOffset = std::move(s.groupOffset);
    }
    return f;
}

namespace {
/// CRC-32 (zlib) of a segment's index stream, high 32 bits, and of its value stream, low.
std::int64_t segmentChecksum(const std::vector<std::uint8_t>& index, const std::vector<std::uint8_t>& values) {
    const std::uint64_t a = crc32_z(crc32_z(0L, Z_NULL, 0), index.data(), index.size());
    const std::uint64_t b = crc32_z(crc32_z(0L, Z_NULL, 0), values.data(), values.size());
    return std::int64_t((a << 32) | b);
}

/// One segment of a version-3 file before compression.
struct Segment {
    int cls = code::kCoarseClass;
    double eps = 0;  ///< the eps that segments 0..this one complete
    std::int64_t details = 0;
    std::vector<std::uint8_t> index, values;
};

/// The kept details of @p f (stored values @p v: quantised integers as
/// doubles, or the values) whose class is @p cls, as a field of their own.
WaveletField classDetails(const WaveletField& f, const std::vector<int>& classOf, const std::vector<double>& v, int cls) {
    WaveletField s;
    s.grid = f.grid;
    const int groups = (f.grid.maxLevel() + 1) * 8;
    s.groupOffset.assign(std::size_t(groups + 1), 0);
    for (int gi = 0; gi < groups; ++gi) {
        for (std::int64_t t = f.groupOffset[std::size_t(gi)]; t < f.groupOffset[std::size_t(gi + 1)]; ++t)
            if (classOf[std::size_t(t)] == cls) {
                s.index.push_back(f.index[std::size_t(t)]);
                s.value.push_back(v[std::size_t(t)]);
            }
        s.groupOffset[std::size_t(gi + 1)] = std::int64_t(s.index.size());
    }
    return s;
}

/// Version 3: the coarse values, then the magnitude classes from the top,
/// then the closure points, each a segment; the index and value streams each
/// one zstd frame flushed at every segment, the parts stored segment after
/// segment in 'code' (index part, value part), so segments 0..s are a prefix.
void writeProgressive(hid_t root, const WaveletField& f, const WaveletFileOptions& opt) {
    double q = 0;
    const code::ValueCoding c = valueCoding(f, opt, q);
    const double unit = f.eps * f.normValue;
    const bool ladder = unit > 0 && std::isfinite(unit);
    const int shift = opt.classStepLog2;
    const std::size_t n = f.value.size();
    std::vector<int> classOf(n, code::kClosureClass);
    std::vector<double> stored(f.value);  // quantised: the integers k
    int top = -1;
    for (std::size_t t = 0; t < n; ++t) {
        // Class 0 (unit < |d| <= 2 unit) shares the last segment with the
        // closure: a read at the file's own eps needs both, so apart they
        // would be a prefix no eps asks for.
        if (ladder) {
            const int m = code::magnitudeClass(std::abs(f.value[t]), unit, shift);
            classOf[t] = m == 0 ? code::kClosureClass : m;
        }
        if (c == code::ValueCoding::Quantised) {
            stored[t] = double(std::llround(f.value[t] / q));
            if (stored[t] == 0) classOf[t] = -3;  // rounds to 0: not stored (the reader closes the set again)
        }
        top = std::max(top, classOf[t]);
    }
    std::vector<Segment> segs;
    {
        Segment s;
        s.values = code::encodeValues(f.coarse, f.coarse.size(), c, q);
        // No index part: the coarse points are the level-0 grid.
        segs.push_back(std::move(s));
    }
    for (int cls = top; cls >= code::kClosureClass; --cls) {
        WaveletField d = classDetails(f, classOf, stored, cls);
        if (d.index.empty() && cls != code::kClosureClass) continue;
        Segment s;
        s.cls = cls;
        s.details = std::int64_t(d.index.size());
        s.index = code::encodeIndices(d);
        if (c == code::ValueCoding::Quantised) {
            std::vector<std::int64_t> k(d.value.size());
            for (std::size_t t = 0; t < k.size(); ++t) k[t] = std::int64_t(d.value[t]);
            s.values = cls >= 0 ? code::encodeClassValues(k, code::classFloor(cls, unit, q, shift))
                                : code::encodeValues(d.value, 0, c, 1.0);  // k as zigzag varints (step 1: k itself)
        } else {
            s.values = code::encodeValues(d.value, 0, c, q);
        }
        segs.push_back(std::move(s));
    }
    // What each prefix completes: every detail above the lower edge of the
    // last class read is in, and nothing lies between that edge and the next
    // class down's upper edge (empty classes have no segment).
    for (std::size_t p = 0; p < segs.size(); ++p) {
        // The next segment down holds class c (or, the last, classes <= 0):
        // everything above 2^(c+1) eps ||u|| is in segments 0..p.
        const int below = p + 1 < segs.size() && segs[p + 1].cls > 0 ? segs[p + 1].cls : 0;
        segs[p].eps = segs[p].cls == code::kClosureClass || !ladder ? f.eps : std::ldexp(f.eps, shift * (below + 1));
    }
    std::vector<std::vector<std::uint8_t>> idxIn, valIn;
    for (const Segment& s : segs) {
        idxIn.push_back(s.index);
        valIn.push_back(s.values);
    }
    const auto idxParts = code::compressInParts(idxIn, opt.zstdLevel);
    const auto valParts = code::compressInParts(valIn, opt.zstdLevel);
    std::vector<std::uint8_t> bytes;
    std::vector<std::int64_t> cls, details, idxRaw, valRaw, idxCode, valCode, sums;
    std::vector<double> eps;
    std::int64_t totalDetails = 0;
    for (std::size_t p = 0; p < segs.size(); ++p) {
        bytes.insert(bytes.end(), idxParts[p].begin(), idxParts[p].end());
        bytes.insert(bytes.end(), valParts[p].begin(), valParts[p].end());
        cls.push_back(segs[p].cls);
        eps.push_back(segs[p].eps);
        details.push_back(segs[p].details);
        totalDetails += segs[p].details;
        idxRaw.push_back(std::int64_t(segs[p].index.size()));
        valRaw.push_back(std::int64_t(segs[p].values.size()));
        idxCode.push_back(std::int64_t(idxParts[p].size()));
        valCode.push_back(std::int64_t(valParts[p].size()));
        sums.push_back(segmentChecksum(segs[p].index, segs[p].values));
    }
    h5::writeAttr(root, "value_coding", std::string(code::valueCodingName(c)));
    h5::writeAttr(root, "quant_step", q);
    h5::writeAttr(root, "coarse_count", std::int64_t(f.coarse.size()));
    h5::writeAttr(root, "detail_count", totalDetails);
    h5::writeAttr(root, "kept_count", std::int64_t(f.index.size()));
    h5::writeAttr(root, "segment_count", std::int64_t(segs.size()));
    h5::writeAttr(root, "class_step_log2", shift);
    // The segment table: small, beside the header (read with it); one
    // attribute (each costs some 100 bytes of HDF5 headers), a row per segment.
    std::vector<std::int64_t> table;
    for (std::size_t p = 0; p < segs.size(); ++p)
        for (const std::int64_t v : {cls[p], details[p], idxRaw[p], valRaw[p], idxCode[p], valCode[p], sums[p]}) table.push_back(v);
    h5::writeAttr(root, "segment_table", table);
    h5::writeAttr(root, "segment_eps", eps);
    h5::writeDataset(root, "code", bytes, {hsize_t(bytes.size())});
}
}  // namespace

void writeWaveletFile(const std::string& path, const WaveletField& f, const WaveletFileOptions& opt) {
    checkOptions(path, opt);
    AtomicOutput out(path);
    h5::writeFile(out.tempPath(), path, [&](const hid_t root) {
        const GridHierarchy& g = f.grid;
        h5::writeAttr(root, "format", std::string(kFormat));
        h5::writeAttr(root, "version", opt.version);
        h5::writeAttr(root, "field_name", f.name);
        h5::writeAttr(root, "source_type", f.sourceType);
        std::vector<int> dims, padded, periodic, levels;
        for (int a = 0; a < 3; ++a) {
            dims.push_back(g.axis(a).size);
            padded.push_back(g.axis(a).paddedSize);
            periodic.push_back(g.axis(a).periodic ? 1 : 0);
            levels.push_back(g.axis(a).levels);
        }
        h5::writeAttr(root, "dims", dims);
        h5::writeAttr(root, "padded_dims", padded);
        h5::writeAttr(root, "periodic", periodic);
        h5::writeAttr(root, "axis_levels", levels);
        h5::writeAttr(root, "dimension", g.dimension());
        h5::writeAttr(root, "origin", std::vector<double>(f.origin.begin(), f.origin.end()));
        h5::writeAttr(root, "spacing", std::vector<double>(f.spacing.begin(), f.spacing.end()));
        h5::writeAttr(root, "order", g.order());
        h5::writeAttr(root, "max_level", g.maxLevel());
        h5::writeAttr(root, "eps", f.eps);
        h5::writeAttr(root, "norm", std::string(normName(f.norm)));
        h5::writeAttr(root, "norm_value", f.normValue);
        h5::writeAttr(root, "input_min", f.inputMin);
        h5::writeAttr(root, "input_max", f.inputMax);
        if (opt.version == 1) {
            h5::writeDataset(root, "coarse", f.coarse, {hsize_t(g.count(2, 0)), hsize_t(g.count(1, 0)), hsize_t(g.count(0, 0))});
            h5::writeDataset(root, "group_offset", f.groupOffset, {hsize_t(f.groupOffset.size())});
            h5::writeDataset(root, "detail_index", f.index, {hsize_t(f.index.size())});
            h5::writeDataset(root, "detail_value", f.value, {hsize_t(f.value.size())});
        } else if (opt.version == 3) {
            writeProgressive(root, f, opt);
        } else {
            // One dataset, two zstd frames: the index stream, then the values
            // (coarse values first, then the details in the field's order).
            double q = 0;
            const code::ValueCoding c = valueCoding(f, opt, q);
            // Quantised: only the details that do not round to 0.
            WaveletField nonzero;
            if (c == code::ValueCoding::Quantised) {
                WaveletField k = f;
                for (double& v : k.value) v = double(std::llround(v / q));
                nonzero = nonzeroDetails(k);
                for (double& v : nonzero.value) v *= q;  // back to values: encodeValues rounds them to the same k
            }
            const WaveletField& stored = c == code::ValueCoding::Quantised ? nonzero : f;
            const std::vector<std::uint8_t> indexBytes = code::encodeIndices(stored);
            std::vector<double> values;
            values.reserve(f.coarse.size() + stored.value.size());
            values.insert(values.end(), f.coarse.begin(), f.coarse.end());
            values.insert(values.end(), stored.value.begin(), stored.value.end());
            const std::vector<std::uint8_t> valueBytes = code::encodeValues(values, f.coarse.size(), c, q);
            std::vector<std::uint8_t> frames = code::compress(indexBytes, opt.zstdLevel);
            const std::int64_t indexFrameBytes = std::int64_t(frames.size());
            const std::vector<std::uint8_t> valueFrame = code::compress(valueBytes, opt.zstdLevel);
            frames.insert(frames.end(), valueFrame.begin(), valueFrame.end());
            h5::writeAttr(root, "value_coding", std::string(code::valueCodingName(c)));
            h5::writeAttr(root, "quant_step", q);
            h5::writeAttr(root, "coarse_count", std::int64_t(f.coarse.size()));
            h5::writeAttr(root, "detail_count", std::int64_t(stored.index.size()));
            // The kept set the reader closes the stored one to is a subset of
            // the field's (equal for quantisation <= 1): an upper bound, for
            // the preflights that read the sizes only.
            h5::writeAttr(root, "kept_count", std::int64_t(f.index.size()));
            h5::writeAttr(root, "index_bytes", std::int64_t(indexBytes.size()));
            h5::writeAttr(root, "value_bytes", std::int64_t(valueBytes.size()));
            h5::writeAttr(root, "index_code_bytes", indexFrameBytes);
            h5::writeDataset(root, "code", frames, {hsize_t(frames.size())});
        }
    });
    out.commit();
}

bool isWaveletFile(const std::string& path) {
    h5::Silence quiet;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) return false;  // a FIFO would block H5Fis_hdf5
    if (H5Fis_hdf5(path.c_str()) <= 0) return false;
    try {
        h5::File file = h5::File::open(path);
        return h5::hasAttr(file.id(), "format") && h5::readStringAttr(path, file.id(), "format") == kFormat;
    } catch (const std::exception&) {
        return false;
    }
}

namespace {
/// The counts and value coding that versions 2 and 3 share, checked against
/// the grid: coarse_count the level-0 points, kept_count within the padded
/// grid, detail_count within kept_count, a positive quant_step where quantised.
struct CodedHeader {
    std::int64_t coarse = 0, details = 0, kept = 0;
    code::ValueCoding coding{};
    double quantStep = 0;
};
CodedHeader readCodedHeader(const std::string& path, hid_t root, const GridHierarchy& g) {
    auto fail = [&](const std::string& what) { throw InputError(fileMessage(path, what)); };
    CodedHeader h;
    h.coarse = h5::readAttr<std::int64_t>(path, root, "coarse_count");
    if (h.coarse != g.levelCount(0))
        fail("coarse_count " + std::to_string(h.coarse) + " is not the level-0 grid's " + std::to_string(g.levelCount(0)) + " points");
    h.details = h5::readAttr<std::int64_t>(path, root, "detail_count");
    h.kept = h5::readAttr<std::int64_t>(path, root, "kept_count");
    if (h.kept < 0 || h.kept > g.paddedCount() - h.coarse)
        fail("kept_count " + std::to_string(h.kept) + " is outside 0.." + std::to_string(g.paddedCount() - h.coarse));
    if (h.details < 0 || h.details > h.kept) fail("detail_count " + std::to_string(h.details) + " is outside 0.." + std::to_string(h.kept));
    h.coding = code::parseValueCoding(path, h5::readStringAttr(path, root, "value_coding"));
    h.quantStep = h5::readAttr<double>(path, root, "quant_step");
    if (h.coding == code::ValueCoding::Quantised && !(h.quantStep > 0 && std::isfinite(h.quantStep))) fail("quantised values need a positive quant_step");
    return h;
}

/// The coarse values and kept details of a version-2 file, every size checked
/// before anything of that size is allocated.
void readCoded(const std::string& path, hid_t root, WaveletField& f) {
    auto fail = [&](const std::string& what) { throw InputError(fileMessage(path, what)); };
    const GridHierarchy& g = f.grid;
    const CodedHeader h = readCodedHeader(path, root, g);
    const std::int64_t coarse = h.coarse, details = h.details, kept = h.kept;
    const code::ValueCoding c = h.coding;
    const double q = h.quantStep;
    const std::int64_t indexBytes = h5::readAttr<std::int64_t>(path, root, "index_bytes");
    const std::int64_t valueBytes = h5::readAttr<std::int64_t>(path, root, "value_bytes");
    const std::int64_t indexFrameBytes = h5::readAttr<std::int64_t>(path, root, "index_code_bytes");
    // A varint takes 1..10 bytes: one per kept point and one count per group
    // (levels 1..J, families 1..7) in the index stream; a float 4 or 8.
    const std::int64_t counts = 7 * std::int64_t(g.maxLevel());
    if (indexBytes < details + counts || indexBytes > 10 * (details + counts))
        fail("index_bytes " + std::to_string(indexBytes) + " does not fit " + std::to_string(details) +
             " kept points and their group counts (1 to 10 bytes each)");
    const std::int64_t values = coarse + details;
    const std::int64_t w = c == code::ValueCoding::Float32 ? 4 : c == code::ValueCoding::Float64 ? 8 : 0;
    if (w > 0 ? valueBytes != w * values : (valueBytes < values || valueBytes > 10 * values))
        fail("value_bytes " + std::to_string(valueBytes) + " does not fit " + std::to_string(values) + " " + code::valueCodingName(c) +
             " values");
    const std::int64_t stored = datasetLength(path, root, "code");
    if (indexFrameBytes <= 0 || indexFrameBytes >= stored)
        fail("index_code_bytes " + std::to_string(indexFrameBytes) + " does not split the " + std::to_string(stored) +
             " bytes of 'code' into two frames");
    const std::vector<std::uint8_t> frames = h5::readDataset<std::uint8_t>(path, root, "code");
    {
        const std::vector<std::uint8_t> frame(frames.begin(), frames.begin() + indexFrameBytes);
        const std::vector<std::uint8_t> bytes = code::decompress(path, "detail index stream", frame, indexBytes);
        code::decodeIndices(path, details, bytes, f);
    }
    const std::vector<std::uint8_t> frame(frames.begin() + indexFrameBytes, frames.end());
    const std::vector<std::uint8_t> bytes = code::decompress(path, "value stream", frame, valueBytes);
    std::vector<double> v = code::decodeValues(path, bytes, values, std::size_t(coarse), c, q);
    f.coarse.assign(v.begin(), v.begin() + coarse);
    v.erase(v.begin(), v.begin() + coarse);
    f.value = std::move(v);
    // Quantised files leave out the details that round to 0: close the set again.
    if (c == code::ValueCoding::Quantised) closeWithZeros(f);
    if (std::int64_t(f.index.size()) > kept)
        fail("the closure of the stored details holds " + std::to_string(f.index.size()) + " points, kept_count says at most " +
             std::to_string(kept));
}
}  // namespace

namespace {
/// Reads bytes [0, n) of the uint8 dataset 'code' (a hyperslab: HDF5 reads
/// only those bytes of a contiguous dataset).
std::vector<std::uint8_t> readCodePrefix(const std::string& path, hid_t root, std::int64_t n, std::int64_t stored) {
    h5::Handle ds(H5Dopen2(root, "code", H5P_DEFAULT), h5::Handle::DatasetK);
    if (!ds.valid()) throw InputError(fileMessage(path, "'code' is not a readable dataset"));
    h5::checkDatasetStorage(path, ds.id(), "code", std::uint64_t(stored));
    std::vector<std::uint8_t> out(static_cast<std::size_t>(n));
    if (n == 0) return out;
    h5::Handle fileSpace(H5Dget_space(ds.id()), h5::Handle::DataspaceK);
    const hsize_t start = 0, count = hsize_t(n);
    if (H5Sselect_hyperslab(fileSpace.id(), H5S_SELECT_SET, &start, nullptr, &count, nullptr) < 0)
        throw InputError(fileMessage(path, "cannot select the first " + std::to_string(n) + " bytes of 'code'"));
    h5::Handle memSpace(H5Screate_simple(1, &count, nullptr), h5::Handle::DataspaceK);
    if (H5Dread(ds.id(), H5T_NATIVE_UINT8, memSpace.id(), fileSpace.id(), H5P_DEFAULT, out.data()) < 0)
        throw InputError(fileMessage(path, "cannot read the first " + std::to_string(n) + " bytes of 'code'"));
    return out;
}

/// Columns of 'segment_table': class, details, index bytes, value bytes,
/// index code bytes, value code bytes, checksum.
constexpr std::size_t kTableColumns = 7;

/// The segment table of a version-3 file, every entry checked against the
/// grid, the counts and the others (nothing is allocated from it unchecked).
struct SegmentTable {
    std::vector<std::int64_t> cls, details, idxRaw, valRaw, idxCode, valCode, sums;
    std::vector<double> eps;
    std::size_t size() const { return cls.size(); }
    /// Segments 0..result complete @p eps (all of them for eps <= the file's).
    std::size_t lastFor(double eps, double fileEps) const {
        if (!(eps > fileEps)) return size() - 1;
        for (std::size_t p = 0; p < size(); ++p)
            if (this->eps[p] <= eps) return p;
        return size() - 1;
    }
};

SegmentTable readSegmentTable(const std::string& path, hid_t root, const GridHierarchy& g, std::int64_t coarse, std::int64_t details,
                              code::ValueCoding c, double fileEps) {
    auto fail = [&](const std::string& what) { throw InputError(fileMessage(path, "segment table: " + what)); };
    const std::int64_t count = h5::readAttr<std::int64_t>(path, root, "segment_count");
    if (count < 2 || count > code::kMaxClass + 3)
        fail("segment_count " + std::to_string(count) + " is outside 2.." + std::to_string(code::kMaxClass + 3));
    const std::size_t n = std::size_t(count);
    SegmentTable t;
    const std::vector<std::int64_t> table = h5::readVectorAttr<std::int64_t>(path, root, "segment_table", n * kTableColumns);
    t.eps = h5::readVectorAttr<double>(path, root, "segment_eps", n);
    for (std::vector<std::int64_t>* col : {&t.cls, &t.details, &t.idxRaw, &t.valRaw, &t.idxCode, &t.valCode, &t.sums}) col->resize(n);
    for (std::size_t p = 0; p < n; ++p) {
        const std::int64_t* row = table.data() + p * kTableColumns;
        t.cls[p] = row[0];
        t.details[p] = row[1];
        t.idxRaw[p] = row[2];
        t.valRaw[p] = row[3];
        t.idxCode[p] = row[4];
        t.valCode[p] = row[5];
        t.sums[p] = row[6];
    }
    if (t.cls.front() != code::kCoarseClass || t.cls.back() != code::kClosureClass)
        fail("the first segment must hold the coarse values (class -2), the last the closure (class -1)");
    const std::int64_t counts = 7 * std::int64_t(g.maxLevel());
    const std::int64_t w = c == code::ValueCoding::Float32 ? 4 : c == code::ValueCoding::Float64 ? 8 : 0;
    std::int64_t sum = 0;
    for (std::size_t p = 0; p < n; ++p) {
        const std::string seg = "segment " + std::to_string(p) + ": ";
        if (p > 0 && p + 1 < n && !(t.cls[p] >= 1 && t.cls[p] <= code::kMaxClass && (p == 1 || t.cls[p] < t.cls[p - 1])))
            fail(seg + "classes must fall from the top, one segment each, in 1.." + std::to_string(code::kMaxClass));
        if (!std::isfinite(t.eps[p]) || t.eps[p] < fileEps || (p > 0 && t.eps[p] > t.eps[p - 1]))
            fail(seg + "eps " + std::to_string(t.eps[p]) + " is not a finite value falling to the file's eps");
        const std::int64_t k = p == 0 ? 0 : t.details[p];
        if (t.details[p] < 0 || (p == 0 && t.details[p] != 0) || k > details - sum)
            fail(seg + "details " + std::to_string(t.details[p]) + " do not fit detail_count " + std::to_string(details));
        sum += k;
        if (p == 0 ? t.idxRaw[p] != 0 : (t.idxRaw[p] < k + counts || t.idxRaw[p] > 10 * (k + counts)))
            fail(seg + "index_bytes " + std::to_string(t.idxRaw[p]) + " does not fit its " + std::to_string(k) +
                 " points and group counts (1 to 10 bytes each)");
        const std::int64_t values = p == 0 ? coarse : k;
        if (w > 0 ? t.valRaw[p] != w * values : (t.valRaw[p] < values || t.valRaw[p] > 10 * values))
            fail(seg + "value_bytes " + std::to_string(t.valRaw[p]) + " does not fit " + std::to_string(values) + " " +
                 code::valueCodingName(c) + " values");
        if (t.idxCode[p] < 0 || t.valCode[p] < 0 || t.idxCode[p] > (std::int64_t(1) << 40) || t.valCode[p] > (std::int64_t(1) << 40))
            fail(seg + "negative or huge code bytes");
    }
    if (sum != details) fail("the segments hold " + std::to_string(sum) + " details, detail_count says " + std::to_string(details));
    return t;
}

/// The coarse values and the kept details of a version-3 file, from the
/// segments that complete @p wantEps (all of them for 0).
void readProgressive(const std::string& path, hid_t root, WaveletField& f, double wantEps, WaveletReadStats* stats) {
    auto fail = [&](const std::string& what) { throw InputError(fileMessage(path, what)); };
    const GridHierarchy& g = f.grid;
    const CodedHeader h = readCodedHeader(path, root, g);
    const std::int64_t coarse = h.coarse, details = h.details, kept = h.kept;
    const code::ValueCoding c = h.coding;
    const double q = h.quantStep;
    const SegmentTable t = readSegmentTable(path, root, g, coarse, details, c, f.eps);
    const int shift = h5::readAttr<int>(path, root, "class_step_log2");
    if (shift < 1 || shift > 8) fail("class_step_log2 " + std::to_string(shift) + " is outside 1..8");
    const std::int64_t stored = datasetLength(path, root, "code");
    std::int64_t total = 0;
    for (std::size_t p = 0; p < t.size(); ++p) total += t.idxCode[p] + t.valCode[p];
    if (total != stored)
        fail("the segments' code bytes add up to " + std::to_string(total) + ", 'code' holds " + std::to_string(stored));
    const std::size_t last = t.lastFor(wantEps, f.eps);
    std::int64_t prefix = 0;
    for (std::size_t p = 0; p <= last; ++p) prefix += t.idxCode[p] + t.valCode[p];
    const std::vector<std::uint8_t> bytes = readCodePrefix(path, root, prefix, stored);
    if (stats) {
        stats->codeBytesRead = prefix;
        stats->codeBytes = stored;
        stats->segmentsRead = int(last + 1);
        stats->segments = int(t.size());
        stats->eps = t.eps[last];
    }
    std::int64_t idxTotal = 0, valTotal = 0;
    for (std::size_t p = 0; p < t.size(); ++p) {
        idxTotal += t.idxRaw[p];
        valTotal += t.valRaw[p];
    }
    code::PartDecoder idx(path, "detail index stream", idxTotal), val(path, "value stream", valTotal);
    const double unit = f.eps * f.normValue;
    const int groups = (g.maxLevel() + 1) * 8;
    std::vector<WaveletField> parts;
    std::size_t at = 0;
    for (std::size_t p = 0; p <= last; ++p) {
        const bool end = p + 1 == t.size();
        const std::vector<std::uint8_t> ib = idx.next(bytes.data() + at, std::size_t(t.idxCode[p]), t.idxRaw[p], end);
        at += std::size_t(t.idxCode[p]);
        const std::vector<std::uint8_t> vb = val.next(bytes.data() + at, std::size_t(t.valCode[p]), t.valRaw[p], end);
        at += std::size_t(t.valCode[p]);
        if (segmentChecksum(ib, vb) != t.sums[p]) fail("segment " + std::to_string(p) + " does not match its checksum (a damaged file)");
        if (p == 0) {
            f.coarse = code::decodeValues(path, vb, coarse, std::size_t(coarse), c, q);
            continue;
        }
        WaveletField d;
        d.grid = g;
        code::decodeIndices(path, t.details[p], ib, d);
        if (c == code::ValueCoding::Quantised && t.cls[p] >= 0)
            d.value = code::decodeClassValues(path, vb, t.details[p], code::classFloor(int(t.cls[p]), unit, q, shift), q);
        else
            d.value = code::decodeValues(path, vb, t.details[p], 0, c, q);
        parts.push_back(std::move(d));
    }
    // Merge the segments group by group into the field's order.
    f.index.clear();
    f.value.clear();
    f.groupOffset.assign(std::size_t(groups + 1), 0);
    std::vector<std::pair<std::uint64_t, double>> group;
    for (int gi = 0; gi < groups; ++gi) {
        group.clear();
        for (const WaveletField& d : parts)
            for (std::int64_t u = d.groupOffset[std::size_t(gi)]; u < d.groupOffset[std::size_t(gi + 1)]; ++u)
                group.emplace_back(d.index[std::size_t(u)], d.value[std::size_t(u)]);
        std::sort(group.begin(), group.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
        for (std::size_t u = 0; u < group.size(); ++u) {
            if (u > 0 && group[u].first == group[u - 1].first) fail("a kept point is stored in two segments");
            f.index.push_back(group[u].first);
            f.value.push_back(group[u].second);
        }
        f.groupOffset[std::size_t(gi + 1)] = std::int64_t(f.index.size());
    }
    // Details left out (rounded to 0, or in segments not read) come back as 0
    // where the stencils of those read need them.
    closeWithZeros(f);
    f.eps = t.eps[last];
    if (std::int64_t(f.index.size()) > kept)
        fail("the closure of the stored details holds " + std::to_string(f.index.size()) + " points, kept_count says at most " +
             std::to_string(kept));
}
}  // namespace

WaveletField readWaveletFile(const std::string& path) { return readWaveletFile(path, WaveletReadOptions{}); }

WaveletField readWaveletFile(const std::string& path, const WaveletReadOptions& opt, WaveletReadStats* stats) {
    if (!(opt.eps >= 0) || !std::isfinite(opt.eps)) throw InputError(fileMessage(path, "the eps to read at must be a finite number >= 0"));
    h5::Silence quiet;
    h5::File file = h5::File::openChecked(path);
    const hid_t root = file.id();
    if (!h5::hasAttr(root, "format") || h5::readStringAttr(path, root, "format") != kFormat)
        throw InputError(fileMessage(path, "an HDF5 file, but not a wavamr wavelet file (no format = \"wavamr-wavelet\")"));
    const int version = h5::readAttr<int>(path, root, "version");
    if (version < 1 || version > kLatestVersion)
        throw InputError(fileMessage(path, "wavelet file version " + std::to_string(version) + " is not supported (expected 1, 2 or 3)"));
    const auto dims = h5::readVectorAttr<int>(path, root, "dims", 3);
    const auto padded = h5::readVectorAttr<int>(path, root, "padded_dims", 3);
    const auto periodic = h5::readVectorAttr<int>(path, root, "periodic", 3);
    const auto levels = h5::readVectorAttr<int>(path, root, "axis_levels", 3);
    const int order = h5::readAttr<int>(path, root, "order");
    WaveletField f;
    try {
        f.grid = GridHierarchy({dims[0], dims[1], dims[2]}, {periodic[0] != 0, periodic[1] != 0, periodic[2] != 0}, order);
    } catch (const InputError& e) {
        throw InputError(fileMessage(path, e.what()));
    }
    for (int a = 0; a < 3; ++a)
        if (f.grid.axis(a).paddedSize != padded[std::size_t(a)] || f.grid.axis(a).levels != levels[std::size_t(a)])
            throw InputError(fileMessage(path, "axis layout in the file (padded " + std::to_string(padded[std::size_t(a)]) +
                                                   ", levels " + std::to_string(levels[std::size_t(a)]) +
                                                   ") differs from this version's layout for its dims"));
    if (h5::readAttr<int>(path, root, "max_level") != f.grid.maxLevel())
        throw InputError(fileMessage(path, "max_level does not match the axis levels"));
    const auto origin = h5::readVectorAttr<double>(path, root, "origin", 3);
    const auto spacing = h5::readVectorAttr<double>(path, root, "spacing", 3);
    for (int a = 0; a < 3; ++a) {
        f.origin[std::size_t(a)] = origin[std::size_t(a)];
        f.spacing[std::size_t(a)] = spacing[std::size_t(a)];
        if (!(spacing[std::size_t(a)] > 0)) throw InputError(fileMessage(path, "spacing must be positive"));
    }
    detail::checkGeometry(path, std::array<int, 3>{dims[0], dims[1], dims[2]}, f.origin, f.spacing, /*dense=*/false);
    f.name = h5::readStringAttr(path, root, "field_name");
    f.sourceType = h5::readStringAttr(path, root, "source_type");
    f.eps = h5::readAttr<double>(path, root, "eps");
    try {
        f.norm = parseNorm(h5::readStringAttr(path, root, "norm"));
    } catch (const InputError& e) {
        throw InputError(fileMessage(path, e.what()));
    }
    f.normValue = h5::readAttr<double>(path, root, "norm_value");
    f.inputMin = h5::readAttr<double>(path, root, "input_min");
    f.inputMax = h5::readAttr<double>(path, root, "input_max");
    for (const double x : {f.eps, f.normValue, f.inputMin, f.inputMax})
        if (!std::isfinite(x)) throw InputError(fileMessage(path, "a non-finite eps, norm_value, input_min or input_max"));
    if (version == 1) {
        // Every extent checked against the grid and against the others before
        // anything is read: nothing is sized by what the file merely declares.
        const GridHierarchy& g = f.grid;
        const std::vector<hsize_t> coarseShape = {hsize_t(g.count(2, 0)), hsize_t(g.count(1, 0)), hsize_t(g.count(0, 0))};
        const std::vector<hsize_t> groupShape = {hsize_t((g.maxLevel() + 1) * 8 + 1)};
        const std::vector<hsize_t> detailShape = h5::datasetShape(path, root, "detail_index");
        if (detailShape.size() != 1 || detailShape[0] > hsize_t(g.paddedCount()))
            throw InputError(fileMessage(path, "dataset 'detail_index' is not one-dimensional with at most one entry per grid point"));
        f.coarse = h5::readDataset<double>(path, root, "coarse", nullptr, &coarseShape);
        f.groupOffset = h5::readDataset<std::int64_t>(path, root, "group_offset", nullptr, &groupShape);
        f.index = h5::readDataset<std::uint64_t>(path, root, "detail_index", nullptr, &detailShape);
        f.value = h5::readDataset<double>(path, root, "detail_value", nullptr, &detailShape);
    } else if (version == 2) {
        readCoded(path, root, f);
    } else {
        readProgressive(path, root, f, opt.eps, stats);
    }
    if (stats && version < 3) {
        stats->codeBytes = stats->codeBytesRead = version == 2 ? datasetLength(path, root, "code") : 0;
        stats->segments = stats->segmentsRead = 1;
        stats->eps = f.eps;
    }
    f.validate(path);
    return f;
}


WaveletFileSizes waveletFileSizes(const std::string& path) {
    h5::Silence quiet;
    h5::File file = h5::File::openChecked(path);
    const hid_t root = file.id();
    if (!h5::hasAttr(root, "format") || h5::readStringAttr(path, root, "format") != kFormat)
        throw InputError(fileMessage(path, "an HDF5 file, but not a wavamr wavelet file (no format = \"wavamr-wavelet\")"));
    WaveletFileSizes s;
    s.version = h5::readAttr<int>(path, root, "version");
    if (s.version == 1) {
        s.coarse = datasetLength(path, root, "coarse");
        s.details = datasetLength(path, root, "detail_index");
    } else if (s.version == 2) {
        s.coarse = h5::readAttr<std::int64_t>(path, root, "coarse_count");
        s.details = h5::readAttr<std::int64_t>(path, root, "kept_count");
        if (s.coarse < 0 || s.details < 0) throw InputError(fileMessage(path, "negative coarse_count or detail_count"));
        s.valueCoding = h5::readStringAttr(path, root, "value_coding");
        s.quantStep = h5::readAttr<double>(path, root, "quant_step");
        s.indexCodeBytes = h5::readAttr<std::int64_t>(path, root, "index_code_bytes");
        const std::int64_t stored = datasetLength(path, root, "code");
        if (s.indexCodeBytes < 0 || s.indexCodeBytes > stored)
            throw InputError(fileMessage(path, "index_code_bytes " + std::to_string(s.indexCodeBytes) + " is outside the 'code' dataset's 0.." +
                                                   std::to_string(stored)));
        s.valueCodeBytes = stored - s.indexCodeBytes;
        s.headerBytes = std::int64_t(std::filesystem::file_size(path)) - s.indexCodeBytes - s.valueCodeBytes;
    } else if (s.version == 3) {
        s.coarse = h5::readAttr<std::int64_t>(path, root, "coarse_count");
        s.details = h5::readAttr<std::int64_t>(path, root, "kept_count");
        if (s.coarse < 0 || s.details < 0) throw InputError(fileMessage(path, "negative coarse_count or detail_count"));
        s.valueCoding = h5::readStringAttr(path, root, "value_coding");
        s.quantStep = h5::readAttr<double>(path, root, "quant_step");
        const std::int64_t count = h5::readAttr<std::int64_t>(path, root, "segment_count");
        if (count < 2 || count > code::kMaxClass + 3) throw InputError(fileMessage(path, "segment_count out of range"));
        const std::size_t n = std::size_t(count);
        const auto eps = h5::readVectorAttr<double>(path, root, "segment_eps", n);
        const auto table = h5::readVectorAttr<std::int64_t>(path, root, "segment_table", n * kTableColumns);
        std::vector<std::int64_t> details(n), idx(n), val(n);
        for (std::size_t t = 0; t < n; ++t) {
            details[t] = table[t * kTableColumns + 1];
            idx[t] = table[t * kTableColumns + 4];
            val[t] = table[t * kTableColumns + 5];
        }
        // The same bounds as the reader's segment table (readSegmentTable), so
        // that no sum below can overflow: counts within kept_count, code bytes
        // within 2^40 each and adding up to the 'code' dataset.
        const std::int64_t stored = datasetLength(path, root, "code");
        WaveletFileSizes::Prefix p;
        for (std::size_t t = 0; t < n; ++t) {
            const std::string seg = "segment table: segment " + std::to_string(t) + ": ";
            if (!std::isfinite(eps[t])) throw InputError(fileMessage(path, seg + "eps is not finite"));
            if (details[t] < 0 || details[t] > s.details - p.details)
                throw InputError(fileMessage(path, seg + "details " + std::to_string(details[t]) + " do not fit kept_count " + std::to_string(s.details)));
            if (idx[t] < 0 || val[t] < 0 || idx[t] > (std::int64_t(1) << 40) || val[t] > (std::int64_t(1) << 40))
                throw InputError(fileMessage(path, seg + "negative or huge code bytes"));
            p.eps = eps[t];
            p.details += details[t];
            p.codeBytes += idx[t] + val[t];
            s.indexCodeBytes += idx[t];
            s.valueCodeBytes += val[t];
            s.prefixes.push_back(p);
        }
        if (p.codeBytes != stored)
            throw InputError(fileMessage(path, "the segments' code bytes add up to " + std::to_string(p.codeBytes) + ", 'code' holds " + std::to_string(stored)));
        s.headerBytes = std::int64_t(std::filesystem::file_size(path)) - p.codeBytes;
    } else {
        throw InputError(fileMessage(path, "wavelet file version " + std::to_string(s.version) + " is not supported (expected 1, 2 or 3)"));
    }
    return s;
}

}  // namespace wavamr
