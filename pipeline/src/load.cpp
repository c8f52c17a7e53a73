#include "wavamr/pipeline/load.h"

#include <algorithm>
#include <filesystem>
#include <iostream>

#include "wavamr/error.h"
#include "wavamr/io/wavelet_file.h"
#include "wavamr/pipeline/figures.h"

namespace wavamr {

const char* inputKindName(InputKind k) {
    switch (k) {
        case InputKind::Volume: return "volume";
        case InputKind::Wavelet: return "wavelet";
        case InputKind::Wabbit: return "wabbit";
    }
    return "?";
}

InputKind inputKind(const std::string& path) {
    // "FILE.h5:/dataset" names a dataset inside FILE.h5.
    std::string file = path;
    for (const char* sep : {".h5:", ".hdf5:"})
        if (const auto at = path.find(sep); at != std::string::npos) file = path.substr(0, at + std::string(sep).size() - 1);
    std::error_code ec;
    if (!std::filesystem::exists(file, ec)) throw InputError(fileMessage(path, "no such file"));
    if (isWaveletFile(path)) return InputKind::Wavelet;
    if (isWabbitFile(path)) return InputKind::Wabbit;
    if (isVolumePath(path)) return InputKind::Volume;
    throw InputError(fileMessage(path, "not a wavamr wavelet file, a WABBIT file or a uniform volume "
                                       "(.npy, .raw, .vti, .nrrd/.nhdr, FILE.h5:/dataset)"));
}

namespace {

/// Encoding a volume holds, beyond the volume itself: the padded copy, the
/// coefficients, the keep mask and the field's per-chunk buckets, about 32
/// bytes a padded point at the peak (bench/results/wavelet.json measures
/// 26.5 bytes a point with the input).
std::int64_t volumeEncodeBytes(const GridHierarchy& g) { return g.paddedCount() * 32; }

/// Re-thresholding holds the input field, the surviving lists and the closure
/// set: about 32 bytes a detail of the input beyond the field itself.
std::int64_t rethresholdBytes(std::int64_t details) { return details * 32; }

void stage(StageLog* log, bool begin, const char* name = "") {
    if (!log) return;
    if (begin) log->begin();
    else log->end(name);
}

}  // namespace

namespace {
std::optional<WabbitRegion> wabbitRegion(const LoadOptions& o) {
    if (!o.region) return std::nullopt;
    WabbitRegion w;
    w.lo = o.region->lo;
    w.hi = o.region->hi;
    return w;
}
}  // namespace

std::int64_t loadFieldWorkBytes(const std::string& path, const LoadOptions& o) {
    switch (inputKind(path)) {
        case InputKind::Wavelet: {
            const WaveletFileSizes s = waveletFileSizes(path);
            return s.fieldBytes() + (o.eps > 0 ? rethresholdBytes(s.details) : 0);
        }
        case InputKind::Wabbit: {
            const std::optional<WabbitRegion> region = wabbitRegion(o);
            const WabbitShape s = wabbitShape(path, region ? &*region : nullptr);
            // The blocks' values, the chunk being read (32 MB), the field (32
            // bytes a block node at its peak, see wabbitFieldWorkBytes) and the
            // tree (8 bytes a leaf, about one per node).
            const std::int64_t nodes = s.blocks * s.storedPerBlock;
            const std::int64_t chunk = std::min<std::int64_t>(s.valueBytes(), std::int64_t(32) << 20);
            return s.valueBytes() + chunk + nodes * 32 + (o.eps > 0 ? rethresholdBytes(nodes) : nodes * 8);
        }
        case InputKind::Volume: return 0;  // known once the header is read: see loadField
    }
    return 0;
}

namespace {
LoadedField loadAllLevels(const std::string& path, const LoadOptions& o) {
    LoadedField out;
    out.kind = inputKind(path);
    out.figures["input_kind"] = inputKindName(out.kind);
    if (o.maxMemory > 0 && out.kind != InputKind::Volume) {
        MemoryPlan plan;
        plan.add("load", loadFieldWorkBytes(path, o));
        out.predictedLoadBytes = plan.peak() - plan.held();
        plan.require(o.maxMemory, path, "loading the field", out.kind == InputKind::Wabbit ? "allow more memory (the blocks must be read)"
                                                                                          : "allow more memory");
    }
    if (out.kind == InputKind::Volume) {
        EncodeOptions eo = o.encode;
        if (o.eps > 0) eo.eps = o.eps;
        eo.progress = o.progress;
        // Layouts that give z-planes one after another are encoded out of core
        // (wavelet/stream_encode.h: the same field bit for bit, ~2 bytes a point).
        if (std::unique_ptr<PlaneSource> planes = openVolumePlanes(path, o.read)) {
            const GridHierarchy g(planes->header().dims, eo.periodic, eo.order, eo.maxLevels);
            out.predictedLoadBytes = encodeStreamWorkBytes(g) + planes->workBytes();
            if (o.maxMemory > 0) {
                MemoryPlan plan;
                plan.add("encode", out.predictedLoadBytes);
                plan.require(o.maxMemory, path, "encoding", "raise --levels' cap, or encode on a larger machine and convert the *.wlt.h5");
            }
            stage(o.log, true);
            out.field = encodeStream(*planes, eo);
            stage(o.log, false, "encode");
            out.figures["encode_path"] = "stream";
            return out;
        }
        stage(o.log, true);
        const Volume vol = readVolume(path, o.read);
        stage(o.log, false, "read");
        const GridHierarchy g(vol.dims, eo.periodic, eo.order, eo.maxLevels);
        out.predictedLoadBytes = volumeEncodeBytes(g);
        if (o.maxMemory > 0) {
            MemoryPlan plan;
            plan.add("encode", volumeEncodeBytes(g));
            plan.require(o.maxMemory, path, "encoding", "raise --levels' cap, or encode on a larger machine and convert the *.wlt.h5");
        }
        stage(o.log, true);
        out.field = encode(vol, eo);
        stage(o.log, false, "encode");
        return out;
    }
    if (out.kind == InputKind::Wavelet) {
        stage(o.log, true);
        // A version-3 file read at a larger eps: only the prefix that eps needs.
        WaveletReadOptions ro;
        ro.eps = o.eps;
        out.field = readWaveletFile(path, ro);
        stage(o.log, false, "read");
        if (o.eps > 0 && o.eps < out.field.eps)
            std::cerr << "wavamr: warning: --eps " << o.eps << " is below the file's own eps " << out.field.eps
                      << ": details dropped by the encoder cannot come back; using " << out.field.eps << "\n";
        if (o.eps > out.field.eps) {
            stage(o.log, true);
            out.field = rethreshold(out.field, o.eps);
            stage(o.log, false, "rethreshold");
        }
        return out;
    }
    // WABBIT: blocks -> field block by block; their cells are the leaves unless
    // a larger eps re-adapts the grid.
    stage(o.log, true);
    const std::optional<WabbitRegion> region = wabbitRegion(o);
    auto w = std::make_unique<WabbitData>(readWabbit({path}, region ? &*region : nullptr));
    if (const std::string warn = sharedNodeWarning(*w); !warn.empty()) std::cerr << "wavamr: warning: " << warn << "\n";
    stage(o.log, false, "read");
    stage(o.log, true);
    out.field = wabbitField(*w);
    stage(o.log, false, "encode");
    out.figures["solver"] = solverFigures(*w);
    if (region) {
        out.figures["solver"]["blocks_read"] = w->blocks.size();
        out.figures["solver"]["file_blocks"] = w->fileBlocks;
    }
    const bool truncated = o.maxLevel >= 0 && o.maxLevel < out.field.grid.maxLevel();
    if (o.eps > 0 || truncated) {
        // The grid re-adapts: the tree is completed from the field (loadField
        // truncates it), the blocks' values are not the node values.
        w.reset();
        if (o.eps > 0) {
            stage(o.log, true);
            out.field = rethreshold(out.field, o.eps);
            stage(o.log, false, "rethreshold");
        }
        return out;
    }
    stage(o.log, true);
    out.tree = wabbitTree(*w, out.field.grid);
    stage(o.log, false, "tree");
    if (o.keepBlocks) out.blocks = std::move(w);
    return out;
}

}  // namespace

LoadedField loadField(const std::string& path, const LoadOptions& o) {
    LoadedField out = loadAllLevels(path, o);
    if (o.maxLevel >= 0 && o.maxLevel < out.field.grid.maxLevel()) {
        out.field = truncateLevels(out.field, o.maxLevel);
        out.tree = AmrTree();
        out.blocks.reset();
    }
    if (o.maxLevel >= 0) out.figures["max_level"] = std::min(o.maxLevel, out.field.grid.maxLevel());
    if (o.region) {
        fineRegion(*o.region, out.field);  // refuses a region outside the domain
        out.region = o.region;
        out.figures["region"] = regionText(*o.region);
    }
    return out;
}

}  // namespace wavamr
