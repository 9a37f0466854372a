#include "common/sample_query.h"

#include <cstdlib>
#include <string>

namespace texkit {

bool parse_number_list(std::string_view text, size_t n, std::vector<double>* out) {
    out->clear();
    std::string tok;
    auto flush = [&]() {
        if (tok.empty()) return true;
        char* end = nullptr;
        const double d = std::strtod(tok.c_str(), &end);
        // The whole token (an embedded NUL byte makes it malformed).
        const bool ok = end != tok.c_str() && end == tok.c_str() + tok.size();
        tok.clear();
        if (!ok || out->size() == n) return false;  // not a number, or too many
        out->push_back(d);
        return true;
    };
    for (char c : text) {
        if (c == ',' || c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' ||
            c == '\f') {
            if (!flush()) return false;
        } else {
            tok += c;
        }
    }
    return flush() && out->size() == n;
}

QueryLine parse_query_line(std::string_view line, SampleQuery* q) {
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string_view::npos || line[first] == '#') return QueryLine::Skip;
    std::vector<double> n;
    if (!parse_number_list(line, 2, &n) && !parse_number_list(line, 6, &n))
        return QueryLine::Malformed;
    q->u = n[0];
    q->v = n[1];
    q->fp = n.size() == 6 ? Footprint{n[2], n[3], n[4], n[5]} : Footprint{};
    return QueryLine::Query;
}

}  // namespace texkit
