#include "texkit/core/wrap.h"

#include <string>

#include "core/util.h"

namespace texkit {

std::optional<WrapMode> parse_wrap_mode(std::string_view name) {
    const std::string n = detail::lower(name);
    if (n == "black") return WrapMode::Black;
    if (n == "clamp") return WrapMode::Clamp;
    if (n == "repeat" || n == "periodic" || n == "wrap") return WrapMode::Repeat;
    if (n == "mirror") return WrapMode::Mirror;
    return std::nullopt;
}

std::string_view to_string(WrapMode mode) {
    switch (mode) {
    case WrapMode::Black: return "black";
    case WrapMode::Clamp: return "clamp";
    case WrapMode::Repeat: return "repeat";
    case WrapMode::Mirror: return "mirror";
    }
    return "clamp";
}

std::string_view to_oiio_name(WrapMode mode) {
    return mode == WrapMode::Repeat ? "periodic" : to_string(mode);
}

}  // namespace texkit
