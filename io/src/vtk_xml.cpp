// The shared pieces of our own strict VTK XML readers (vtk_xml.h).
#include "vtk_xml.h"

#include <lz4.h>
#include <lzma.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "input_checks.h"
#include "readers.h"
#include "wavamr/error.h"

namespace wavamr::detail {

// ---------------------------------------------------------------- base64

namespace {
int base64Value(unsigned char c) {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
}
}  // namespace

bool Base64Reader::refill() {
    char q[4];
    int n = 0;
    while (n < 4 && pos_ < end_) {
        const char c = text_[pos_++];
        if (isXmlSpace(c)) continue;
        q[n++] = c;
    }
    if (n < 4) return false;
    int v[4];
    int pad = 0;
    for (int k = 0; k < 4; ++k) {
        if (q[k] == '=') {
            if (k < 2) return false;
            ++pad;
            v[k] = 0;
            continue;
        }
        if (pad > 0) return false;  // a character after '='
        v[k] = base64Value(static_cast<unsigned char>(q[k]));
        if (v[k] < 0) return false;
    }
    const std::uint32_t bits = std::uint32_t(v[0]) << 18 | std::uint32_t(v[1]) << 12 | std::uint32_t(v[2]) << 6 | std::uint32_t(v[3]);
    group_[0] = static_cast<unsigned char>(bits >> 16);
    group_[1] = static_cast<unsigned char>(bits >> 8);
    group_[2] = static_cast<unsigned char>(bits);
    have_ = 3 - pad;
    used_ = 0;
    return true;
}

bool Base64Reader::take(std::uint64_t n, std::vector<unsigned char>& out) {
    if (n > maxLeft()) return false;
    out.reserve(out.size() + std::size_t(n));
    while (n > 0) {
        if (used_ == have_ && !refill()) return false;
        const int k = int(std::min<std::uint64_t>(n, std::uint64_t(have_ - used_)));
        out.insert(out.end(), group_ + used_, group_ + used_ + k);
        used_ += k;
        n -= std::uint64_t(k);
    }
    return true;
}

// ---------------------------------------------------------------- XML

void refuse(const std::string& path, const std::string& what) { throw InputError(fileMessage(path, what)); }

std::string decodeEntities(const std::string& path, const std::string& s) {
    std::string o;
    for (std::size_t i = 0; i < s.size(); ++i) {
        if (s[i] == '<') refuse(path, "a '<' inside an attribute value (not XML)");
        if (s[i] != '&') {
            o += s[i];
            continue;
        }
        const auto semi = s.find(';', i);
        if (semi == std::string::npos || semi - i > 10) refuse(path, "a bad entity in an attribute value");
        const std::string e = s.substr(i + 1, semi - i - 1);
        if (e == "amp") o += '&';
        else if (e == "lt") o += '<';
        else if (e == "gt") o += '>';
        else if (e == "quot") o += '"';
        else if (e == "apos") o += '\'';
        else if (e.size() > 1 && e[0] == '#') {
            const bool hex = e[1] == 'x';
            char* endp = nullptr;
            const long c = std::strtol(e.c_str() + (hex ? 2 : 1), &endp, hex ? 16 : 10);
            if (*endp != '\0' || c < 32 || c > 126) refuse(path, "an entity '&" + e + ";' outside printable ASCII");
            o += char(c);
        } else {
            refuse(path, "an unknown entity '&" + e.substr(0, 12) + ";'");
        }
        i = semi;
    }
    return o;
}

bool isNameChar(char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == ':' || c == '-' || c == '.';
}

/// Parses the elements of @p text in [0, end): tags, comments, processing
/// instructions; no DOCTYPE, CDATA or text outside DataArray and the
/// InformationKey values. Checks that tags nest and close.
/// @param closedAt [out] true when the root element closed before @p end.
std::vector<Element> parseElements(const std::string& path, const std::string& text, std::size_t end, bool& rootClosed) {
    std::vector<Element> elements;
    std::vector<std::size_t> open;  // indices into elements
    rootClosed = false;
    std::size_t pos = 0;
    if (text.compare(0, 3, "\xEF\xBB\xBF") == 0) pos = 3;  // UTF-8 byte order mark
    while (pos < end) {
        const std::size_t lt = text.find('<', pos);
        const std::size_t stop = std::min(lt, end);
        // Text between tags: whitespace, or the payload of the element open.
        std::size_t first = pos;
        while (first < stop && isXmlSpace(text[first])) ++first;
        if (first < stop) {
            if (open.empty() || rootClosed) refuse(path, "text outside the XML elements (not a .vti file)");
            Element& e = elements[open.back()];
            if (e.textEnd > e.textBegin) refuse(path, "the data of <" + e.name + "> is split by other elements");
            if (e.name != "DataArray" && e.name != "Value" && e.name != "InformationKey")
                refuse(path, "text inside <" + e.name + ">, which holds none");
            e.textBegin = first;
            e.textEnd = stop;
            for (std::size_t i = first; i < stop; ++i)
                if (text[i] == '\0') refuse(path, "a NUL byte in the XML text");
        }
        if (lt >= end) break;
        if (text.compare(lt, 4, "<!--") == 0) {
            const auto c = text.find("-->", lt + 4);
            if (c == std::string::npos || c >= end) refuse(path, "truncated: a comment does not end");
            pos = c + 3;
            continue;
        }
        if (text.compare(lt, 2, "<?") == 0) {
            const auto c = text.find("?>", lt + 2);
            if (c == std::string::npos || c >= end) refuse(path, "truncated: a processing instruction does not end");
            if (!elements.empty()) refuse(path, "a processing instruction after the root element");
            pos = c + 2;
            continue;
        }
        if (text.compare(lt, 2, "<!") == 0) refuse(path, "DOCTYPE and CDATA sections are not read");
        const bool closing = text.compare(lt, 2, "</") == 0;
        std::size_t i = lt + (closing ? 2 : 1);
        const std::size_t nameBegin = i;
        while (i < end && isNameChar(text[i])) ++i;
        const std::string name = text.substr(nameBegin, i - nameBegin);
        if (name.empty()) refuse(path, "a malformed tag at byte " + std::to_string(lt));
        if (closing) {
            while (i < end && isXmlSpace(text[i])) ++i;
            if (i >= end || text[i] != '>') refuse(path, "truncated: the tag </" + name + "> does not end");
            if (open.empty() || elements[open.back()].name != name)
                refuse(path, "</" + name + "> closes " + (open.empty() ? std::string("nothing") : "<" + elements[open.back()].name + ">"));
            open.pop_back();
            if (open.empty()) rootClosed = true;
            pos = i + 1;
            continue;
        }
        if (rootClosed) refuse(path, "a second root element <" + name + ">");
        Element e;
        e.name = name;
        e.parent = open.empty() ? "" : elements[open.back()].name;
        e.parentIndex = open.empty() ? std::size_t(-1) : open.back();
        bool selfClosing = false;
        for (;;) {
            const std::size_t before = i;
            while (i < end && isXmlSpace(text[i])) ++i;
            if (i >= end) refuse(path, "truncated: the tag <" + name + "> does not end");
            if (text[i] == '>') break;
            if (text[i] == '/') {
                if (i + 1 >= end || text[i + 1] != '>') refuse(path, "a malformed tag <" + name + ">");
                selfClosing = true;
                ++i;
                break;
            }
            if (i == before) refuse(path, "attributes of <" + name + "> not separated by spaces");
            const std::size_t keyBegin = i;
            while (i < end && isNameChar(text[i])) ++i;
            const std::string key = text.substr(keyBegin, i - keyBegin);
            while (i < end && isXmlSpace(text[i])) ++i;
            if (i >= end) refuse(path, "truncated: the tag <" + name + "> does not end");
            if (key.empty() || text[i] != '=') refuse(path, "a bad attribute in the <" + name + "> tag");
            ++i;
            while (i < end && isXmlSpace(text[i])) ++i;
            if (i >= end) refuse(path, "truncated: the tag <" + name + "> does not end");
            if (text[i] != '"' && text[i] != '\'') refuse(path, "a bad attribute '" + key + "' in the <" + name + "> tag");
            const auto close = text.find(text[i], i + 1);
            if (close == std::string::npos || close >= end) refuse(path, "truncated: the attribute '" + key + "' of <" + name + "> does not end");
            const std::string raw = text.substr(i + 1, close - i - 1);
            if (raw.find('\0') != std::string::npos) refuse(path, "a NUL byte in the attribute '" + key + "'");
            if (!e.attrs.emplace(key, decodeEntities(path, raw)).second)
                refuse(path, "the attribute '" + key + "' appears twice in <" + name + ">");
            i = close + 1;
        }
        pos = i + 1;
        elements.push_back(std::move(e));
        if (!selfClosing) open.push_back(elements.size() - 1);
        else if (open.empty()) rootClosed = true;
    }
    return elements;
}

// ---------------------------------------------------------------- numbers

std::vector<double> numbersOf(const std::string& path, const std::string& what, const std::string& value, std::size_t n) {
    std::vector<double> out;
    std::stringstream ss(value);
    std::string w;
    while (ss >> w) {
        double x = 0;
        if (!parseDouble(w, x) || !std::isfinite(x))
            refuse(path, what + " holds '" + w.substr(0, 30) + "', not a finite number");
        out.push_back(x);
        if (out.size() > n) break;
    }
    if (out.size() != n) refuse(path, what + " has " + std::to_string(out.size()) + " values, expected " + std::to_string(n));
    return out;
}

/// The wavamr dtype of a VTK XML type name; "" if not read.
std::string dtypeOfVtkName(const std::string& t) {
    static const std::map<std::string, std::string> names = {
        {"Int8", "int8"},     {"Char", "int8"},     {"UInt8", "uint8"},   {"UChar", "uint8"},    {"Int16", "int16"},
        {"UInt16", "uint16"}, {"Int32", "int32"},   {"UInt32", "uint32"}, {"Int64", "int64"},    {"UInt64", "uint64"},
        {"Float32", "float32"}, {"Float64", "float64"}};
    const auto it = names.find(t);
    return it == names.end() ? "" : it->second;
}

/// Parses @p count whitespace-separated numbers of @p dtype in [begin, end).
void parseAscii(const std::string& path, const std::string& name, const std::string& text, std::size_t begin, std::size_t end,
                const std::string& dtype, std::uint64_t count, std::vector<double>& out, const std::string& needs) {
    // Each value takes a character and a separator: refuse before sizing.
    if (count > (end - begin + 1) / 2)
        refuse(path, "truncated: array '" + name + "' holds at most " + std::to_string((end - begin + 1) / 2) +
                         " ascii values, " + needs + " needs " + std::to_string(count));
    out.resize(std::size_t(count));
    const bool isFloat = dtype == "float32" || dtype == "float64";
    const bool isUnsigned = dtype[0] == 'u';
    const int bits = 8 * dtypeSize(dtype);
    std::size_t i = begin;
    std::string word;
    for (std::uint64_t n = 0;; ++n) {
        while (i < end && isXmlSpace(text[i])) ++i;
        if (i >= end) {
            if (n != count)
                refuse(path, "truncated: array '" + name + "' holds " + std::to_string(n) + " values, " + needs + " needs " + std::to_string(count));
            return;
        }
        if (n == count) refuse(path, "array '" + name + "' holds more values than " + needs + " needs: " + std::to_string(count));
        const std::size_t w0 = i;
        while (i < end && !isXmlSpace(text[i])) ++i;
        word.assign(text, w0, std::min<std::size_t>(i - w0, 64));
        if (i - w0 > 64) refuse(path, "array '" + name + "' holds a value " + std::to_string(i - w0) + " characters long");
        char* e = nullptr;
        errno = 0;
        double v = 0;
        if (isFloat) {
            // As VTK reads them: into the array's own type.
            v = dtype == "float32" ? double(std::strtof(word.c_str(), &e)) : std::strtod(word.c_str(), &e);
        } else if (isUnsigned) {
            if (word[0] == '-') e = word.data();
            else {
                const unsigned long long u = std::strtoull(word.c_str(), &e, 10);
                if (errno == 0 && (bits == 64 || u < (1ull << bits))) v = double(u);
                else errno = ERANGE;
            }
        } else {
            const long long s = std::strtoll(word.c_str(), &e, 10);
            if (errno == 0 && (bits == 64 || (s >= -(1ll << (bits - 1)) && s < (1ll << (bits - 1))))) v = double(s);
            else errno = ERANGE;
        }
        if (e == word.c_str() || *e != '\0' || (!isFloat && errno == ERANGE))
            refuse(path, "array '" + name + "' holds '" + word.substr(0, 30) + "', not a " + dtype + " value (value " + std::to_string(n) + ")");
        out[std::size_t(n)] = v;
    }
}

// ---------------------------------------------------------------- binary

namespace {

std::vector<std::uint64_t> headerWords(const std::string& path, const std::string& name, ByteStream& s, const BinaryLayout& l, std::uint64_t n) {
    std::vector<unsigned char> b;
    if (n > s.maxLeft() / std::uint64_t(l.headerWidth) || !s.take(n * std::uint64_t(l.headerWidth), b))
        refuse(path, "truncated: array '" + name + "' ends inside its header");
    std::vector<std::uint64_t> words(std::size_t(n), 0);
    const int w = l.headerWidth;
    for (std::size_t i = 0; i < words.size(); ++i)
        for (int k = 0; k < w; ++k) words[i] |= std::uint64_t(b[i * std::size_t(w) + std::size_t(l.bigEndian ? w - 1 - k : k)]) << (8 * k);
    return words;
}

void inflateBlock(const std::string& path, const std::string& name, Compressor c, const std::vector<unsigned char>& in,
                  std::uint64_t expect, std::vector<unsigned char>& out) {
    const std::string bad = "array '" + name + "' has a corrupt compressed block";
    const std::size_t at = out.size();
    if (c == Compressor::lzma) {
        // A stream: the output grows as far as the data really expands.
        lzma_stream z = LZMA_STREAM_INIT;
        if (lzma_auto_decoder(&z, UINT64_MAX, 0) != LZMA_OK) refuse(path, bad);  // .xz or .lzma
        z.next_in = in.data();
        z.avail_in = in.size();
        lzma_ret r = LZMA_OK;
        for (;;) {
            const std::size_t done = out.size() - at;
            const std::size_t inBefore = z.avail_in;
            unsigned char probe = 0;
            if (done == expect) {
                // Everything expected is there: the stream must end, giving nothing more.
                z.next_out = &probe;
                z.avail_out = 1;
                r = lzma_code(&z, LZMA_FINISH);
                if (z.avail_out == 0) r = LZMA_DATA_ERROR;
                if (r != LZMA_OK || z.avail_in == inBefore) break;
                continue;
            }
            const std::size_t grow = std::size_t(std::min<std::uint64_t>(expect - done, std::uint64_t(1) << 20));
            out.resize(out.size() + grow);
            z.next_out = out.data() + at + done;
            z.avail_out = grow;
            r = lzma_code(&z, LZMA_FINISH);
            out.resize(out.size() - z.avail_out);
            if (r != LZMA_OK) break;
        }
        lzma_end(&z);
        if (r != LZMA_STREAM_END || out.size() - at != expect) refuse(path, bad);
        return;
    }
    const std::uint64_t ratio = c == Compressor::zlib ? kMaxZlibRatio : kMaxLz4Ratio;
    if (expect > ratio * std::uint64_t(in.size()) + 64)
        refuse(path, "array '" + name + "' declares a block of " + std::to_string(expect) + " bytes from " + std::to_string(in.size()) +
                         " compressed bytes (more than the compressor can give)");
    out.resize(at + std::size_t(expect));
    if (c == Compressor::zlib) {
        uLongf len = uLongf(expect);
        if (uncompress(out.data() + at, &len, in.data(), uLong(in.size())) != Z_OK || len != expect) refuse(path, bad);
    } else {
        if (in.size() > std::size_t(LZ4_MAX_INPUT_SIZE) || expect > std::uint64_t(INT32_MAX)) refuse(path, bad);
        const int len = LZ4_decompress_safe(reinterpret_cast<const char*>(in.data()), reinterpret_cast<char*>(out.data() + at),
                                            int(in.size()), int(expect));
        if (len < 0 || std::uint64_t(len) != expect) refuse(path, bad);
    }
}

}  // namespace

/// The bytes of one binary array: its header (a byte count, or the block
/// table of compressed data), then exactly @p need bytes.
std::vector<unsigned char> binaryArray(const std::string& path, const std::string& name, ByteStream& s, const BinaryLayout& l,
                                       std::uint64_t need, const std::string& needs) {
    std::vector<unsigned char> out;
    if (l.compressor == Compressor::none) {
        const std::uint64_t n = headerWords(path, name, s, l, 1)[0];
        if (n != need) refuse(path, "array '" + name + "' declares " + std::to_string(n) + " bytes, " + needs + " needs " + std::to_string(need));
        if (n > s.maxLeft() || !s.take(n, out))
            refuse(path, "truncated: array '" + name + "' needs " + std::to_string(n) + " bytes, the file holds fewer");
        return out;
    }
    const auto head = headerWords(path, name, s, l, 3);
    const std::uint64_t blocks = head[0], blockSize = head[1], last = head[2];
    const auto sizes = headerWords(path, name, s, l, blocks);
    std::uint64_t expanded = 0, stored = 0;
    if (blocks > 0) {
        if (last > blockSize || blockSize == 0) refuse(path, "array '" + name + "' has a bad compression header");
        if (__builtin_mul_overflow(blocks - 1, blockSize, &expanded) || __builtin_add_overflow(expanded, last ? last : blockSize, &expanded))
            refuse(path, "array '" + name + "' has a bad compression header (its size overflows)");
    }
    if (expanded != need)
        refuse(path, "array '" + name + "' declares " + std::to_string(expanded) + " bytes, " + needs + " needs " + std::to_string(need));
    for (const std::uint64_t c : sizes)
        if (__builtin_add_overflow(stored, c, &stored)) refuse(path, "array '" + name + "' has a bad compression header");
    if (stored > s.maxLeft())
        refuse(path, "truncated: array '" + name + "' needs " + std::to_string(stored) + " compressed bytes, the file holds fewer");
    std::vector<unsigned char> block;
    for (std::uint64_t b = 0; b < blocks; ++b) {
        block.clear();
        if (!s.take(sizes[std::size_t(b)], block)) refuse(path, "truncated: array '" + name + "' ends inside a compressed block");
        inflateBlock(path, name, l.compressor, block, b + 1 == blocks && last ? last : blockSize, out);
    }
    return out;
}

/// Checks that a binary array's header, and the bytes it declares, lie
/// within the file (nothing is decoded beyond the header).
void skimBinaryArray(const std::string& path, const std::string& name, ByteStream& s, const BinaryLayout& l) {
    std::uint64_t stored = 0;
    if (l.compressor == Compressor::none) {
        stored = headerWords(path, name, s, l, 1)[0];
    } else {
        const auto head = headerWords(path, name, s, l, 3);
        for (const std::uint64_t c : headerWords(path, name, s, l, head[0]))
            if (__builtin_add_overflow(stored, c, &stored)) refuse(path, "array '" + name + "' has a bad compression header");
    }
    if (stored > s.maxLeft())
        refuse(path, "truncated: array '" + name + "' needs " + std::to_string(stored) + " bytes, the file holds fewer");
}

// ---------------------------------------------------------------- the file

VtkXmlFile readVtkXmlHead(const std::string& path) {
    VtkXmlFile f;
    f.path = path;
    f.fileSize = requireRegularFile(path);
    std::ifstream in(path, std::ios::binary);
    if (!in) refuse(path, "cannot open the file (unreadable)");
    f.text.assign(std::size_t(f.fileSize), '\0');
    in.read(f.text.data(), std::streamsize(f.text.size()));
    if (std::uint64_t(in.gcount()) != f.fileSize) refuse(path, "cannot read the file (it changed while read?)");
    // The XML head ends where the appended section starts (raw bytes follow).
    const std::string& text = f.text;
    std::size_t appended = text.find("<AppendedData");
    while (appended != std::string::npos && appended + 13 < text.size() && isNameChar(text[appended + 13]))
        appended = text.find("<AppendedData", appended + 1);
    f.appended = appended;
    const std::size_t headEnd = appended == std::string::npos ? text.size() : appended;
    f.elements = parseElements(path, text, headEnd, f.rootClosed);
    return f;
}

void readVtkXmlLayout(VtkXmlFile& f) {
    const std::string& path = f.path;
    const Element& file = f.elements.at(0);
    BinaryLayout& layout = f.layout;
    const std::string headerType = file.get("header_type", "UInt32");
    if (headerType != "UInt32" && headerType != "UInt64") refuse(path, "header_type '" + headerType + "' (UInt32 or UInt64)");
    layout.headerWidth = headerType == "UInt64" ? 8 : 4;
    const std::string order = file.get("byte_order", "LittleEndian");
    if (order != "LittleEndian" && order != "BigEndian") refuse(path, "byte_order '" + order + "' (LittleEndian or BigEndian)");
    layout.bigEndian = order == "BigEndian";
    const std::string compressor = file.get("compressor");
    if (compressor.empty()) layout.compressor = Compressor::none;
    else if (compressor == "vtkZLibDataCompressor") layout.compressor = Compressor::zlib;
    else if (compressor == "vtkLZ4DataCompressor") layout.compressor = Compressor::lz4;
    else if (compressor == "vtkLZMADataCompressor") layout.compressor = Compressor::lzma;
    else refuse(path, "compressor '" + compressor + "' is not read (zlib, LZ4 or LZMA)");
    // Where each binary array's bytes are: inline base64, or at its offset in
    // <AppendedData encoding="raw|base64"> after the '_'.
    f.appendedEnd = f.text.size();
    if (f.appended != std::string::npos) {
        const std::string& text = f.text;
        std::size_t tagAt = 0;
        const auto adAttrs = xmlTagAttributes(path, text, "AppendedData", f.appended, tagAt);
        const std::size_t after = text.find('>', tagAt);
        const auto enc = adAttrs.find("encoding");
        const std::string encoding = enc == adAttrs.end() ? "" : decodeEntities(path, enc->second);
        if (encoding != "raw" && encoding != "base64") refuse(path, "<AppendedData> has encoding '" + encoding + "' (raw or base64)");
        f.appendedBase64 = encoding == "base64";
        std::size_t underscore = after + 1;
        while (underscore < text.size() && isXmlSpace(text[underscore])) ++underscore;
        if (underscore >= text.size() || text[underscore] != '_') refuse(path, "truncated: no '_' starts the appended data");
        f.appendedStart = underscore + 1;
        if (f.appendedBase64) {
            // Base64 stops at the closing tag; raw data may hold any byte.
            const auto close = text.find("</AppendedData>", std::size_t(f.appendedStart));
            if (close != std::string::npos) f.appendedEnd = close;
        }
    }
}

ByteStream VtkXmlFile::streamOf(const Element& a) const {
    const std::string n = a.get("Name");
    if (a.get("format") == "binary") return ByteStream(text, a.textBegin, a.textEnd, true);
    if (appended == std::string::npos) refuse(path, "array '" + n + "' is appended but there is no <AppendedData>");
    std::int64_t offset = -1;
    if (!parseInt64(a.get("offset"), offset) || offset < 0) refuse(path, "array '" + n + "' has offset '" + a.get("offset") + "'");
    if (std::uint64_t(offset) > fileSize - appendedStart)
        refuse(path, "truncated: array '" + n + "' starts at offset " + std::to_string(offset) + ", past the end of the file");
    const std::size_t at = std::size_t(appendedStart + std::uint64_t(offset));
    return ByteStream(text, at, std::max(appendedEnd, at), appendedBase64);
}

}  // namespace wavamr::detail
