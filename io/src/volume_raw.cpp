// Headerless .raw volumes: the caller says the dims, sample type and byte order.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "input_checks.h"
#include "readers.h"
#include "wavamr/error.h"
#include "wavamr/atomic_file.h"
#include "wavamr/io/volume.h"

namespace wavamr {

namespace {

const char* kRawTypes = "uint8 int8 uint16 int16 uint32 int32 float32 float64";

bool isRawType(const std::string& t) {
    return t == "uint8" || t == "int8" || t == "uint16" || t == "int16" || t == "uint32" || t == "int32" ||
           t == "float32" || t == "float64";
}

std::string dimsText(const std::array<int, 3>& d) {
    return std::to_string(d[0]) + "," + std::to_string(d[1]) + "," + std::to_string(d[2]);
}

}  // namespace

namespace detail {

Volume rawHeader(const std::string& path, const ReadOptions& opt) {
    if (opt.dims[0] == 0 && opt.dims[1] == 0 && opt.dims[2] == 0)
        throw InputError(fileMessage(path, "a .raw file has no header: give its size with --dims X,Y,Z"));
    for (int a = 0; a < 3; ++a)
        if (opt.dims[a] <= 0)
            throw InputError(fileMessage(path, "--dims " + dimsText(opt.dims) + " has a zero or negative axis"));
    if (opt.dtype.empty())
        throw InputError(fileMessage(path, std::string("a .raw file has no header: give its sample type with --dtype (") +
                                               kRawTypes + ")"));
    if (!isRawType(opt.dtype))
        throw InputError(fileMessage(path, "unknown --dtype '" + opt.dtype + "' (expected one of " + kRawTypes + ")"));
    if (opt.endian != "little" && opt.endian != "big")
        throw InputError(fileMessage(path, "--endian must be little or big, not '" + opt.endian + "'"));

    const std::uint64_t actual = requireRegularFile(path);

    Volume v;
    v.dims = opt.dims;
    v.dtype = opt.dtype;
    checkGeometry(path, v.dims, v.origin, v.spacing);  // the sample count within 2^40
    const std::size_t width = std::size_t(dtypeSize(opt.dtype));
    const std::uint64_t count = std::uint64_t(v.count());
    const std::uint64_t expected = count * width;
    if (actual != expected)
        throw InputError(fileMessage(path, "size mismatch: --dims " + dimsText(opt.dims) + " of " + opt.dtype + " needs " +
                                               std::to_string(expected) + " bytes, the file has " +
                                               std::to_string(actual) + (actual < expected ? " (truncated?)" : "")));
    return v;
}

Volume readRaw(const std::string& path, const ReadOptions& opt) {
    Volume v = rawHeader(path, opt);
    const std::uintmax_t count = std::uintmax_t(v.count());
    const std::uintmax_t expected = count * std::uintmax_t(dtypeSize(v.dtype));
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(fileMessage(path, "cannot open the file (unreadable)"));
    std::vector<unsigned char> bytes(static_cast<std::size_t>(expected));
    if (!in.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(bytes.size())))
        throw InputError(fileMessage(path, "read failed after " + std::to_string(in.gcount()) + " bytes"));
    v.values.resize(static_cast<std::size_t>(count));
    convertSamples(path, bytes.data(), v.values.size(), opt.dtype, opt.endian == "big", v.values.data());
    checkFinite(path, v);
    return v;
}

}  // namespace detail

namespace {

template <class T>
void packTyped(const std::vector<double>& values, std::vector<unsigned char>& out) {
    out.resize(values.size() * sizeof(T));
    for (std::size_t i = 0; i < values.size(); ++i) {
        T t;
        if constexpr (std::is_integral_v<T>) {
            const double lo = double(std::numeric_limits<T>::lowest()), hi = double(std::numeric_limits<T>::max());
            t = T(std::clamp(std::nearbyint(values[i]), lo, hi));
        } else {
            t = T(values[i]);
        }
        std::memcpy(out.data() + i * sizeof(T), &t, sizeof(T));  // x86_64: already little-endian
    }
}

}  // namespace

void writeRaw(const std::string& path, const std::vector<double>& values, const std::string& dtype) {
    std::vector<unsigned char> bytes;
    if (dtype == "uint8") packTyped<std::uint8_t>(values, bytes);
    else if (dtype == "int8") packTyped<std::int8_t>(values, bytes);
    else if (dtype == "uint16") packTyped<std::uint16_t>(values, bytes);
    else if (dtype == "int16") packTyped<std::int16_t>(values, bytes);
    else if (dtype == "uint32") packTyped<std::uint32_t>(values, bytes);
    else if (dtype == "int32") packTyped<std::int32_t>(values, bytes);
    else if (dtype == "float32") packTyped<float>(values, bytes);
    else if (dtype == "float64") packTyped<double>(values, bytes);
    else throw InputError(fileMessage(path, "unknown raw sample type '" + dtype + "' (expected one of " + kRawTypes + ")"));
    AtomicOutput out(path);
    {
        CheckedFile f(out.tempPath(), path);
        f.write(bytes.data(), bytes.size());
        f.close();
    }
    out.commit();
}

}  // namespace wavamr
