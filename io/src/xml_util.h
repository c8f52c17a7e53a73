#pragma once
// Internal: text for XML attribute values (the .pvd, .pvtu and HTG writers).

#include <string>

namespace wavamr::detail {

/// @p s with &, <, > and " replaced by their entities.
inline std::string xmlEscape(const std::string& s) {
    std::string o;
    o.reserve(s.size());
    for (char c : s) {
        switch (c) {
            case '&': o += "&amp;"; break;
            case '<': o += "&lt;"; break;
            case '>': o += "&gt;"; break;
            case '"': o += "&quot;"; break;
            default: o += c;
        }
    }
    return o;
}

}  // namespace wavamr::detail
