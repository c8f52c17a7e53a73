#pragma once
// Internal: thin RAII and typed helpers over the HDF5 C API, shared by the
// io module's HDF5 readers and writers (wavelet file, Chombo, WABBIT, datasets).
// Every failure on input becomes an InputError naming the file and the object.

#include <hdf5.h>

#include <cstdint>
#include <string>
#include <vector>

#include "wavamr/error.h"

namespace wavamr::h5 {

/// Turns off HDF5's own error printing while alive.
class Silence {
public:
    Silence();
    ~Silence();
private:
    H5E_auto2_t func_ = nullptr;
    void* data_ = nullptr;
};

/// An owned hid_t closed with the right H5?close.
class Handle {
public:
    enum Kind { FileK, GroupK, DatasetK, DataspaceK, DatatypeK, AttributeK, PlistK };
    Handle() = default;
    Handle(hid_t id, Kind kind) : id_(id), kind_(kind) {}
    Handle(Handle&& o) noexcept : id_(o.id_), kind_(o.kind_) { o.id_ = -1; }
    Handle& operator=(Handle&& o) noexcept;
    Handle(const Handle&) = delete;
    Handle& operator=(const Handle&) = delete;
    ~Handle() { close(); }
    hid_t id() const { return id_; }
    bool valid() const { return id_ >= 0; }
    void close();
    /// Closes with the status checked: a dataset's close writes its last
    /// buffered bytes. @throws RuntimeError("cannot write WHAT: CAUSE").
    void closeChecked(const std::string& what);
    /// Gives up ownership without closing.
    hid_t release() {
        const hid_t id = id_;
        id_ = -1;
        return id;
    }
private:
    hid_t id_ = -1;
    Kind kind_ = FileK;
};

/// The cause of the last HDF5 failure on this thread's error stack: the
/// system's message where the file driver gave one ("File too large", "No
/// space left on device"), else HDF5's innermost description; "" when the
/// stack is empty. Read it right after the failing call.
std::string errorCause();
/// ": CAUSE" of errorCause(), or "" when there is none.
std::string causeSuffix();

class File {
public:
    static File create(const std::string& path);              ///< truncates; RuntimeError on failure
    static File open(const std::string& path);                ///< read-only; throws on failure
    static File openChecked(const std::string& path);         ///< InputError: missing / not HDF5 / unreadable
    hid_t id() const { return h_.id(); }
    void close() { h_.close(); }
    /// Flushes and closes the file, checking both. @throws RuntimeError("@p shownAs: ...: CAUSE").
    void finish(const std::string& shownAs);
private:
    Handle h_;
};

/// Writes a new HDF5 file: creates @p tempPath, calls @p body with its root
/// group, then flushes and closes it with every status checked. A failure
/// anywhere (a RuntimeError of the body, a failed flush or close) is rethrown
/// as RuntimeError naming @p shownAs (the final file) with the cause; the
/// caller's AtomicOutput then removes the temporary. HDF5's error printing is
/// off meanwhile.
template <class Body>
void writeFile(const std::string& tempPath, const std::string& shownAs, Body&& body);

bool hasAttr(hid_t obj, const char* name);
bool hasLink(hid_t loc, const std::string& path);

void writeAttr(hid_t obj, const char* name, int v);
void writeAttr(hid_t obj, const char* name, std::int64_t v);
void writeAttr(hid_t obj, const char* name, double v);
void writeAttr(hid_t obj, const char* name, const std::string& v);  ///< fixed-length string
void writeAttr(hid_t obj, const char* name, const std::vector<int>& v);
void writeAttr(hid_t obj, const char* name, const std::vector<double>& v);
void writeAttr(hid_t obj, const char* name, const std::vector<std::int64_t>& v);

template <class T> T readAttr(const std::string& file, hid_t obj, const char* name);
std::string readStringAttr(const std::string& file, hid_t obj, const char* name);
template <class T>
std::vector<T> readVectorAttr(const std::string& file, hid_t obj, const char* name, std::size_t expected = 0);

/// Checks, before anything is allocated for it, that dataset @p ds (named
/// @p name in messages) of @p count values is backed by the file: its stored
/// bytes must cover count * (stored type size), allowing a compression filter
/// at most 1:1100 (deflate's bound), and count must be at most 2^40.
/// @throws InputError naming @p file and the dataset.
void checkDatasetStorage(const std::string& file, hid_t ds, const std::string& name, std::uint64_t count);
/// Dims of dataset @p name (missing: InputError), without reading it.
std::vector<hsize_t> datasetShape(const std::string& file, hid_t loc, const std::string& name);

/// Writes a contiguous dataset (chunked with shuffle+deflate when large, except
/// for bytes, which are coded streams already).
template <class T>
void writeDataset(hid_t loc, const char* name, const std::vector<T>& data, const std::vector<hsize_t>& shape);
/// Reads a whole dataset converted to T, after checkDatasetStorage.
/// @param shape [out] its dims, if given.
/// @param expected when given, the dims it must have (checked before reading).
template <class T>
std::vector<T> readDataset(const std::string& file, hid_t loc, const std::string& name, std::vector<hsize_t>* shape = nullptr,
                           const std::vector<hsize_t>* expected = nullptr);

/// Adds the file's name to a message that does not start with it.
std::string withFile(const std::string& shownAs, const std::string& message);

template <class Body>
void writeFile(const std::string& tempPath, const std::string& shownAs, Body&& body) {
    Silence quiet;
    File file = File::create(tempPath);
    try {
        body(file.id());
    } catch (const std::exception& e) {
        file.close();  // a failed close is expected here; the temporary is removed by the caller
        throw RuntimeError(withFile(shownAs, e.what()));
    }
    file.finish(shownAs);
}

}  // namespace wavamr::h5
