#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "input_checks.h"
#include "readers.h"
#include "wavamr/error.h"
#include "wavamr/atomic_file.h"
#include "wavamr/io/volume.h"

namespace wavamr {
namespace detail {

int dtypeSize(const std::string& t) {
    if (t == "uint8" || t == "int8") return 1;
    if (t == "uint16" || t == "int16") return 2;
    if (t == "uint32" || t == "int32" || t == "float32") return 4;
    if (t == "uint64" || t == "int64" || t == "float64") return 8;
    return 0;
}

namespace {
template <class T>
void convertTyped(const unsigned char* bytes, std::size_t count, bool swap, double* out) {
    for (std::size_t i = 0; i < count; ++i) {
        unsigned char b[sizeof(T)];
        std::memcpy(b, bytes + i * sizeof(T), sizeof(T));
        if (swap)
            for (std::size_t k = 0; k < sizeof(T) / 2; ++k) std::swap(b[k], b[sizeof(T) - 1 - k]);
        T v;
        std::memcpy(&v, b, sizeof(T));
        out[i] = double(v);
    }
}
}  // namespace

void convertSamples(const std::string& file, const unsigned char* bytes, std::size_t count, const std::string& t,
                    bool bigEndian, double* out) {
    const bool swap = bigEndian;  // this machine is little-endian (x86_64)
    if (t == "uint8") convertTyped<std::uint8_t>(bytes, count, false, out);
    else if (t == "int8") convertTyped<std::int8_t>(bytes, count, false, out);
    else if (t == "uint16") convertTyped<std::uint16_t>(bytes, count, swap, out);
    else if (t == "int16") convertTyped<std::int16_t>(bytes, count, swap, out);
    else if (t == "uint32") convertTyped<std::uint32_t>(bytes, count, swap, out);
    else if (t == "int32") convertTyped<std::int32_t>(bytes, count, swap, out);
    else if (t == "uint64") convertTyped<std::uint64_t>(bytes, count, swap, out);
    else if (t == "int64") convertTyped<std::int64_t>(bytes, count, swap, out);
    else if (t == "float32") convertTyped<float>(bytes, count, swap, out);
    else if (t == "float64") convertTyped<double>(bytes, count, swap, out);
    else throw InputError(fileMessage(file, "unsupported sample type '" + t + "'"));
}

void checkFinite(const std::string& file, const Volume& v) {
    for (std::size_t i = 0; i < v.values.size(); ++i)
        if (!std::isfinite(v.values[i]))
            throw InputError(fileMessage(file, std::string(std::isnan(v.values[i]) ? "NaN" : "infinite") +
                                                   " value at sample " + std::to_string(i)));
}

namespace {

/// The header dict of a .npy, parsed strictly: a Python literal
/// {'descr': '<f4', 'fortran_order': False, 'shape': (nz, ny, nx), } with
/// exactly these three keys, padded with spaces and ended by a newline.
struct NpyDict {
    std::string descr, fortran;
    std::vector<std::int64_t> shape;
};

class NpyDictParser {
public:
    NpyDictParser(const std::string& path, const std::string& text) : path_(path), t_(text) {}
    NpyDict parse() {
        NpyDict d;
        bool haveDescr = false, haveFortran = false, haveShape = false;
        expect('{');
        while (true) {
            skip();
            if (peek() == '}') break;
            const std::string key = quoted();
            expect(':');
            skip();
            if (key == "descr" && !haveDescr) d.descr = quoted(), haveDescr = true;
            else if (key == "fortran_order" && !haveFortran) d.fortran = word(), haveFortran = true;
            else if (key == "shape" && !haveShape) d.shape = tuple(), haveShape = true;
            else fail("unexpected or repeated key '" + key + "'");
            skip();
            if (peek() == ',') ++at_;
            else if (peek() != '}') fail("expected ',' or '}' after the value of '" + key + "'");
        }
        ++at_;
        while (at_ < t_.size() && (t_[at_] == ' ' || t_[at_] == '\n')) ++at_;
        if (at_ != t_.size()) fail("bytes after the closing '}'");
        if (!haveDescr || !haveFortran || !haveShape) fail("it needs 'descr', 'fortran_order' and 'shape'");
        if (d.fortran != "True" && d.fortran != "False") fail("'fortran_order' is neither True nor False");
        return d;
    }

private:
    [[noreturn]] void fail(const std::string& what) const {
        throw InputError(fileMessage(path_, "bad .npy header: " + what));
    }
    char peek() const { return at_ < t_.size() ? t_[at_] : '\0'; }
    void skip() {
        while (at_ < t_.size() && t_[at_] == ' ') ++at_;
    }
    void expect(char c) {
        skip();
        if (peek() != c) fail(std::string("expected '") + c + "'");
        ++at_;
    }
    std::string quoted() {
        skip();
        const char q = peek();
        if (q != '\'' && q != '"') fail("expected a quoted string");
        const auto close = t_.find(q, at_ + 1);
        if (close == std::string::npos) fail("unterminated string");
        std::string s = t_.substr(at_ + 1, close - at_ - 1);
        at_ = close + 1;
        return s;
    }
    std::string word() {
        const std::size_t s = at_;
        while (at_ < t_.size() && std::isalpha(static_cast<unsigned char>(t_[at_]))) ++at_;
        return t_.substr(s, at_ - s);
    }
    std::vector<std::int64_t> tuple() {
        expect('(');
        std::vector<std::int64_t> out;
        while (true) {
            skip();
            if (peek() == ')') break;
            const std::size_t s = at_;
            while (at_ < t_.size() && std::isdigit(static_cast<unsigned char>(t_[at_]))) ++at_;
            // numpy writes plain decimal integers; 'L' was Python 2's long suffix.
            std::int64_t n = 0;
            if (!parseInt64(t_.substr(s, at_ - s), n)) fail("a shape entry is not a non-negative integer below 2^63");
            if (peek() == 'L') ++at_;
            out.push_back(n);
            skip();
            if (peek() == ',') ++at_;
            else if (peek() != ')') fail("expected ',' or ')' in the shape");
            if (out.size() > 32) fail("more than 32 axes");
        }
        ++at_;
        return out;
    }
    const std::string& path_;
    const std::string& t_;
    std::size_t at_ = 0;
};

}  // namespace

NpyLayout readNpyHeader(const std::string& path) {
    const std::uint64_t fileSize = requireRegularFile(path);
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(fileMessage(path, "cannot open the file"));
    char magic[8];
    if (!in.read(magic, 8) || std::memcmp(magic, "\x93NUMPY", 6) != 0)
        throw InputError(fileMessage(path, "not a .npy file (bad magic)"));
    const int major = (unsigned char)magic[6];
    std::uint32_t hlen = 0;
    std::uint64_t prefix = 10;
    if (major == 1) {
        unsigned char b[2];
        if (!in.read(reinterpret_cast<char*>(b), 2)) throw InputError(fileMessage(path, "truncated .npy header"));
        hlen = b[0] | (b[1] << 8);
    } else if (major == 2 || major == 3) {
        unsigned char b[4];
        if (!in.read(reinterpret_cast<char*>(b), 4)) throw InputError(fileMessage(path, "truncated .npy header"));
        hlen = b[0] | (b[1] << 8) | (b[2] << 16) | (std::uint32_t(b[3]) << 24);
        prefix = 12;
    } else {
        throw InputError(fileMessage(path, "unsupported .npy version " + std::to_string(major)));
    }
    if (hlen > (1u << 20)) throw InputError(fileMessage(path, "bad .npy header: " + std::to_string(hlen) + " bytes long (at most 1 MiB)"));
    if (prefix + hlen > fileSize)
        throw InputError(fileMessage(path, "truncated .npy header: it declares " + std::to_string(hlen) + " bytes, the file has " +
                                               std::to_string(fileSize - std::min(fileSize, prefix)) + " after the magic"));
    std::string header(hlen, '\0');
    if (!in.read(header.data(), hlen)) throw InputError(fileMessage(path, "truncated .npy header"));
    if (header.find('\0') != std::string::npos) throw InputError(fileMessage(path, "bad .npy header: it holds a NUL byte"));
    const NpyDict dict = NpyDictParser(path, header).parse();
    const std::string& descr = dict.descr;
    // descr like '<f4', '|u1', '>i2', '=f8' (native: little-endian here)
    if (descr.size() != 3) throw InputError(fileMessage(path, "unsupported .npy dtype '" + descr + "'"));
    const char endian = descr[0], kind = descr[1], widthChar = descr[2];
    const int width = widthChar - '0';
    std::string dtype;
    if (kind == 'f' && (width == 4 || width == 8)) dtype = width == 4 ? "float32" : "float64";
    else if (kind == 'u' && (width == 1 || width == 2 || width == 4 || width == 8)) dtype = "uint" + std::to_string(8 * width);
    else if (kind == 'i' && (width == 1 || width == 2 || width == 4 || width == 8)) dtype = "int" + std::to_string(8 * width);
    else throw InputError(fileMessage(path, "unsupported .npy dtype '" + descr + "' (integers and float32/float64 only)"));
    if (!(endian == '<' || endian == '>' || endian == '=' || (endian == '|' && width == 1)))
        throw InputError(fileMessage(path, "unsupported .npy dtype '" + descr + "' (byte order '" + std::string(1, endian) +
                                               "' for a " + std::to_string(width) + "-byte type)"));
    const std::vector<std::int64_t>& shape = dict.shape;
    if (shape.empty() || shape.size() > 3)
        throw InputError(fileMessage(path, "a volume needs 1 to 3 axes, the .npy has " + std::to_string(shape.size())));
    std::array<std::int64_t, 3> dims{1, 1, 1};
    // C order (nz, ny, nx): the last axis is x.
    for (std::size_t a = 0; a < shape.size(); ++a) {
        dims[a] = shape[shape.size() - 1 - a];
        if (dims[a] <= 0) throw InputError(fileMessage(path, "zero-size axis in .npy shape"));
    }
    NpyLayout l;
    l.fortran = dict.fortran == "True";
    l.rank = int(shape.size());
    l.bigEndian = endian == '>';
    l.width = width;
    l.dataOffset = prefix + hlen;
    checkGeometry(path, dims, l.header.origin, l.header.spacing);
    const std::uint64_t count = std::uint64_t(dims[0]) * std::uint64_t(dims[1]) * std::uint64_t(dims[2]);
    const std::uint64_t need = checkedMul(path, count, std::uint64_t(width), "the data size");
    const std::uint64_t have = fileSize - l.dataOffset;
    if (have != need)
        throw InputError(fileMessage(path, (have < need ? "truncated: the shape and dtype need " : "size mismatch: the shape and dtype need ") +
                                               std::to_string(need) + " bytes of samples, the file has " + std::to_string(have)));
    for (int a = 0; a < 3; ++a) l.header.dims[std::size_t(a)] = int(dims[std::size_t(a)]);
    l.header.dtype = dtype;
    return l;
}

Volume readNpy(const std::string& path) {
    const NpyLayout l = readNpyHeader(path);
    std::ifstream in(path, std::ios::binary);
    if (!in || !in.seekg(std::streamoff(l.dataOffset))) throw InputError(fileMessage(path, "cannot open the file"));
    Volume v = l.header;
    const bool isFortran = l.fortran;
    const int width = l.width;
    const std::string dtype = v.dtype;
    const char endian = l.bigEndian ? '>' : '<';
    const std::size_t rank = std::size_t(l.rank);
    const std::size_t count = std::size_t(v.count());
    std::vector<unsigned char> bytes(count * std::size_t(width));
    if (!in.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(bytes.size())))
        throw InputError(fileMessage(path, "truncated: expected " + std::to_string(bytes.size()) + " bytes of samples"));
    v.values.resize(count);
    convertSamples(path, bytes.data(), count, dtype, endian == '>', v.values.data());
    if (isFortran && rank > 1) {
        // Fortran order of (nz, ny, nx): the first axis (z) varies fastest.
        std::vector<double> c(count);
        const std::int64_t nx = v.dims[0], ny = v.dims[1], nz = v.dims[2];
        for (std::int64_t k = 0; k < nz; ++k)
            for (std::int64_t j = 0; j < ny; ++j)
                for (std::int64_t i = 0; i < nx; ++i) {
                    // shape (d0, d1, d2) = (nz, ny, nx) in 3-D; index (k, j, i) at k + d0*(j + d1*i)
                    std::int64_t f;
                    if (rank == 3) f = k + nz * (j + ny * i);
                    else f = j + ny * i;  // 2-D (ny, nx)
                    c[std::size_t(i + nx * (j + ny * k))] = v.values[std::size_t(f)];
                }
        v.values.swap(c);
    }
    checkFinite(path, v);
    return v;
}

}  // namespace detail

bool isVolumePath(const std::string& path) {
    const std::string e = extensionOf(path);
    if (e == ".npy" || e == ".raw" || e == ".vti" || e == ".nrrd" || e == ".nhdr") return true;
    return path.find(".h5:") != std::string::npos || path.find(".hdf5:") != std::string::npos;
}

Volume readVolume(const std::string& path, const ReadOptions& opt) {
    for (const char* sep : {".h5:", ".hdf5:"}) {
        const auto at = path.find(sep);
        if (at != std::string::npos) {
            const std::size_t cut = at + std::strlen(sep) - 1;
            Volume v = detail::readHdf5Dataset(path.substr(0, cut), path.substr(cut + 1));
            detail::checkGeometry(path, v.dims, v.origin, v.spacing);
            return v;
        }
    }
    const std::string e = extensionOf(path);
    Volume v;
    if (e == ".npy") v = detail::readNpy(path);
    else if (e == ".raw") v = detail::readRaw(path, opt);
    else if (e == ".vti") v = detail::readVti(path, opt);
    else if (e == ".nrrd" || e == ".nhdr") v = detail::readNrrd(path);
    else throw InputError(fileMessage(path, "unknown volume format '" + e + "' (expected .npy, .raw, .vti, .nrrd, .nhdr or FILE.h5:/dataset)"));
    // Every reader's geometry, whatever it came from: finite and representable.
    detail::checkGeometry(path, v.dims, v.origin, v.spacing);
    return v;
}

void writeNpy(const std::string& path, const std::vector<double>& values, std::array<int, 3> dims, bool float64) {
    // Axes from the highest non-unit one down to x: (nz, ny, nx), (ny, nx) or (nx,).
    int top = 0;
    for (int a = 0; a < 3; ++a)
        if (dims[a] > 1) top = a;
    std::vector<int> shape;
    for (int a = top; a >= 0; --a) shape.push_back(dims[a]);
    std::string dict = std::string("{'descr': '") + (float64 ? "<f8" : "<f4") + "', 'fortran_order': False, 'shape': (";
    for (std::size_t i = 0; i < shape.size(); ++i) dict += std::to_string(shape[i]) + (shape.size() == 1 || i + 1 < shape.size() ? ", " : "");
    if (shape.size() == 1) dict.pop_back();
    dict += "), }";
    const std::size_t total = 10 + dict.size() + 1;
    dict.append((64 - total % 64) % 64, ' ');
    dict += '\n';
    AtomicOutput out(path);
    {
        CheckedFile f(out.tempPath(), path);
        const unsigned short hl = (unsigned short)dict.size();
        const char head[10] = {'\x93', 'N', 'U', 'M', 'P', 'Y', '\x01', '\x00', char(hl & 0xff), char(hl >> 8)};
        f.write(head, sizeof head);
        f.write(dict);
        if (float64) {
            f.write(values.data(), values.size() * 8);
        } else {
            // In pieces: no second copy of the whole volume.
            std::vector<float> fl;
            for (std::size_t first = 0; first < values.size(); first += (std::size_t(1) << 18)) {
                const std::size_t end = std::min(values.size(), first + (std::size_t(1) << 18));
                fl.assign(values.begin() + std::ptrdiff_t(first), values.begin() + std::ptrdiff_t(end));
                f.write(fl.data(), fl.size() * 4);
            }
        }
        f.close();
    }
    out.commit();
}

}  // namespace wavamr
