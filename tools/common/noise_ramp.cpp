// texgen noise's --ramp syntax (noise_ramp.h); moved from the library, which takes
// parsed stops only.
#include "common/noise_ramp.h"

#include <array>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <string>

namespace texkit_cli {
namespace {

using texkit::Error;
using texkit::ErrorCode;
using texkit::RampStop;
using texkit::Result;

std::string lower(std::string_view s) {
    std::string r(s);
    for (char& c : r) c = char(std::tolower((unsigned char)c));
    return r;
}

Error ramp_error(std::string_view text, const std::string& why) {
    return Error{
        ErrorCode::InvalidArgument,
        "--ramp '" + std::string(text) + "': " + why +
            " (expected e.g. 0:#000000,0.5:#ff8000,1:#ffffff or grey|terrain|fire)"};
}

bool parse_hex_colour(std::string_view s, std::array<float, 3>& rgb) {
    if (!s.empty() && s[0] == '#') s.remove_prefix(1);
    if (s.size() != 6) return false;
    for (int c = 0; c < 3; ++c) {
        int v = 0;
        for (int k = 0; k < 2; ++k) {
            const char ch = s[size_t(2 * c + k)];
            int d;
            if (ch >= '0' && ch <= '9')
                d = ch - '0';
            else if (ch >= 'a' && ch <= 'f')
                d = ch - 'a' + 10;
            else if (ch >= 'A' && ch <= 'F')
                d = ch - 'A' + 10;
            else
                return false;
            v = v * 16 + d;
        }
        rgb[size_t(c)] = float(v) / 255.0f;
    }
    return true;
}

}  // namespace

Result<std::vector<RampStop>> parse_ramp(std::string_view text) {
    const std::string name = lower(text);
    if (name == "grey" || name == "gray") return parse_ramp("0:#000000,1:#ffffff");
    if (name == "terrain")
        return parse_ramp(
            "0:#102a6b,0.45:#2f6fb5,0.5:#e0d49a,0.55:#3d8c3a,0.75:#6b5a3a,0.9:#8c8c8c,1:#"
            "ffffff");
    if (name == "fire") return parse_ramp("0:#000000,0.4:#8c1000,0.7:#ff8000,1:#ffffa0");

    std::vector<std::string_view> items;
    size_t start = 0;
    while (start <= text.size()) {
        const size_t comma = text.find(',', start);
        const size_t end = comma == std::string_view::npos ? text.size() : comma;
        items.push_back(text.substr(start, end - start));
        if (comma == std::string_view::npos) break;
        start = comma + 1;
    }
    if (items.size() < 2) return ramp_error(text, "needs at least two stops");
    std::vector<RampStop> stops;
    for (size_t k = 0; k < items.size(); ++k) {
        std::string_view item = items[k];
        RampStop stop;
        const size_t colon = item.find(':');
        std::string_view colour = item;
        if (colon != std::string_view::npos) {
            const std::string pos(item.substr(0, colon));
            char* endp = nullptr;
            stop.position = std::strtod(pos.c_str(), &endp);
            if (pos.empty() || *endp != '\0' || !std::isfinite(stop.position) ||
                stop.position < 0 || stop.position > 1)
                return ramp_error(text,
                                  "stop position '" + pos + "' is not a number in [0,1]");
            colour = item.substr(colon + 1);
        } else {
            stop.position = double(k) / double(items.size() - 1);  // evenly spaced
        }
        if (!parse_hex_colour(colour, stop.rgb))
            return ramp_error(text, std::string(colour).append(" is not a #rrggbb colour"));
        if (!stops.empty() && stop.position < stops.back().position)
            return ramp_error(text, "stop positions must increase");
        stops.push_back(stop);
    }
    return stops;
}

}  // namespace texkit_cli
