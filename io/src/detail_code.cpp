// Coding of the kept details (wavelet file version 2); see detail_code.h.
#include "detail_code.h"

#include <zstd.h>

#include <cmath>
#include <algorithm>
#include <cstring>
#include <limits>

#include "wavamr/error.h"

namespace wavamr::code {

const char* valueCodingName(ValueCoding c) {
    switch (c) {
        case ValueCoding::Quantised: return "quantised";
        case ValueCoding::Float32: return "float32";
        case ValueCoding::Float64: return "float64";
    }
    return "?";
}

ValueCoding parseValueCoding(const std::string& file, const std::string& name) {
    if (name == "quantised") return ValueCoding::Quantised;
    if (name == "float32") return ValueCoding::Float32;
    if (name == "float64") return ValueCoding::Float64;
    throw InputError(fileMessage(file, "unknown value coding '" + name + "' (expected quantised, float32 or float64)"));
}

Lattice lattice(const GridHierarchy& g, int j, int f) {
    Lattice l{};
    for (int a = 0; a < 3; ++a) {
        l.stride[a] = g.stride(a, j);
        const std::int64_t c = g.count(a, j);
        if (!g.refines(a, j)) {
            l.mode[a] = 0;
            l.n[a] = c;
        } else if (f & (1 << a)) {
            l.mode[a] = 2;
            l.n[a] = c / 2;
        } else {
            l.mode[a] = 1;
            l.n[a] = (c + 1) / 2;
        }
    }
    return l;
}

namespace {
void putVarint(std::vector<std::uint8_t>& out, std::uint64_t v) {
    while (v >= 0x80) {
        out.push_back(std::uint8_t(v | 0x80));
        v >>= 7;
    }
    out.push_back(std::uint8_t(v));
}

/// Reads one LEB128 varint at @p pos; false if the stream ends inside it or it
/// overflows 64 bits.
bool getVarint(const std::vector<std::uint8_t>& in, std::size_t& pos, std::uint64_t& v) {
    v = 0;
    for (int shift = 0; shift < 64; shift += 7) {
        if (pos >= in.size()) return false;
        const std::uint8_t b = in[pos++];
        if (shift == 63 && (b & 0x7e)) return false;
        v |= std::uint64_t(b & 0x7f) << shift;
        if (!(b & 0x80)) return true;
    }
    return false;
}

std::uint64_t zigzag(std::int64_t k) { return (std::uint64_t(k) << 1) ^ std::uint64_t(k >> 63); }
std::int64_t unzigzag(std::uint64_t z) { return std::int64_t(z >> 1) ^ -std::int64_t(z & 1); }
}  // namespace

std::vector<std::uint8_t> encodeIndices(const WaveletField& f) {
    const GridHierarchy& g = f.grid;
    std::vector<std::uint8_t> out;
    out.reserve(f.index.size() + 16);
    const int J = g.maxLevel();
    for (int j = 1; j <= J; ++j)
        for (int fam = 1; fam < 8; ++fam) {
            const std::int64_t b = f.groupOffset[std::size_t(j * 8 + fam)], e = f.groupOffset[std::size_t(j * 8 + fam + 1)];
            putVarint(out, std::uint64_t(e - b));  // the group's count (the reader checks it against its lattice)
            if (b == e) continue;
            const Lattice l = lattice(g, j, fam);
            std::int64_t prev = -1;
            for (std::int64_t t = b; t < e; ++t) {
                int xyz[3];
                g.unlinear(std::int64_t(f.index[std::size_t(t)]), xyz[0], xyz[1], xyz[2]);
                std::int64_t c[3];
                for (int a = 0; a < 3; ++a) {
                    const std::int64_t li = xyz[a] / l.stride[a];
                    c[a] = l.mode[a] == 0 ? li : li >> 1;
                }
                const std::int64_t pos = c[0] + l.n[0] * (c[1] + l.n[1] * c[2]);
                putVarint(out, std::uint64_t(pos - prev - 1));
                prev = pos;
            }
        }
    return out;
}

void decodeIndices(const std::string& file, std::int64_t total, const std::vector<std::uint8_t>& bytes, WaveletField& f) {
    auto fail = [&](const std::string& what) { throw InputError(fileMessage(file, "corrupt detail index stream: " + what)); };
    const GridHierarchy& g = f.grid;
    const int J = g.maxLevel();
    if (std::uint64_t(total) > bytes.size()) fail("fewer bytes than kept points (each takes at least one)");
    f.index.clear();
    f.index.reserve(std::size_t(total));
    f.groupOffset.assign(std::size_t((J + 1) * 8 + 1), 0);
    std::size_t pos = 0;
    for (int j = 0; j <= J; ++j)
        for (int fam = 0; fam < 8; ++fam) {
            const std::size_t gi = std::size_t(j * 8 + fam);
            if (j > 0 && fam > 0) {
                const Lattice l = lattice(g, j, fam);
                const std::uint64_t size = std::uint64_t(l.size());
                const std::string group = "level " + std::to_string(j) + " family " + std::to_string(fam);
                std::uint64_t n;
                if (!getVarint(bytes, pos, n)) fail("the stream ends before the count of " + group);
                if (n > size) fail("the count of " + group + " is " + std::to_string(n) + ", its lattice holds " + std::to_string(size));
                if (n > std::uint64_t(total) - f.index.size())
                    fail("the group counts add up to more than detail_count " + std::to_string(total));
                std::uint64_t prev = ~std::uint64_t(0);  // -1
                for (std::uint64_t t = 0; t < n; ++t) {
                    std::uint64_t gap;
                    if (!getVarint(bytes, pos, gap)) fail("a gap runs past the end of the stream");
                    const std::uint64_t p = prev + 1 + gap;
                    if (gap >= size || p >= size) fail("a position past the lattice of " + group);
                    prev = p;
                    std::int64_t c[3];
                    c[0] = std::int64_t(p % std::uint64_t(l.n[0]));
                    const std::uint64_t rest = p / std::uint64_t(l.n[0]);
                    c[1] = std::int64_t(rest % std::uint64_t(l.n[1]));
                    c[2] = std::int64_t(rest / std::uint64_t(l.n[1]));
                    int xyz[3];
                    for (int a = 0; a < 3; ++a) {
                        const std::int64_t li = l.mode[a] == 0 ? c[a] : l.mode[a] == 1 ? 2 * c[a] : 2 * c[a] + 1;
                        xyz[a] = int(li * l.stride[a]);
                    }
                    f.index.push_back(std::uint64_t(g.linear(xyz[0], xyz[1], xyz[2])));
                }
            }
            f.groupOffset[gi + 1] = std::int64_t(f.index.size());
        }
    if (std::int64_t(f.index.size()) != total)
        fail("the group counts add up to " + std::to_string(f.index.size()) + ", detail_count says " + std::to_string(total));
    if (pos != bytes.size()) fail(std::to_string(bytes.size() - pos) + " bytes left after the last kept point");
}

std::vector<std::int64_t> quantise(const std::vector<double>& values, double q) {
    std::vector<std::int64_t> k(values.size());
    for (std::size_t t = 0; t < values.size(); ++t) k[t] = std::llround(values[t] / q);
    return k;
}

std::vector<std::uint8_t> encodeValues(const std::vector<double>& values, std::size_t head, ValueCoding c, double q) {
    std::vector<std::uint8_t> out;
    const std::size_t n = values.size();
    if (c == ValueCoding::Quantised) {
        out.reserve(n + 16);
        const double qc = coarseStep(q);
        for (std::size_t t = 0; t < n; ++t) putVarint(out, zigzag(std::llround(values[t] / (t < head ? qc : q))));
        return out;
    }
    // Floats, byte planes apart (byte b of every value, then b+1: the exponent
    // bytes of neighbouring values compress together).
    const std::size_t w = c == ValueCoding::Float32 ? 4 : 8;
    out.resize(n * w);
    for (std::size_t t = 0; t < n; ++t) {
        std::uint8_t b[8];
        if (w == 4) {
            const float v = float(values[t]);
            std::memcpy(b, &v, 4);
        } else {
            std::memcpy(b, &values[t], 8);
        }
        for (std::size_t k = 0; k < w; ++k) out[k * n + t] = b[k];
    }
    return out;
}

std::vector<double> decodeValues(const std::string& file, const std::vector<std::uint8_t>& bytes, std::int64_t count, std::size_t head,
                                 ValueCoding c, double q) {
    auto fail = [&](const std::string& what) { throw InputError(fileMessage(file, "corrupt detail value stream: " + what)); };
    const std::size_t n = std::size_t(count);
    std::vector<double> v;
    if (c == ValueCoding::Quantised) {
        if (n > bytes.size()) fail("fewer bytes than values (each takes at least one)");
        v.reserve(n);
        std::size_t pos = 0;
        const double qc = coarseStep(q);
        for (std::size_t t = 0; t < n; ++t) {
            std::uint64_t z;
            if (!getVarint(bytes, pos, z)) fail("a value runs past the end of the stream");
            v.push_back(double(unzigzag(z)) * (t < head ? qc : q));
        }
        if (pos != bytes.size()) fail(std::to_string(bytes.size() - pos) + " bytes left after the last value");
        return v;
    }
    const std::size_t w = c == ValueCoding::Float32 ? 4 : 8;
    if (bytes.size() / w != n || bytes.size() % w != 0)
        fail(std::to_string(bytes.size()) + " bytes for " + std::to_string(n) + " " + valueCodingName(c) + " values");
    v.resize(n);
    for (std::size_t t = 0; t < n; ++t) {
        std::uint8_t b[8];
        for (std::size_t k = 0; k < w; ++k) b[k] = bytes[k * n + t];
        if (w == 4) {
            float x;
            std::memcpy(&x, b, 4);
            v[t] = double(x);
        } else {
            std::memcpy(&v[t], b, 8);
        }
    }
    return v;
}

std::vector<std::uint8_t> compress(const std::vector<std::uint8_t>& bytes, int level) {
    struct Ctx {
        ZSTD_CCtx* p = ZSTD_createCCtx();
        ~Ctx() { ZSTD_freeCCtx(p); }
    } ctx;
    if (!ctx.p) throw RuntimeError("zstd: cannot create a compression context");
    // The content size in the header (the reader checks it against the counts)
    // and a checksum of the content (a flipped byte is an error, not a field).
    ZSTD_CCtx_setParameter(ctx.p, ZSTD_c_compressionLevel, level);
    ZSTD_CCtx_setParameter(ctx.p, ZSTD_c_checksumFlag, 1);
    ZSTD_CCtx_setParameter(ctx.p, ZSTD_c_contentSizeFlag, 1);
    std::vector<std::uint8_t> out(ZSTD_compressBound(bytes.size()));
    const std::size_t r = ZSTD_compress2(ctx.p, out.data(), out.size(), bytes.data(), bytes.size());
    if (ZSTD_isError(r)) throw RuntimeError(std::string("zstd compression failed: ") + ZSTD_getErrorName(r));
    out.resize(r);
    return out;
}

std::vector<std::uint8_t> decompress(const std::string& file, const std::string& what, const std::vector<std::uint8_t>& frame,
                                     std::int64_t expected) {
    auto fail = [&](const std::string& why) { throw InputError(fileMessage(file, "corrupt " + what + ": " + why)); };
    const unsigned long long declared = ZSTD_getFrameContentSize(frame.data(), frame.size());
    if (declared == ZSTD_CONTENTSIZE_ERROR) fail("not a zstd frame");
    if (declared != ZSTD_CONTENTSIZE_UNKNOWN && declared != (unsigned long long)(expected))
        fail("the frame holds " + std::to_string(declared) + " bytes, the file's counts say " + std::to_string(expected));
    struct Ctx {
        ZSTD_DCtx* p = ZSTD_createDCtx();
        ~Ctx() { ZSTD_freeDCtx(p); }
    } ctx;
    if (!ctx.p) throw RuntimeError("zstd: cannot create a decompression context");
    std::vector<std::uint8_t> out;
    // Grow with the data: at most 16 MiB ahead of what has arrived.
    const std::size_t step = std::size_t(1) << 24;
    out.resize(std::min<std::size_t>(std::size_t(expected), step) + 1);
    ZSTD_inBuffer in{frame.data(), frame.size(), 0};
    std::size_t filled = 0;
    std::size_t r = 1;
    while (true) {
        ZSTD_outBuffer o{out.data() + filled, out.size() - filled, 0};
        r = ZSTD_decompressStream(ctx.p, &o, &in);
        if (ZSTD_isError(r)) fail(std::string("zstd: ") + ZSTD_getErrorName(r));
        filled += o.pos;
        if (filled > std::size_t(expected)) fail("the frame holds more than the " + std::to_string(expected) + " bytes the counts say");
        if (r == 0) break;  // frame complete
        if (in.pos == in.size && o.pos < o.size) fail("truncated zstd frame");
        if (filled == out.size()) out.resize(std::min<std::size_t>(std::size_t(expected), out.size() + step) + 1);
    }
    if (in.pos != in.size) fail(std::to_string(in.size - in.pos) + " bytes after the zstd frame");
    if (filled != std::size_t(expected))
        fail("the frame holds " + std::to_string(filled) + " bytes, the file's counts say " + std::to_string(expected));
    out.resize(filled);
    return out;
}


int magnitudeClass(double a, double unit, int shift) {
    if (!(a > unit)) return kClosureClass;
    int c = std::max(0, std::min(kMaxClass, std::ilogb(a / unit) / shift));
    // ilogb of a rounded quotient can be one off at a power of two: settle on
    // the definition (the comparison the reader's bound is stated with).
    while (c > 0 && !(a > std::ldexp(unit, shift * c))) --c;
    while (c < kMaxClass && a > std::ldexp(unit, shift * (c + 1))) ++c;
    return c;
}

std::int64_t classFloor(int c, double unit, double q, int shift) {
    if (c < 0) return 0;
    const double r = std::ldexp(unit, shift * c) / q;
    if (!(r < 4503599627370496.0)) return 0;  // beyond 2^52: no floor (the coding then stores |k| as it is)
    return std::max<std::int64_t>(0, std::llround(r) - 1);
}

std::vector<std::uint8_t> encodeClassValues(const std::vector<std::int64_t>& k, std::int64_t floor) {
    std::vector<std::uint8_t> out;
    out.reserve(k.size() + 16);
    for (const std::int64_t v : k) {
        const std::uint64_t m = std::uint64_t(v < 0 ? -v : v) - std::uint64_t(floor);
        putVarint(out, (m << 1) | (v < 0 ? 1u : 0u));
    }
    return out;
}

std::vector<double> decodeClassValues(const std::string& file, const std::vector<std::uint8_t>& bytes, std::int64_t count,
                                      std::int64_t floor, double q) {
    auto fail = [&](const std::string& what) { throw InputError(fileMessage(file, "corrupt detail value stream: " + what)); };
    const std::size_t n = std::size_t(count);
    if (n > bytes.size()) fail("fewer bytes than values (each takes at least one)");
    std::vector<double> v;
    v.reserve(n);
    std::size_t pos = 0;
    for (std::size_t t = 0; t < n; ++t) {
        std::uint64_t z;
        if (!getVarint(bytes, pos, z)) fail("a value runs past the end of the stream");
        const std::uint64_t m = z >> 1;
        if (m >= (std::uint64_t(1) << 52) - std::uint64_t(floor)) fail("a quantised value past 2^52 steps");
        const double a = double(m + std::uint64_t(floor)) * q;
        v.push_back(z & 1 ? -a : a);
    }
    if (pos != bytes.size()) fail(std::to_string(bytes.size() - pos) + " bytes left after the last value");
    return v;
}

std::vector<std::vector<std::uint8_t>> compressInParts(const std::vector<std::vector<std::uint8_t>>& inputs, int level) {
    struct Ctx {
        ZSTD_CCtx* p = ZSTD_createCCtx();
        ~Ctx() { ZSTD_freeCCtx(p); }
    } ctx;
    if (!ctx.p) throw RuntimeError("zstd: cannot create a compression context");
    std::size_t total = 0;
    for (const auto& in : inputs) total += in.size();
    ZSTD_CCtx_setParameter(ctx.p, ZSTD_c_compressionLevel, level);
    ZSTD_CCtx_setParameter(ctx.p, ZSTD_c_checksumFlag, 1);
    ZSTD_CCtx_setParameter(ctx.p, ZSTD_c_contentSizeFlag, 1);
    ZSTD_CCtx_setPledgedSrcSize(ctx.p, total);
    std::vector<std::vector<std::uint8_t>> parts(inputs.size());
    std::vector<std::uint8_t> buf(ZSTD_CStreamOutSize());
    for (std::size_t p = 0; p < inputs.size(); ++p) {
        const ZSTD_EndDirective mode = p + 1 == inputs.size() ? ZSTD_e_end : ZSTD_e_flush;
        ZSTD_inBuffer in{inputs[p].data(), inputs[p].size(), 0};
        while (true) {
            ZSTD_outBuffer o{buf.data(), buf.size(), 0};
            const std::size_t r = ZSTD_compressStream2(ctx.p, &o, &in, mode);
            if (ZSTD_isError(r)) throw RuntimeError(std::string("zstd compression failed: ") + ZSTD_getErrorName(r));
            parts[p].insert(parts[p].end(), buf.data(), buf.data() + o.pos);
            if (r == 0 && in.pos == in.size) break;  // this part flushed (or the frame ended)
        }
    }
    return parts;
}

PartDecoder::PartDecoder(std::string file, std::string what, std::int64_t total)
    : file_(std::move(file)), what_(std::move(what)), total_(total) {
    ctx_ = ZSTD_createDCtx();
    if (!ctx_) throw RuntimeError("zstd: cannot create a decompression context");
}

PartDecoder::~PartDecoder() { ZSTD_freeDCtx(static_cast<ZSTD_DCtx*>(ctx_)); }

std::vector<std::uint8_t> PartDecoder::next(const std::uint8_t* part, std::size_t size, std::int64_t expected, bool last) {
    auto fail = [&](const std::string& why) { throw InputError(fileMessage(file_, "corrupt " + what_ + ": " + why)); };
    if (ended_) fail("data after the end of the zstd frame");
    auto* ctx = static_cast<ZSTD_DCtx*>(ctx_);
    if (first_ && size > 0) {  // the frame's header comes with its first bytes (an empty first part has none)
        first_ = false;
        const unsigned long long declared = ZSTD_getFrameContentSize(part, size);
        if (declared == ZSTD_CONTENTSIZE_ERROR) fail("not a zstd frame");
        if (declared != ZSTD_CONTENTSIZE_UNKNOWN && declared != (unsigned long long)(total_))
            fail("the frame holds " + std::to_string(declared) + " bytes, the segment table says " + std::to_string(total_));
    }
    std::vector<std::uint8_t> out;
    // Grow with the data (at most 16 MiB ahead of what has arrived), one byte
    // spare to see a part that holds more than it should.
    const std::size_t step = std::size_t(1) << 24;
    out.resize(std::min<std::size_t>(std::size_t(expected), step) + 1);
    ZSTD_inBuffer in{part, size, 0};
    std::size_t filled = 0;
    while (true) {
        ZSTD_outBuffer o{out.data() + filled, out.size() - filled, 0};
        const std::size_t r = ZSTD_decompressStream(ctx, &o, &in);
        if (ZSTD_isError(r)) fail(std::string("zstd: ") + ZSTD_getErrorName(r));
        filled += o.pos;
        if (filled > std::size_t(expected)) fail("a part holds more than the " + std::to_string(expected) + " bytes the file says");
        if (r == 0) {
            ended_ = true;
            break;
        }
        if (in.pos == in.size && o.pos < o.size) break;  // this part is used up and its output flushed
        if (filled == out.size()) out.resize(std::min<std::size_t>(std::size_t(expected), out.size() + step) + 1);
    }
    if (in.pos != in.size) fail(std::to_string(in.size - in.pos) + " bytes after the end of the zstd frame");
    if (last && !ended_) fail("truncated zstd frame");
    if (!last && ended_) fail("the zstd frame ends before its last part");
    if (filled != std::size_t(expected))
        fail("a part holds " + std::to_string(filled) + " bytes, the file says " + std::to_string(expected));
    out.resize(filled);
    return out;
}

}  // namespace wavamr::code
