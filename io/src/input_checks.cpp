#include "input_checks.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <map>

#include "wavamr/error.h"

namespace wavamr::detail {

namespace {
std::string axisName(int a) { return std::string(1, char('x' + a)); }
std::string num(double x) {
    char b[32];
    std::snprintf(b, sizeof b, "%.6g", x);
    return b;
}
}  // namespace

std::uint64_t requireRegularFile(const std::string& path) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) {
        const int e = errno;
        throw InputError(fileMessage(path, e == ENOENT || e == ENOTDIR ? "cannot open the file (missing)"
                                                                      : "cannot open the file (" + std::string(std::strerror(e)) + ")"));
    }
    if (S_ISDIR(st.st_mode)) throw InputError(fileMessage(path, "not a regular file (a folder)"));
    if (!S_ISREG(st.st_mode))
        throw InputError(fileMessage(path, std::string("not a regular file (") +
                                               (S_ISFIFO(st.st_mode) ? "a FIFO" : S_ISSOCK(st.st_mode) ? "a socket" : "a device") + ")"));
    if (::access(path.c_str(), R_OK) != 0) throw InputError(fileMessage(path, "cannot open the file (unreadable)"));
    return std::uint64_t(st.st_size);
}

std::uint64_t checkedMul(const std::string& file, std::uint64_t a, std::uint64_t b, const std::string& what) {
    std::uint64_t r = 0;
    if (__builtin_mul_overflow(a, b, &r)) throw InputError(fileMessage(file, what + " overflows 64 bits"));
    return r;
}

void checkGeometry(const std::string& file, const std::array<std::int64_t, 3>& dims, const std::array<double, 3>& origin,
                   const std::array<double, 3>& spacing, bool dense) {
    std::uint64_t count = 1;
    for (int a = 0; a < 3; ++a) {
        const std::int64_t n = dims[std::size_t(a)];
        if (n < 1) throw InputError(fileMessage(file, "axis " + axisName(a) + " has " + std::to_string(n) + " points"));
        if (n > INT_MAX)
            throw InputError(fileMessage(file, "axis " + axisName(a) + " has " + std::to_string(n) + " points (at most " +
                                                   std::to_string(INT_MAX) + ")"));
        count = checkedMul(file, count, std::uint64_t(n), "the sample count");
    }
    if (dense && count > kMaxSamples)
        throw InputError(fileMessage(file, "declares " + std::to_string(count) + " samples (at most 2^40)"));
    for (int a = 0; a < 3; ++a) {
        const double s = spacing[std::size_t(a)], o = origin[std::size_t(a)];
        if (!std::isfinite(s) || !(s > 0))
            throw InputError(fileMessage(file, "spacing along " + axisName(a) + " is " + num(s) + " (must be positive and finite)"));
        if (s < kMinSpacing || s > kMaxCoordinate)
            throw InputError(fileMessage(file, "spacing along " + axisName(a) + " is " + num(s) + " (outside 1e-100 .. 1e100)"));
        if (!std::isfinite(o)) throw InputError(fileMessage(file, "origin along " + axisName(a) + " is " + num(o) + " (must be finite)"));
        const double far = o + s * double(dims[std::size_t(a)] - 1);
        if (std::abs(o) > kMaxCoordinate || !std::isfinite(far) || std::abs(far) > kMaxCoordinate)
            throw InputError(fileMessage(file, "coordinates along " + axisName(a) + " reach " + num(std::abs(o) > std::abs(far) ? o : far) +
                                                   " (at most 1e100 in magnitude)"));
    }
}

void checkGeometry(const std::string& file, const std::array<int, 3>& dims, const std::array<double, 3>& origin,
                   const std::array<double, 3>& spacing, bool dense) {
    checkGeometry(file, std::array<std::int64_t, 3>{dims[0], dims[1], dims[2]}, origin, spacing, dense);
}

bool parseInt64(const std::string& text, std::int64_t& out) {
    if (text.empty()) return false;
    std::size_t i = 0;
    bool neg = false;
    if (text[0] == '+' || text[0] == '-') neg = text[0] == '-', i = 1;
    if (i >= text.size()) return false;
    std::uint64_t v = 0;
    for (; i < text.size(); ++i) {
        const char c = text[i];
        if (c < '0' || c > '9') return false;
        if (__builtin_mul_overflow(v, 10u, &v) || __builtin_add_overflow(v, std::uint64_t(c - '0'), &v)) return false;
    }
    if (v > std::uint64_t(INT64_MAX) + (neg ? 1 : 0)) return false;
    out = neg ? std::int64_t(0 - v) : std::int64_t(v);
    return true;
}

bool parseDouble(const std::string& text, double& out) {
    if (text.empty() || std::isspace(static_cast<unsigned char>(text[0]))) return false;
    char* end = nullptr;
    errno = 0;
    out = std::strtod(text.c_str(), &end);
    return end == text.c_str() + text.size();
}

/// The attributes of the first tag named @p name in @p text (from @p from),
/// as written (no entity decoding); npos in @p at when there is none.
std::map<std::string, std::string> xmlTagAttributes(const std::string& path, const std::string& text, const std::string& name,
                                                 std::size_t from, std::size_t& at) {
    std::map<std::string, std::string> out;
    at = text.find("<" + name, from);
    while (at != std::string::npos) {
        const char next = at + name.size() + 1 < text.size() ? text[at + name.size() + 1] : '\0';
        if (next == ' ' || next == '>' || next == '/' || next == '\n' || next == '\t' || next == '\r') break;
        at = text.find("<" + name, at + 1);
    }
    if (at == std::string::npos) return out;
    const auto end = text.find('>', at);
    if (end == std::string::npos) throw InputError(fileMessage(path, "truncated: the <" + name + "> tag does not end"));
    std::size_t i = at + name.size() + 1;
    while (i < end) {
        while (i < end && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
        if (i >= end || text[i] == '/') break;
        const auto eq = text.find('=', i);
        if (eq == std::string::npos || eq > end) throw InputError(fileMessage(path, "bad attribute in the <" + name + "> tag"));
        std::string key = text.substr(i, eq - i);
        while (!key.empty() && std::isspace(static_cast<unsigned char>(key.back()))) key.pop_back();
        std::size_t q = eq + 1;
        while (q < end && std::isspace(static_cast<unsigned char>(text[q]))) ++q;
        if (q >= end || (text[q] != '"' && text[q] != '\'')) throw InputError(fileMessage(path, "bad attribute '" + key + "' in the <" + name + "> tag"));
        const auto close = text.find(text[q], q + 1);
        if (close == std::string::npos || close > end) throw InputError(fileMessage(path, "bad attribute '" + key + "' in the <" + name + "> tag"));
        out[key] = text.substr(q + 1, close - q - 1);
        i = close + 1;
    }
    return out;
}

}  // namespace wavamr::detail
