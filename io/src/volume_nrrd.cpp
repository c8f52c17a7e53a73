// NRRD volumes (.nrrd attached, .nhdr detached), through a small strict reader
// of our own rather than vtkNrrdReader: that reader loops forever on a NUL
// byte in a header key, reads an empty "data file:" line as the header itself,
// takes "sizes: 2^40 1 1" as a few bytes of header, and reads an ascii
// encoding over binary data as zeros. Here every header line is parsed before
// anything is allocated, and the data's length is checked against what the
// header needs (raw, ascii and gzip encodings; docs/inputs.md).
#include <algorithm>
#include <cctype>
#include <climits>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <zlib.h>

#include "input_checks.h"
#include "readers.h"
#include "wavamr/error.h"
#include "wavamr/io/volume.h"

namespace wavamr::detail {

namespace {

constexpr std::size_t kMaxHeaderBytes = 1 << 20;

std::vector<std::string> words(const std::string& s) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    std::string w;
    while (ss >> w) out.push_back(w);
    return out;
}

std::string lower(std::string s) {
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

/// NRRD's type names (spec section "type") to our dtype names.
std::string dtypeOfNrrd(const std::string& t) {
    static const std::map<std::string, std::string> names = {
        {"signed char", "int8"}, {"int8", "int8"}, {"int8_t", "int8"},
        {"uchar", "uint8"}, {"unsigned char", "uint8"}, {"uint8", "uint8"}, {"uint8_t", "uint8"},
        {"short", "int16"}, {"short int", "int16"}, {"signed short", "int16"}, {"signed short int", "int16"},
        {"int16", "int16"}, {"int16_t", "int16"},
        {"ushort", "uint16"}, {"unsigned short", "uint16"}, {"unsigned short int", "uint16"}, {"uint16", "uint16"},
        {"uint16_t", "uint16"},
        {"int", "int32"}, {"signed int", "int32"}, {"int32", "int32"}, {"int32_t", "int32"},
        {"uint", "uint32"}, {"unsigned int", "uint32"}, {"uint32", "uint32"}, {"uint32_t", "uint32"},
        {"longlong", "int64"}, {"long long", "int64"}, {"long long int", "int64"}, {"signed long long", "int64"},
        {"signed long long int", "int64"}, {"int64", "int64"}, {"int64_t", "int64"},
        {"ulonglong", "uint64"}, {"unsigned long long", "uint64"}, {"unsigned long long int", "uint64"},
        {"uint64", "uint64"}, {"uint64_t", "uint64"},
        {"float", "float32"}, {"double", "float64"}};
    const auto it = names.find(t);
    return it == names.end() ? "" : it->second;
}

/// Fields that describe the data but do not change how it is read: accepted and ignored.
const std::set<std::string>& ignoredFields() {
    static const std::set<std::string> f = {"content", "min", "max", "old min", "old max", "oldmin", "oldmax", "units",
                                            "labels", "kinds", "centers", "centerings", "thicknesses", "axis mins",
                                            "axismins", "axis maxs", "axismaxs", "sample units", "sampleunits",
                                            "measurement frame", "space units", "number", "block size", "blocksize"};
    return f;
}

/// "quarter.%d 1 93 1" -> quarter.1 ... quarter.93: the files a "data file:"
/// pattern names (format min max step [subdim]), built by hand: the format is
/// never handed to printf. One %d, %Nd or %0Nd conversion is allowed.
template <class Fail>
std::vector<std::string> expandPattern(const std::vector<std::string>& w, const Fail& fail) {
    if (w.size() < 4 || w.size() > 5) fail("'data file' pattern needs 'format min max step [subdim]'");
    const std::string& f = w[0];
    const auto pc = f.find('%');
    std::size_t e = pc + 1;
    const bool zero = e < f.size() && f[e] == '0';
    std::size_t width = 0;
    while (e < f.size() && std::isdigit(static_cast<unsigned char>(f[e]))) width = std::min<std::size_t>(width * 10 + std::size_t(f[e++] - '0'), 64);
    if (e >= f.size() || f[e] != 'd' || f.find('%', e) != std::string::npos)
        fail("'data file' pattern '" + f.substr(0, 60) + "' needs exactly one %d conversion");
    std::int64_t lo = 0, hi = 0, step = 0;
    if (!parseInt64(w[1], lo) || !parseInt64(w[2], hi) || !parseInt64(w[3], step) || step == 0 || std::abs(lo) > (1 << 30) ||
        std::abs(hi) > (1 << 30) || std::abs(step) > (1 << 30))
        fail("'data file' pattern needs integer min, max and a non-zero step");
    if ((step > 0 && hi < lo) || (step < 0 && hi > lo)) fail("'data file' pattern: the step does not go from min to max");
    if ((hi - lo) / step + 1 > (1 << 16)) fail("'data file' pattern names more than 65536 files");
    std::vector<std::string> out;
    for (std::int64_t i = lo; step > 0 ? i <= hi : i >= hi; i += step) {
        std::string n = std::to_string(i < 0 ? -i : i);
        if (n.size() < width) n.insert(0, width - n.size() - (i < 0 ? 1 : 0), zero ? '0' : ' ');
        if (i < 0) n.insert(zero ? 0 : n.find_first_not_of(' '), 1, '-');
        out.push_back(f.substr(0, pc) + n + f.substr(e + 1));
    }
    return out;
}

struct Header {
    int dimension = 0;
    std::vector<std::int64_t> sizes;
    std::string dtype, encoding, endian, space;
    std::vector<std::string> dataFiles;             // as named (relative to the header's folder)
    std::vector<double> spacing;                    // per axis, from spacings or space directions
    std::vector<double> origin;                     // space origin
    std::int64_t lineSkip = 0, byteSkip = 0;
    bool haveDataFile = false;
    std::uint64_t headerBytes = 0;                  // attached: where the data starts
};

Header parseHeader(const std::string& path, std::uint64_t fileSize) {
    auto fail = [&](const std::string& what) -> void { throw InputError(fileMessage(path, what)); };
    std::ifstream in(path, std::ios::binary);
    if (!in) fail("cannot open the file (unreadable)");
    Header h;
    std::string line;
    std::set<std::string> seen;
    bool first = true, blank = false;
    std::uint64_t at = 0;
    while (std::getline(in, line)) {
        at += line.size() + (in.eof() ? 0 : 1);
        if (at > kMaxHeaderBytes) fail("the NRRD header is longer than 1 MiB (or has no blank line before the data)");
        if (line.find('\0') != std::string::npos) fail("the NRRD header holds a NUL byte");
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (first) {
            if (line.size() != 8 || line.compare(0, 7, "NRRD000") != 0 || line[7] < '1' || line[7] > '5')
                fail("not a NRRD file (no NRRD0001 to NRRD0005 magic line)");
            first = false;
            continue;
        }
        if (line.empty()) {
            blank = true;
            break;
        }
        if (line[0] == '#') continue;
        const auto kv = line.find(":=");
        const auto colon = line.find(": ");
        if (kv != std::string::npos && (colon == std::string::npos || kv < colon)) continue;  // key/value pair
        if (colon == std::string::npos || colon == 0) fail("bad NRRD header line '" + line.substr(0, 60) + "' (expected 'field: value')");
        const std::string field = lower(line.substr(0, colon));
        std::string value = line.substr(colon + 2);
        while (!value.empty() && value.back() == ' ') value.pop_back();
        if (!seen.insert(field).second) fail("the NRRD header field '" + field + "' appears twice");
        auto integer = [&](const std::string& w, const char* what) {
            std::int64_t n = 0;
            if (!parseInt64(w, n)) fail(std::string("'") + what + "' is not an integer: '" + w.substr(0, 40) + "'");
            return n;
        };
        auto real = [&](const std::string& w, const char* what) {
            double x = 0;
            if (!parseDouble(w, x)) fail(std::string("'") + what + "' is not a number: '" + w.substr(0, 40) + "'");
            return x;
        };
        if (field == "dimension") {
            const std::int64_t d = integer(value, "dimension");
            if (d < 1 || d > 3) fail("'dimension' is " + std::to_string(d) + " (a volume needs 1 to 3 scalar axes; 4-D or vector samples are not read)");
            h.dimension = int(d);
        } else if (field == "sizes") {
            for (const auto& w : words(value)) h.sizes.push_back(integer(w, "sizes"));
        } else if (field == "type") {
            h.dtype = dtypeOfNrrd(lower(value));
            if (h.dtype.empty()) fail("unsupported NRRD type '" + value.substr(0, 40) + "'");
        } else if (field == "encoding") {
            h.encoding = lower(value);
            if (h.encoding == "text" || h.encoding == "txt") h.encoding = "ascii";
            if (h.encoding == "gz") h.encoding = "gzip";
            if (h.encoding != "raw" && h.encoding != "ascii" && h.encoding != "gzip")
                fail("NRRD encoding '" + value.substr(0, 40) + "' is not read (raw, ascii or gzip)");
        } else if (field == "endian") {
            h.endian = lower(value);
            if (h.endian != "little" && h.endian != "big") fail("'endian' must be little or big, not '" + value.substr(0, 40) + "'");
        } else if (field == "spacings") {
            for (const auto& w : words(value)) {
                const double x = lower(w) == "nan" ? 0.0 : real(w, "spacings");
                h.spacing.push_back(x);
            }
        } else if (field == "space directions") {
            if (!h.spacing.empty()) fail("both 'spacings' and 'space directions'");
            for (const auto& w : words(value)) {
                if (w == "none") {
                    h.spacing.push_back(0.0);
                    continue;
                }
                if (w.size() < 2 || w.front() != '(' || w.back() != ')') fail("bad 'space directions' vector '" + w.substr(0, 40) + "'");
                std::string t = w.substr(1, w.size() - 2);
                std::replace(t.begin(), t.end(), ',', ' ');
                double sum = 0;
                for (const auto& x : words(t)) {
                    const double c = real(x, "space directions");
                    sum += c * c;
                }
                h.spacing.push_back(std::sqrt(sum));
            }
        } else if (field == "space origin") {
            if (value.size() < 2 || value.front() != '(' || value.back() != ')') fail("bad 'space origin' '" + value.substr(0, 40) + "'");
            std::string t = value.substr(1, value.size() - 2);
            std::replace(t.begin(), t.end(), ',', ' ');
            for (const auto& x : words(t)) h.origin.push_back(real(x, "space origin"));
        } else if (field == "space" || field == "space dimension") {
            h.space = value;
        } else if (field == "data file" || field == "datafile") {
            if (value.empty()) fail("empty 'data file' line");
            const std::vector<std::string> w = words(value);
            if (w[0] == "LIST") {
                // The rest of the header, one file a line.
                while (std::getline(in, line)) {
                    at += line.size() + 1;
                    if (at > kMaxHeaderBytes) fail("the NRRD header is longer than 1 MiB");
                    if (line.find('\0') != std::string::npos) fail("the NRRD header holds a NUL byte");
                    if (!line.empty() && line.back() == '\r') line.pop_back();
                    if (line.empty()) continue;
                    h.dataFiles.push_back(line);
                    if (h.dataFiles.size() > (1u << 16)) fail("'data file: LIST' names more than 65536 files");
                }
                if (h.dataFiles.empty()) fail("'data file: LIST' names no file");
            } else if (value.find('%') != std::string::npos) {
                h.dataFiles = expandPattern(w, fail);
            } else {
                h.dataFiles.push_back(value);
            }
            h.haveDataFile = true;
        } else if (field == "line skip" || field == "lineskip") {
            h.lineSkip = integer(value, "line skip");
            if (h.lineSkip < 0 || h.lineSkip > (1 << 20)) fail("'line skip' must be 0 to 2^20");
        } else if (field == "byte skip" || field == "byteskip") {
            h.byteSkip = integer(value, "byte skip");
            if (h.byteSkip < 0) fail("'byte skip' must be 0 or more (-1, data at the end, is not read)");
        } else if (!ignoredFields().count(field)) {
            fail("unknown NRRD header field '" + field.substr(0, 40) + "'");
        }
    }
    if (first) fail("not a NRRD file (empty)");
    if (h.dimension == 0) fail("the NRRD header has no 'dimension'");
    if (h.sizes.size() != std::size_t(h.dimension))
        fail("the header needs 'dimension' 1 to 3 and as many 'sizes' (it has " + std::to_string(h.sizes.size()) + ")");
    if (h.dtype.empty()) fail("the NRRD header has no 'type'");
    if (h.encoding.empty()) fail("the NRRD header has no 'encoding'");
    if (h.encoding != "ascii" && dtypeSize(h.dtype) > 1 && h.endian.empty()) fail("the NRRD header has no 'endian' for a multi-byte type");
    if (!h.spacing.empty() && h.spacing.size() != std::size_t(h.dimension)) fail("'spacings' or 'space directions' needs one entry per axis");
    if (h.origin.size() > 3) fail("'space origin' has more than 3 values");
    if (!h.haveDataFile && !blank) fail("truncated: no blank line ends the attached header");
    h.headerBytes = at;
    (void)fileSize;
    return h;
}

/// Inflates one gzip (or zlib) stream into out[0, room). @return the bytes
/// written. @throws InputError naming the header and the data file for a
/// corrupt stream or one longer than @p room.
std::size_t gunzip(const std::string& path, const std::string& file, std::vector<char>& packed, unsigned char* out, std::size_t room) {
    z_stream z{};
    if (inflateInit2(&z, 15 + 32) != Z_OK) throw InputError(fileMessage(path, "zlib could not start"));
    z.next_in = reinterpret_cast<Bytef*>(packed.data());
    z.avail_in = uInt(std::min<std::size_t>(packed.size(), 1u << 30));
    z.next_out = out;
    z.avail_out = uInt(std::min<std::size_t>(room, 1u << 30));
    int rc = Z_OK;
    while (rc == Z_OK) {
        if (z.avail_out == 0) {
            if (z.total_out >= room) break;
            z.avail_out = uInt(std::min<std::size_t>(room - z.total_out, 1u << 30));
        }
        rc = inflate(&z, Z_NO_FLUSH);
        if (rc == Z_BUF_ERROR && z.avail_out != 0) break;  // input ended early
    }
    const std::size_t done = std::size_t(z.total_out);
    unsigned char extra = 0;
    if (rc == Z_OK && done == room) {  // room is full: anything more is too much
        z.next_out = &extra;
        z.avail_out = 1;
        rc = inflate(&z, Z_NO_FLUSH);
        if (z.avail_out == 0) {
            inflateEnd(&z);
            throw InputError(fileMessage(path, "size mismatch: the gzip data in " + file + " is longer than the header's sizes and type need"));
        }
    }
    inflateEnd(&z);
    if (rc != Z_STREAM_END && rc != Z_OK && rc != Z_BUF_ERROR)
        throw InputError(fileMessage(path, "corrupt gzip data in " + file + (z.msg ? std::string(" (") + z.msg + ")" : std::string())));
    if (rc != Z_STREAM_END) throw InputError(fileMessage(path, "truncated: the gzip stream in " + file + " ends early"));
    return done;
}

}  // namespace

Volume readNrrd(const std::string& path) {
    const std::uint64_t size = requireRegularFile(path);
    const Header h = parseHeader(path, size);
    Volume v;
    std::array<std::int64_t, 3> dims{1, 1, 1};
    for (int a = 0; a < h.dimension; ++a) {
        if (h.sizes[std::size_t(a)] < 1) throw InputError(fileMessage(path, "zero-size axis in 'sizes'"));
        dims[std::size_t(a)] = h.sizes[std::size_t(a)];
        const double sp = std::size_t(a) < h.spacing.size() ? h.spacing[std::size_t(a)] : 0.0;
        v.spacing[std::size_t(a)] = sp == 0.0 ? 1.0 : sp;  // "nan" or "none": unknown, 1
    }
    for (std::size_t a = 0; a < h.origin.size(); ++a) v.origin[a] = h.origin[a];
    checkGeometry(path, dims, v.origin, v.spacing);
    for (int a = 0; a < 3; ++a) v.dims[std::size_t(a)] = int(dims[std::size_t(a)]);
    v.dtype = h.dtype;
    const std::uint64_t count = std::uint64_t(v.count());
    const std::uint64_t width = std::uint64_t(dtypeSize(v.dtype));

    // Where the data is: after the header, or in the detached data files
    // (each one regular, each with the line and byte skips, joined in order).
    struct Part {
        std::string file;
        std::uint64_t start = 0, bytes = 0;
    };
    std::vector<Part> parts;
    auto locate = [&](const std::string& file, std::uint64_t offset) {
        std::ifstream in(file, std::ios::binary);
        if (!in) throw InputError(fileMessage(path, "cannot open the data file " + file));
        in.seekg(std::streamoff(offset));
        for (std::int64_t l = 0; l < h.lineSkip; ++l) {
            std::string skipped;
            if (!std::getline(in, skipped)) throw InputError(fileMessage(path, "truncated: fewer lines than 'line skip' in " + file));
        }
        const std::streamoff afterLines = in.tellg();
        in.seekg(0, std::ios::end);
        const std::streamoff end = in.tellg();
        if (afterLines < 0 || end < 0 || std::uint64_t(end - afterLines) < std::uint64_t(h.byteSkip))
            throw InputError(fileMessage(path, "truncated: the skips reach past the end of " + file));
        const std::uint64_t start = std::uint64_t(afterLines) + std::uint64_t(h.byteSkip);
        parts.push_back({file, start, std::uint64_t(end) - start});
    };
    if (h.haveDataFile) {
        namespace fs = std::filesystem;
        for (const std::string& named : h.dataFiles) {
            const fs::path n(named);
            const std::string file = n.is_absolute() ? n.string() : (fs::path(path).parent_path() / n).string();
            try {
                requireRegularFile(file);
            } catch (const InputError& e) {
                throw InputError(fileMessage(path, std::string("data file: ") + e.what()));
            }
            locate(file, 0);
        }
    } else {
        locate(path, h.headerBytes);
    }
    std::uint64_t have = 0;
    for (const Part& pt : parts) have += pt.bytes;
    const std::string where = parts.size() == 1 ? parts[0].file : std::to_string(parts.size()) + " data files";
    auto readPart = [&](const Part& pt, char* out) {
        std::ifstream in(pt.file, std::ios::binary);
        in.seekg(std::streamoff(pt.start));
        if (!in.read(out, std::streamsize(pt.bytes))) throw InputError(fileMessage(path, "read failed in " + pt.file));
    };

    if (h.encoding == "raw" || h.encoding == "gzip") {
        const std::uint64_t need = checkedMul(path, count, width, "the data size");
        std::vector<unsigned char> bytes;
        if (h.encoding == "raw") {
            if (have != need)
                throw InputError(fileMessage(path, (have < need ? std::string("truncated: the data is shorter than the header's sizes and type need (")
                                                                : std::string("size mismatch: the data is longer than the header's sizes and type need (")) +
                                                       std::to_string(need) + " bytes, " + where + " has " + std::to_string(have) + ")"));
            bytes.resize(static_cast<std::size_t>(need));
            std::size_t at = 0;
            for (const Part& pt : parts) readPart(pt, reinterpret_cast<char*>(bytes.data()) + at), at += std::size_t(pt.bytes);
        } else {
            // deflate packs at most 1032:1: a header that needs more than the
            // compressed bytes can give is refused before the buffer exists.
            if (double(need) > 1100.0 * double(have) + 4096)
                throw InputError(fileMessage(path, "truncated: " + std::to_string(have) + " gzip bytes in " + where + " cannot hold the " +
                                                       std::to_string(need) + " bytes the header's sizes and type need"));
            bytes.resize(static_cast<std::size_t>(need));
            std::size_t at = 0;
            for (const Part& pt : parts) {
                std::vector<char> packed(static_cast<std::size_t>(pt.bytes));
                readPart(pt, packed.data());
                at += gunzip(path, pt.file, packed, bytes.data() + at, bytes.size() - at);
            }
            if (at != bytes.size())
                throw InputError(fileMessage(path, "truncated: the gzip data holds " + std::to_string(at) + " bytes, the header's sizes and type need " +
                                                       std::to_string(need)));
        }
        v.values.resize(static_cast<std::size_t>(count));
        convertSamples(path, bytes.data(), v.values.size(), v.dtype, h.endian == "big", v.values.data());
    } else {
        // Each value takes a character and a separator at least: a count the
        // text cannot hold is refused before anything is allocated.
        if (count > have / 2 + 1)
            throw InputError(fileMessage(path, "truncated: " + std::to_string(count) + " ascii values cannot fit in " +
                                                   std::to_string(have) + " bytes of " + where));
        std::string text;
        for (const Part& pt : parts) {
            const std::size_t at = text.size();
            text.resize(at + std::size_t(pt.bytes) + 1, '\n');
            readPart(pt, text.data() + at);
        }
        v.values.reserve(static_cast<std::size_t>(count));
        std::size_t i = 0;
        while (true) {
            while (i < text.size() && (std::isspace(static_cast<unsigned char>(text[i])) || text[i] == ',')) ++i;
            if (i >= text.size()) break;
            std::size_t j = i;
            while (j < text.size() && !std::isspace(static_cast<unsigned char>(text[j])) && text[j] != ',') ++j;
            double x = 0;
            if (!parseDouble(text.substr(i, std::min<std::size_t>(j - i, 64)), x) || j - i > 64)
                throw InputError(fileMessage(path, "encoding is ascii but the data holds '" + text.substr(i, std::min<std::size_t>(j - i, 20)) +
                                                       "' at byte " + std::to_string(i) + ", not a number (binary data?)"));
            if (v.values.size() == count) throw InputError(fileMessage(path, "more ascii values than the sizes need"));
            v.values.push_back(x);
            i = j;
        }
        if (v.values.size() != count)
            throw InputError(fileMessage(path, "truncated: " + std::to_string(v.values.size()) + " ascii values, the sizes need " +
                                                   std::to_string(count)));
    }
    checkFinite(path, v);
    return v;
}

}  // namespace wavamr::detail
