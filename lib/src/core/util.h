// Private helpers shared by lib/src files.
#pragma once

#include <cctype>
#include <string>
#include <string_view>

namespace texkit::detail {

inline std::string lower(std::string_view s) {
    std::string r(s);
    for (char& c : r) c = char(std::tolower((unsigned char)c));
    return r;
}

inline bool ends_with_ci(std::string_view s, std::string_view suffix) {
    return s.size() >= suffix.size() &&
           lower(s.substr(s.size() - suffix.size())) == lower(suffix);
}

// The first line of a (library's) message, without trailing spaces or CR: errors are
// one line.
inline std::string first_line(std::string s) {
    const auto nl = s.find('\n');
    if (nl != std::string::npos) s.resize(nl);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\r')) s.pop_back();
    return s;
}

}  // namespace texkit::detail
