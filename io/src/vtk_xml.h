#pragma once
// Internal: the pieces of the strict VTK XML readers of our own, without VTK
// (vti_reader.cpp for ImageData, vtu_reader.cpp for UnstructuredGrid;
// docs/inputs.md). The file is read whole; its XML head is parsed strictly
// (tags nest and close, no DOCTYPE or CDATA, entities decoded, no NUL byte);
// every binary array's header and payload is checked against the bytes the
// file really holds before anything is sized by it.
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace wavamr::detail {

/// The most a compressed block may expand, per compressor: deflate's limit is
/// 1032:1, LZ4's 255:1 (with a margin). LZMA is decoded as a stream, so its
/// output grows only as far as real data gives.
inline constexpr std::uint64_t kMaxZlibRatio = 1100;
inline constexpr std::uint64_t kMaxLz4Ratio = 256;

inline bool isXmlSpace(char c) { return c == ' ' || c == '\n' || c == '\r' || c == '\t'; }
/// Characters of XML names as VTK writes them (letters, digits, _ : - .).
bool isNameChar(char c);

/// Throws InputError(fileMessage(path, what)).
[[noreturn]] void refuse(const std::string& path, const std::string& what);

/// Reads base64 text from a position on (whitespace skipped). A padded group
/// ends one encoded stream and another may follow, as VTK encodes a
/// compression header and its data as two streams: the bytes are those of the
/// streams one after another.
class Base64Reader {
public:
    /// @param text the characters; [pos, end) the part to read.
    Base64Reader(const std::string& text, std::size_t pos, std::size_t end) : text_(text), pos_(pos), end_(end) {}
    /// Appends the next @p n bytes to @p out.
    /// @return false when the text ends first or holds a character outside
    ///         the alphabet (then @p out holds what was decoded).
    bool take(std::uint64_t n, std::vector<unsigned char>& out);
    /// An upper bound of the bytes still to come (3 for each 4 characters left).
    std::uint64_t maxLeft() const { return (end_ - pos_) / 4 * 3 + std::uint64_t(have_ - used_); }
private:
    bool refill();
    const std::string& text_;
    std::size_t pos_, end_;
    unsigned char group_[3] = {0, 0, 0};
    int have_ = 0, used_ = 0;
};

/// One element of the XML head: its name, attributes (entities decoded), its
/// parent's name and the one run of text directly inside it.
struct Element {
    std::string name, parent;
    std::map<std::string, std::string> attrs;
    std::size_t textBegin = 0, textEnd = 0;  ///< [begin, end) in the file's text; empty when none
    std::size_t parentIndex = std::size_t(-1);  ///< index of the parent in the element list; -1 for the root
    std::string get(const char* key, const std::string& dflt = "") const {
        const auto it = attrs.find(key);
        return it == attrs.end() ? dflt : it->second;
    }
};

/// An attribute value with its entities (&amp; &lt; &gt; &quot; &apos; &#N;) decoded.
std::string decodeEntities(const std::string& path, const std::string& s);

/// Parses the elements of @p text in [0, end): tags, comments, processing
/// instructions; no DOCTYPE, CDATA or text outside DataArray and the
/// InformationKey values. Checks that tags nest and close.
/// @param rootClosed [out] true when the root element closed before @p end.
std::vector<Element> parseElements(const std::string& path, const std::string& text, std::size_t end, bool& rootClosed);

/// Exactly @p n whitespace-separated finite numbers of an attribute value.
std::vector<double> numbersOf(const std::string& path, const std::string& what, const std::string& value, std::size_t n);

/// The wavamr dtype ("int8".."uint64", "float32", "float64") of a VTK XML
/// type name (Int8, Char, UInt8, UChar, ..., Float64); "" if not read.
std::string dtypeOfVtkName(const std::string& t);

/// Parses @p count whitespace-separated numbers of @p dtype in [begin, end)
/// of @p text into @p out (each checked against the dtype's range).
/// @param needs what asks for @p count values, for the messages ("the extent").
void parseAscii(const std::string& path, const std::string& name, const std::string& text, std::size_t begin, std::size_t end,
                const std::string& dtype, std::uint64_t count, std::vector<double>& out, const std::string& needs = "the extent");

/// Where the bytes of one binary array come from: the file's text itself
/// (appended raw) or base64 (inline binary, appended base64).
class ByteStream {
public:
    ByteStream(const std::string& text, std::size_t pos, std::size_t end, bool base64)
        : text_(text), pos_(pos), end_(end), base64_(base64), b64_(text, pos, end) {}
    std::uint64_t maxLeft() const { return base64_ ? b64_.maxLeft() : end_ - pos_; }
    bool take(std::uint64_t n, std::vector<unsigned char>& out) {
        if (base64_) return b64_.take(n, out);
        if (n > end_ - pos_) return false;
        out.insert(out.end(), text_.begin() + std::ptrdiff_t(pos_), text_.begin() + std::ptrdiff_t(pos_ + n));
        pos_ += std::size_t(n);
        return true;
    }
private:
    const std::string& text_;
    std::size_t pos_, end_;
    bool base64_;
    Base64Reader b64_;
};

enum class Compressor { none, zlib, lz4, lzma };

/// How binary arrays are stored (attributes of <VTKFile>).
struct BinaryLayout {
    int headerWidth = 4;  ///< UInt32 or UInt64 headers
    bool bigEndian = false;
    Compressor compressor = Compressor::none;
};

/// The bytes of one binary array: its header (a byte count, or the block
/// table of compressed data), then exactly @p need bytes.
/// @param needs what asks for @p need bytes, for the messages ("the extent").
std::vector<unsigned char> binaryArray(const std::string& path, const std::string& name, ByteStream& s, const BinaryLayout& l,
                                       std::uint64_t need, const std::string& needs = "the extent");

/// Checks that a binary array's header, and the bytes it declares, lie
/// within the file (nothing is decoded beyond the header).
void skimBinaryArray(const std::string& path, const std::string& name, ByteStream& s, const BinaryLayout& l);

/// A VTK XML file read whole, with its XML head parsed.
struct VtkXmlFile {
    std::string path;
    std::uint64_t fileSize = 0;
    std::string text;               ///< the whole file
    std::vector<Element> elements;  ///< in document order; [0] is the root
    bool rootClosed = false;
    std::size_t appended = std::string::npos;  ///< where <AppendedData starts; npos when there is none
    BinaryLayout layout;                       ///< set by readVtkXmlLayout
    std::uint64_t appendedStart = 0;           ///< first byte after the '_' (readVtkXmlLayout)
    std::size_t appendedEnd = 0;
    bool appendedBase64 = false;

    /// Where the bytes of binary or appended array @p a are.
    /// @throws InputError for an appended array without <AppendedData> or an offset past the end.
    ByteStream streamOf(const Element& a) const;
};

/// Reads @p path whole (a regular file: stat first) and parses the XML head
/// (up to <AppendedData>). Does not look at the root element's name or type.
VtkXmlFile readVtkXmlHead(const std::string& path);

/// Reads header_type, byte_order and compressor of the root, and where the
/// appended data starts (its encoding, the '_').
void readVtkXmlLayout(VtkXmlFile& f);

}  // namespace wavamr::detail
