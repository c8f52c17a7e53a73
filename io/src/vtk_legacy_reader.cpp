// Legacy .vtk UNSTRUCTURED_GRID by a strict reader of our own, without VTK
// (vtk_ugrid.h): vtkUnstructuredGridReader trusted every count (POINTS -1 and
// cell records longer than their list crashed it inside
// vtkCellArray::AppendLegacyFormat). Here each section's count is compared
// with the bytes left in the file before anything is sized by it, and the
// cell records are walked within their list.
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>

#include "input_checks.h"
#include "readers.h"
#include "vtk_ugrid.h"
#include "vtk_xml.h"
#include "wavamr/error.h"

namespace wavamr::detail {

namespace {

std::string upper(std::string s) {
    for (char& c : s) c = char(std::toupper(static_cast<unsigned char>(c)));
    return s;
}

/// The wavamr dtype of a legacy type name; "" when not read.
std::string dtypeOfLegacyName(const std::string& t) {
    static const std::map<std::string, std::string> names = {
        {"unsigned_char", "uint8"},   {"char", "int8"},           {"signed_char", "int8"},     {"unsigned_short", "uint16"},
        {"short", "int16"},           {"unsigned_int", "uint32"}, {"int", "int32"},            {"unsigned_long", "uint64"},
        {"long", "int64"},            {"unsigned_long_long", "uint64"}, {"long_long", "int64"}, {"float", "float32"},
        {"double", "float64"},        {"vtkidtype", "int64"},     {"vtktypeint8", "int8"},     {"vtktypeuint8", "uint8"},
        {"vtktypeint16", "int16"},    {"vtktypeuint16", "uint16"}, {"vtktypeint32", "int32"},  {"vtktypeuint32", "uint32"},
        {"vtktypeint64", "int64"},    {"vtktypeuint64", "uint64"}, {"vtktypefloat32", "float32"}, {"vtktypefloat64", "float64"}};
    std::string l = t;
    for (char& c : l) c = char(std::tolower(static_cast<unsigned char>(c)));
    const auto it = names.find(l);
    return it == names.end() ? "" : it->second;
}

/// Array names are written with %XX for spaces and other special characters.
std::string decodeName(const std::string& s) {
    std::string o;
    for (std::size_t i = 0; i < s.size(); ++i) {
        if (s[i] == '%' && i + 2 < s.size() && std::isxdigit(static_cast<unsigned char>(s[i + 1])) &&
            std::isxdigit(static_cast<unsigned char>(s[i + 2]))) {
            o += char(std::strtol(s.substr(i + 1, 2).c_str(), nullptr, 16));
            i += 2;
        } else {
            o += s[i];
        }
    }
    return o;
}

/// Reads words, lines and binary blocks of a legacy file held whole.
class Legacy {
public:
    Legacy(const std::string& path, std::string text, bool binary) : path_(path), text_(std::move(text)), binary_(binary) {}
    const std::string& path() const { return path_; }
    bool binary() const { return binary_; }
    std::uint64_t left() const { return text_.size() - pos_; }
    [[noreturn]] void fail(const std::string& what) const { refuse(path_, what); }

    /// The next word (whitespace skipped); "" at the end of the file.
    std::string word() {
        while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
        const std::size_t w0 = pos_;
        while (pos_ < text_.size() && !std::isspace(static_cast<unsigned char>(text_[pos_]))) {
            if (text_[pos_] == '\0') fail("a NUL byte in a legacy VTK keyword or number (at byte " + std::to_string(pos_) + ")");
            if (pos_ - w0 > 256) fail("a word of more than 256 characters at byte " + std::to_string(w0) + " (not a legacy VTK file?)");
            ++pos_;
        }
        return text_.substr(w0, pos_ - w0);
    }
    /// A word that must be there. @param what names it in the message.
    std::string need(const std::string& what) {
        std::string w = word();
        if (w.empty()) fail("truncated: the file ends where " + what + " should be");
        return w;
    }
    /// A count: a whole non-negative integer.
    std::int64_t count(const std::string& what) {
        const std::string w = need(what);
        std::int64_t n = -1;
        if (!parseInt64(w, n) || n < 0) fail(what + " is '" + w.substr(0, 30) + "', not a non-negative integer");
        return n;
    }
    /// The rest of the line and its end: VTK reads binary data right after it.
    void endLine() {
        while (pos_ < text_.size() && text_[pos_] != '\n') {
            if (text_[pos_] != ' ' && text_[pos_] != '\t' && text_[pos_] != '\r')
                fail("unexpected '" + std::string(1, text_[pos_]) + "' at byte " + std::to_string(pos_) + " before the end of a line");
            ++pos_;
        }
        if (pos_ < text_.size()) ++pos_;
    }
    /// Skips lines until an empty one (a METADATA block).
    void skipMetadata() {
        endLine();
        for (int lines = 0;; ++lines) {
            if (pos_ >= text_.size()) return;
            const std::size_t nl = text_.find('\n', pos_);
            const std::size_t e = nl == std::string::npos ? text_.size() : nl;
            bool blank = true;
            for (std::size_t i = pos_; i < e; ++i) blank = blank && (text_[i] == ' ' || text_[i] == '\r' || text_[i] == '\t');
            pos_ = nl == std::string::npos ? text_.size() : nl + 1;
            if (blank) return;
        }
    }

    /// Refuses @p n values of @p width bytes (binary; ascii: a character and a
    /// separator each) that the bytes left in the file cannot hold.
    void fits(const std::string& what, std::uint64_t n, int width) const {
        const std::uint64_t most = binary_ ? left() / std::uint64_t(width) : (left() + 1) / 2;
        if (n > most)
            fail("truncated: " + what + " declares " + std::to_string(n) + " values, more values than the file's last " + std::to_string(left()) +
                 " bytes can hold");
    }
    std::size_t tell() const { return pos_; }
    void seek(std::size_t p) { pos_ = p; }

    /// @p n values of @p dtype: ascii words or big-endian binary. Checked
    /// against the bytes left before anything is sized. @p out gets doubles
    /// (or @p ints gets integers, for ids).
    void values(const std::string& what, const std::string& dtype, std::uint64_t n, std::vector<double>* out, std::vector<std::int64_t>* ints,
                bool startsLine = true) {
        const int w = dtypeSize(dtype);
        if (binary_) {
            if (startsLine) endLine();
            fits(what, n, w);
            const auto* b = reinterpret_cast<const unsigned char*>(text_.data() + pos_);
            if (out) {
                out->resize(std::size_t(n));
                convertSamples(path_, b, std::size_t(n), dtype, true, out->data());
            } else if (ints) {
                *ints = integersOf(path_, what, b, n, dtype, true);
            }
            pos_ += std::size_t(n * std::uint64_t(w));
            return;
        }
        fits(what, n, w);
        const bool isFloat = dtype[0] == 'f';
        std::vector<double> tmp;
        std::vector<double>& o = out ? *out : tmp;
        o.resize(out || ints ? std::size_t(n) : 0);
        for (std::uint64_t i = 0; i < n; ++i) {
            const std::string v = word();
            if (v.empty()) fail("truncated: " + what + " holds " + std::to_string(i) + " values, " + std::to_string(n) + " are declared");
            char* e = nullptr;
            errno = 0;
            double x = 0;
            if (isFloat) {
                x = dtype == "float32" ? double(std::strtof(v.c_str(), &e)) : std::strtod(v.c_str(), &e);
            } else {
                const long long s = std::strtoll(v.c_str(), &e, 10);
                x = double(s);
                const int bits = 8 * w;
                if (errno == ERANGE || (dtype[0] == 'u' && s < 0) || (bits < 64 && dtype[0] == 'u' && s >= (1ll << bits)) ||
                    (bits < 64 && dtype[0] == 'i' && (s < -(1ll << (bits - 1)) || s >= (1ll << (bits - 1)))))
                    e = const_cast<char*>(v.c_str());
            }
            if (e == v.c_str() || *e != '\0')
                fail(what + " holds '" + v.substr(0, 30) + "', not a " + dtype + " value (value " + std::to_string(i) + ")");
            if (!o.empty()) o[std::size_t(i)] = x;
        }
        if (ints) *ints = integersOf(path_, what, o);
    }

private:
    std::string path_, text_;
    bool binary_;
    std::size_t pos_ = 0;
};

/// A data type word that names a numeric type.
std::string numericType(Legacy& in, const std::string& word, const std::string& what) {
    const std::string t = dtypeOfLegacyName(word);
    if (t.empty()) in.fail(what + " has type '" + word.substr(0, 30) + "', which is not read (numeric types only)");
    return t;
}

/// One attribute array (SCALARS, VECTORS, FIELD member...): decoded when asked for, else skipped.
void attributeArray(Legacy& in, bool point, std::int64_t tuples, const std::string& name, int comps, const std::string& dtype,
                    const UGridArrayFilter& want, std::vector<UGridArray>& out) {
    const std::string what = std::string(point ? "point" : "cell") + " array '" + name + "'";
    const std::uint64_t n = checkedMul(in.path(), std::uint64_t(tuples), std::uint64_t(comps), what + " length");
    if (want && !want(point, name, comps)) {
        in.values(what, dtype, n, nullptr, nullptr);
        return;
    }
    UGridArray a;
    a.name = name;
    a.dtype = dtype;
    a.components = comps;
    in.values(what, dtype, n, &a.values, nullptr);
    out.push_back(std::move(a));
}

/// After an array: an optional METADATA block.
void maybeMetadata(Legacy& in, std::string& next) {
    next = in.word();
    if (upper(next) == "METADATA") {
        in.skipMetadata();
        next = in.word();
    }
}

/// The arrays of a FIELD block (its keyword read).
/// @param tuples the section's tuple count; < 0 for the dataset's field data (any length).
void fieldArrays(Legacy& in, bool point, std::int64_t tuples, const UGridArrayFilter& want, std::vector<UGridArray>& out) {
    in.need("the FIELD name");
    const std::int64_t arrays = in.count("the FIELD array count");
    in.fits("FIELD", std::uint64_t(arrays), 2);
    for (std::int64_t k = 0; k < arrays; ++k) {
        if (k > 0) {  // an optional METADATA block after each array
            const std::size_t mark = in.tell();
            if (upper(in.word()) == "METADATA") in.skipMetadata();
            else in.seek(mark);
        }
        const std::string name = decodeName(in.need("a FIELD array's name"));
        if (name == "NULL_ARRAY") continue;
        const std::int64_t comps = in.count("the components of FIELD array '" + name + "'");
        const std::int64_t n = in.count("the tuples of FIELD array '" + name + "'");
        const std::string dtype = numericType(in, in.need("the type of FIELD array '" + name + "'"), "FIELD array '" + name + "'");
        if (comps < 1 || comps > 64) in.fail("FIELD array '" + name + "' has " + std::to_string(comps) + " components (1 to 64)");
        // Field data of the dataset (tuples < 0): any length, not read.
        if (tuples >= 0 && n != tuples)
            in.fail("FIELD array '" + name + "' has " + std::to_string(n) + " tuples, the " + (point ? "POINT_DATA" : "CELL_DATA") + " section " +
                    std::to_string(tuples));
        attributeArray(in, point, tuples >= 0 ? tuples : n, name, int(comps), dtype, want, out);
    }
}

/// The attributes of a POINT_DATA or CELL_DATA section, up to the next section.
/// @param next [in,out] the current keyword; the first one not read on return.
void attributes(Legacy& in, bool point, std::int64_t tuples, const UGridArrayFilter& want, std::vector<UGridArray>& out, std::string& next) {
    for (;;) {
        const std::string key = upper(next);
        if (key.empty() || key == "POINT_DATA" || key == "CELL_DATA") return;
        if (key == "SCALARS") {
            const std::string name = decodeName(in.need("the SCALARS name"));
            const std::string dtype = numericType(in, in.need("the SCALARS type"), "SCALARS " + name);
            std::string w = in.need("LOOKUP_TABLE");
            int comps = 1;
            if (upper(w) != "LOOKUP_TABLE") {
                std::int64_t c = 0;
                if (!parseInt64(w, c) || c < 1 || c > 4) in.fail("SCALARS " + name + " has '" + w.substr(0, 30) + "' components (1 to 4)");
                comps = int(c);
                w = in.need("LOOKUP_TABLE");
            }
            if (upper(w) != "LOOKUP_TABLE") in.fail("SCALARS " + name + " is not followed by LOOKUP_TABLE");
            in.need("the lookup table's name");
            attributeArray(in, point, tuples, name, comps, dtype, want, out);
        } else if (key == "VECTORS" || key == "NORMALS" || key == "TENSORS" || key == "TENSORS6" || key == "GLOBAL_IDS" ||
                   key == "TEXTURE_COORDINATES") {
            const std::string name = decodeName(in.need("the " + key + " name"));
            int comps = key == "TENSORS" ? 9 : key == "TENSORS6" ? 6 : key == "GLOBAL_IDS" ? 1 : 3;
            if (key == "TEXTURE_COORDINATES") {
                const std::int64_t d = in.count("the TEXTURE_COORDINATES dimension");
                if (d < 1 || d > 3) in.fail("TEXTURE_COORDINATES " + name + " of dimension " + std::to_string(d) + " (1 to 3)");
                comps = int(d);
            }
            const std::string dtype = numericType(in, in.need("the " + key + " type"), key + " " + name);
            attributeArray(in, point, tuples, name, comps, dtype, want, out);
        } else if (key == "COLOR_SCALARS") {
            const std::string name = decodeName(in.need("the COLOR_SCALARS name"));
            const std::int64_t c = in.count("the COLOR_SCALARS component count");
            if (c < 1 || c > 4) in.fail("COLOR_SCALARS " + name + " has " + std::to_string(c) + " components (1 to 4)");
            // Binary: unsigned char; ascii: floats in [0, 1].
            attributeArray(in, point, tuples, name, int(c), in.binary() ? "uint8" : "float32", want, out);
        } else if (key == "LOOKUP_TABLE") {
            in.need("the lookup table's name");
            const std::int64_t n = in.count("the LOOKUP_TABLE size");
            const std::uint64_t values = checkedMul(in.path(), std::uint64_t(n), 4, "the lookup table's size");
            in.values("the lookup table", in.binary() ? "uint8" : "float32", values, nullptr, nullptr);
        } else if (key == "FIELD") {
            fieldArrays(in, point, tuples, want, out);
        } else {
            in.fail("the legacy VTK section '" + next.substr(0, 40) + "' is not read");
        }
        maybeMetadata(in, next);
    }
}

}  // namespace

UGrid readLegacyVtkGrid(const std::string& path, const UGridArrayFilter& want) {
    const std::uint64_t fileSize = requireRegularFile(path);
    std::ifstream file(path, std::ios::binary);
    if (!file) refuse(path, "cannot open the file (unreadable)");
    std::string text(std::size_t(fileSize), '\0');
    file.read(text.data(), std::streamsize(text.size()));
    if (std::uint64_t(file.gcount()) != fileSize) refuse(path, "cannot read the file (it changed while read?)");

    // Three header lines: version, title, ASCII|BINARY.
    std::size_t at = 0;
    auto line = [&](const char* what) {
        const std::size_t nl = text.find('\n', at);
        if (nl == std::string::npos) refuse(path, std::string("truncated: the file ends in its header (") + what + ")");
        std::string l = text.substr(at, nl - at);
        at = nl + 1;
        if (!l.empty() && l.back() == '\r') l.pop_back();
        if (l.find('\0') != std::string::npos) refuse(path, "a NUL byte in the legacy VTK header");
        return l;
    };
    const std::string first = line("version line");
    const std::string tag = "# vtk DataFile Version ";
    const std::string ver = first.rfind(tag, 0) == 0 ? first.substr(tag.size()) : "";
    const auto dot = ver.find('.');
    std::int64_t major = 0, minor = 0;
    if (dot == std::string::npos || !parseInt64(ver.substr(0, dot), major) || !parseInt64(ver.substr(dot + 1), minor) || major < 1 || minor < 0)
        refuse(path, "not a VTK file: the first line is not '# vtk DataFile Version N.M'");
    line("title");
    const std::string kind = upper(line("ASCII or BINARY"));
    std::string k = kind;
    while (!k.empty() && (k.back() == ' ' || k.back() == '\t')) k.pop_back();
    if (k != "ASCII" && k != "BINARY") refuse(path, "the third line is '" + kind.substr(0, 30) + "', not ASCII or BINARY");
    Legacy in(path, std::move(text), k == "BINARY");
    in.seek(at);

    std::string next = in.word();
    std::vector<UGridArray> ignored;
    const UGridArrayFilter none = [](bool, const std::string&, int) { return false; };
    // (A FIELD before DATASET is field data alone: VTK's grid reader refuses it too.)
    if (upper(next) != "DATASET") refuse(path, "'" + next.substr(0, 30) + "' where DATASET is expected (not an unstructured grid)");
    const std::string dataset = upper(in.need("the dataset type"));
    if (dataset != "UNSTRUCTURED_GRID") {
        static const std::map<std::string, std::string> names = {{"POLYDATA", "polygonal data (vtkPolyData)"},
                                                                 {"STRUCTURED_POINTS", "structured points"},
                                                                 {"STRUCTURED_GRID", "a structured grid"},
                                                                 {"RECTILINEAR_GRID", "a rectilinear grid"}};
        const auto it = names.find(dataset);
        refuse(path, "is a legacy VTK file of " + (it == names.end() ? "dataset type '" + dataset.substr(0, 30) + "'" : it->second) +
                         ", not an unstructured grid");
    }

    UGrid g;
    bool havePoints = false, haveCells = false, haveTypes = false;
    std::int64_t cellCount = -1;
    next = in.word();
    for (;;) {
        const std::string key = upper(next);
        if (key.empty()) break;
        if (key == "FIELD") {  // field data of the grid: not read
            fieldArrays(in, true, -1, none, ignored);
            maybeMetadata(in, next);
            continue;
        }
        if (key == "POINTS") {
            if (havePoints) in.fail("a second POINTS section");
            havePoints = true;
            g.points = in.count("the POINTS count");
            const std::string dtype = numericType(in, in.need("the POINTS type"), "POINTS");
            in.values("POINTS", dtype, checkedMul(path, std::uint64_t(g.points), 3, "the POINTS size"), &g.coords, nullptr);
        } else if (key == "CELLS") {
            if (haveCells) in.fail("a second CELLS section");
            haveCells = true;
            const std::int64_t n = in.count("the CELLS count");
            const std::int64_t size = in.count("the CELLS size");
            if (major >= 5) {
                // n offsets (cells + 1) then size ids, each with its type.
                if (upper(in.need("OFFSETS")) != "OFFSETS") in.fail("CELLS of a version 5 file are not followed by OFFSETS");
                const std::string ot = numericType(in, in.need("the OFFSETS type"), "OFFSETS");
                in.values("OFFSETS", ot, std::uint64_t(n), nullptr, &g.offsets);
                if (upper(in.need("CONNECTIVITY")) != "CONNECTIVITY") in.fail("OFFSETS are not followed by CONNECTIVITY");
                const std::string ct = numericType(in, in.need("the CONNECTIVITY type"), "CONNECTIVITY");
                in.values("CONNECTIVITY", ct, std::uint64_t(size), nullptr, &g.connectivity);
                if (n == 0) {
                    if (size != 0) in.fail("CELLS 0 " + std::to_string(size) + ": ids without offsets");
                    g.offsets = {0};
                }
                cellCount = std::int64_t(g.offsets.size()) - 1;
            } else {
                // n records "k id1 .. idk" filling exactly size values.
                const std::string where = "CELLS " + std::to_string(n) + " " + std::to_string(size);
                in.fits(where, std::uint64_t(size), 4);
                if (n > size) in.fail(where + ": more cells than values");
                g.offsets.assign(1, 0);
                g.offsets.reserve(std::size_t(n) + 1);
                g.connectivity.reserve(std::size_t(size - n));
                std::int64_t used = 0;
                std::vector<std::int64_t> record;
                for (std::int64_t c = 0; c < n; ++c) {
                    in.values(where, "int32", 1, nullptr, &record, c == 0);
                    const std::int64_t npts = record[0];
                    if (npts < 0 || npts > size - used - 1)
                        in.fail(where + ": cell " + std::to_string(c) + " has " + std::to_string(npts) + " points, past the list's " + std::to_string(size) +
                                " values");
                    in.values(where, "int32", std::uint64_t(npts), nullptr, &record, false);
                    g.connectivity.insert(g.connectivity.end(), record.begin(), record.end());
                    used += 1 + npts;
                    g.offsets.push_back(std::int64_t(g.connectivity.size()));
                }
                if (n == 0 && in.binary()) in.endLine();
                if (used != size) in.fail(where + ": the cells fill " + std::to_string(used) + " values, not " + std::to_string(size));
                cellCount = n;
            }
        } else if (key == "CELL_TYPES") {
            if (haveTypes) in.fail("a second CELL_TYPES section");
            haveTypes = true;
            const std::int64_t n = in.count("the CELL_TYPES count");
            in.fits("CELL_TYPES", std::uint64_t(n), 4);
            if (!haveCells) in.fail("CELL_TYPES " + std::to_string(n) + " without a CELLS section before it");
            if (n != cellCount) in.fail("CELLS holds " + std::to_string(cellCount) + " cells, CELL_TYPES " + std::to_string(n));
            std::vector<std::int64_t> types;
            in.values("CELL_TYPES", "int32", std::uint64_t(n), nullptr, &types);
            g.types.resize(types.size());
            for (std::size_t c = 0; c < types.size(); ++c) {
                if (types[c] < 0 || types[c] > 255) in.fail("cell " + std::to_string(c) + " has type " + std::to_string(types[c]) + " (0 to 255)");
                g.types[c] = std::uint8_t(types[c]);
            }
            g.cells = n;
        } else if (key == "POINT_DATA" || key == "CELL_DATA") {
            const bool point = key == "POINT_DATA";
            const std::int64_t n = in.count("the " + key + " count");
            const std::int64_t expect = point ? g.points : (haveTypes ? g.cells : cellCount);
            if (point ? !havePoints : !haveCells) in.fail(key + " before the " + (point ? "POINTS" : "CELLS"));
            if (n != expect) in.fail(key + " " + std::to_string(n) + " for " + std::to_string(expect) + (point ? " points" : " cells"));
            next = in.word();
            if (upper(next) == "METADATA") maybeMetadata(in, next);  // unlikely here
            attributes(in, point, n, want, point ? g.pointData : g.cellData, next);
            continue;
        } else {
            in.fail("the legacy VTK section '" + next.substr(0, 40) + "' is not read in an unstructured grid");
        }
        maybeMetadata(in, next);
    }
    if (haveCells && !haveTypes && cellCount > 0) in.fail("CELLS without CELL_TYPES");
    if (!haveCells) g.offsets = {0};
    if (!havePoints && g.points == 0) g.coords.clear();
    checkGrid(path, g);
    return g;
}

}  // namespace wavamr::detail
