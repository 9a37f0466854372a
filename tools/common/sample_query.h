// tools/common/sample_query.h: the text forms of texsample's lookups (docs/sampling.md),
// kept in the library so they can be fuzzed and reused.
//
// A number list is numbers separated by commas and/or whitespace ("0.5,0.25" or
// "0.5 0.25"), each a complete strtod token (so "nan", "inf" and hex floats are
// accepted: the sampler gives a finite, documented result for them). A query line is
// "U V" or "U V DUDX DVDX DUDY DVDY"; blank lines and lines whose first non-blank
// character is '#' are skipped. Pure functions, no allocation beyond the output.
#pragma once

#include <cstddef>
#include <string_view>
#include <vector>

#include "texkit/sample/sampler.h"

namespace texkit {

// Exactly n numbers into *out (cleared first). False on any other count or a token
// that is not a number.
bool parse_number_list(std::string_view text, size_t n, std::vector<double>* out);

struct SampleQuery {
    double u = 0, v = 0;
    Footprint fp;  // all zero for a "U V" line
};
enum class QueryLine { Query, Skip, Malformed };
// One line of a query file (trailing '\r' allowed). *q is set only for Query.
QueryLine parse_query_line(std::string_view line, SampleQuery* q);

}  // namespace texkit
