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

}  // namespace texkit::detail
