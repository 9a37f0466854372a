// Built-in transfer functions are evaluated here in double precision; named spaces of
// an $OCIO config go through io/ocio_color.cpp. A conversion A -> B is
// to_linear(A) then from_linear(B), each either built-in or OCIO.
#include "texkit/core/color.h"

#include <cmath>
#include <cstdlib>
#include <string>

#include "core/util.h"
#include "io/ocio_bridge.h"

namespace texkit {

std::string canonical_colorspace(std::string_view name) {
    const std::string n = detail::lower(name);
    if (n.empty()) return {};
    if (n == "linear" || n == "lin" || n == "scene_linear" || n == "lin_rec709" ||
        n == "linear rec.709 (srgb)" || n == "lin_srgb")
        return "linear";
    if (n == "srgb" || n == "srgb_texture" || n == "srgb - texture" || n == "srgb_tx")
        return "srgb";
    if (n == "data" || n == "raw" || n == "non-color" || n == "none") return "data";
    if (n.rfind("gamma", 0) == 0) {
        const char* s = n.c_str() + 5;
        char* end = nullptr;
        const double g = std::strtod(s, &end);
        if (end != s && *end == 0 && g > 0) return n;
    }
    return std::string(name);
}

bool is_data_colorspace(std::string_view name) {
    return canonical_colorspace(name) == "data";
}

double srgb_to_linear(double v) {
    const double a = std::fabs(v);
    const double r = a <= 0.04045 ? a / 12.92 : std::pow((a + 0.055) / 1.055, 2.4);
    return v < 0 ? -r : r;
}

double linear_to_srgb(double v) {
    const double a = std::fabs(v);
    const double r = a <= 0.0031308 ? a * 12.92 : 1.055 * std::pow(a, 1 / 2.4) - 0.055;
    return v < 0 ? -r : r;
}

int color_channel_count(int channels, int alpha_channel) {
    if (channels >= 3 && alpha_channel != 0 && alpha_channel != 1 && alpha_channel != 2)
        return 3;
    return channels >= 1 && alpha_channel != 0 ? 1 : 0;
}

namespace {
enum class Curve { Identity, Srgb, Gamma, Ocio };

// One side of a conversion: decode to linear or encode from linear.
struct Side {
    Curve curve = Curve::Identity;
    double gamma = 1;
    std::shared_ptr<const detail::OcioProcessor> ocio;
};

bool builtin(const std::string& c) {
    return c == "linear" || c == "srgb" || c == "data" || c.rfind("gamma", 0) == 0;
}

Side builtin_side(const std::string& c) {
    Side s;
    if (c == "srgb") s.curve = Curve::Srgb;
    if (c.rfind("gamma", 0) == 0) {
        s.curve = Curve::Gamma;
        s.gamma = std::strtod(c.c_str() + 5, nullptr);
    }
    return s;
}

inline double decode(const Side& s, double v) {
    switch (s.curve) {
    case Curve::Srgb: return srgb_to_linear(v);
    case Curve::Gamma: return v < 0 ? -std::pow(-v, s.gamma) : std::pow(v, s.gamma);
    default: return v;
    }
}
inline double encode(const Side& s, double v) {
    switch (s.curve) {
    case Curve::Srgb: return linear_to_srgb(v);
    case Curve::Gamma: return v < 0 ? -std::pow(-v, 1 / s.gamma) : std::pow(v, 1 / s.gamma);
    default: return v;
    }
}
}  // namespace

struct ColorConverter::Impl {
    std::string from, to;
    Side in, out;  // in: to linear; out: from linear
    bool identity = true;
};

ColorConverter::ColorConverter() : m_impl(std::make_unique<Impl>()) {}
ColorConverter::~ColorConverter() = default;
ColorConverter::ColorConverter(ColorConverter&&) noexcept = default;
ColorConverter& ColorConverter::operator=(ColorConverter&&) noexcept = default;

Result<ColorConverter> ColorConverter::create(std::string_view from_name,
                                              std::string_view to_name) {
    ColorConverter cc;
    Impl& m = *cc.m_impl;
    m.from = canonical_colorspace(from_name);
    m.to = canonical_colorspace(to_name);
    if (m.from.empty()) m.from = "linear";
    if (m.to.empty()) m.to = "linear";
    // Data is never converted, and a space converted to itself is the identity.
    if (m.from == "data" || m.to == "data" || m.from == m.to) return cc;
    m.identity = false;
    if (!builtin(m.from) && !builtin(m.to)) {
        auto p = detail::make_ocio_processor(m.from, m.to);
        if (!p) return p.error();
        m.in.curve = Curve::Ocio;
        m.in.ocio = p.value();
        return cc;
    }
    if (builtin(m.from)) {
        m.in = builtin_side(m.from);
    } else {
        auto p = detail::make_ocio_processor(m.from, "linear");
        if (!p) return p.error();
        m.in.curve = Curve::Ocio;
        m.in.ocio = p.value();
    }
    if (builtin(m.to)) {
        m.out = builtin_side(m.to);
    } else {
        auto p = detail::make_ocio_processor("linear", m.to);
        if (!p) return p.error();
        m.out.curve = Curve::Ocio;
        m.out.ocio = p.value();
    }
    return cc;
}

bool ColorConverter::is_identity() const {
    return m_impl->identity;
}
const std::string& ColorConverter::from() const {
    return m_impl->from;
}
const std::string& ColorConverter::to() const {
    return m_impl->to;
}

std::vector<float> ColorConverter::table(int levels) const {
    const Impl& m = *m_impl;
    if (m.in.curve == Curve::Ocio || m.out.curve == Curve::Ocio || levels < 2) return {};
    std::vector<float> t(static_cast<size_t>(levels));
    for (int i = 0; i < levels; ++i) {
        const double v = double(i) / double(levels - 1);
        t[size_t(i)] = m.identity ? float(v) : float(encode(m.out, decode(m.in, v)));
    }
    return t;
}

void ColorConverter::apply(float* pixels, size_t count, int channels,
                           int color_channels) const {
    const Impl& m = *m_impl;
    if (m.identity || color_channels <= 0) return;
    if (m.in.curve == Curve::Ocio || m.out.curve == Curve::Ocio) {
        if (color_channels >= 3) {
            if (m.in.curve == Curve::Ocio) {
                detail::ocio_apply_rgb(*m.in.ocio, pixels, count, channels);
            } else {
                for (size_t i = 0; i < count; ++i)
                    for (int c = 0; c < 3; ++c) {
                        float& v = pixels[i * size_t(channels) + size_t(c)];
                        v = float(decode(m.in, v));
                    }
            }
            if (m.out.curve == Curve::Ocio) {
                detail::ocio_apply_rgb(*m.out.ocio, pixels, count, channels);
            } else if (m.in.curve == Curve::Ocio && m.out.curve != Curve::Identity) {
                for (size_t i = 0; i < count; ++i)
                    for (int c = 0; c < 3; ++c) {
                        float& v = pixels[i * size_t(channels) + size_t(c)];
                        v = float(encode(m.out, v));
                    }
            }
        } else {
            // Grey through an RGB processor: replicate, convert, take the first channel.
            for (size_t i = 0; i < count; ++i) {
                float rgb[3];
                float& v = pixels[i * size_t(channels)];
                rgb[0] = rgb[1] = rgb[2] = v;
                if (m.in.curve == Curve::Ocio)
                    detail::ocio_apply_rgb(*m.in.ocio, rgb, 1, 3);
                else
                    for (float& x : rgb) x = float(decode(m.in, x));
                if (m.out.curve == Curve::Ocio)
                    detail::ocio_apply_rgb(*m.out.ocio, rgb, 1, 3);
                else if (m.in.curve == Curve::Ocio)
                    for (float& x : rgb) x = float(encode(m.out, x));
                v = rgb[0];
            }
        }
        return;
    }
    const int cc = color_channels >= 3 ? 3 : 1;
    for (size_t i = 0; i < count; ++i) {
        float* p = pixels + i * size_t(channels);
        for (int c = 0; c < cc; ++c) p[c] = float(encode(m.out, decode(m.in, p[c])));
    }
}

void ColorConverter::apply(ImageView image, int color_channels,
                           const Executor& exec) const {
    if (is_identity() || color_channels <= 0) return;
    exec.parallel_for(0, size_t(image.height), Executor::row_grain(size_t(image.width)),
                      [&](size_t y0, size_t y1) {
                          for (size_t y = y0; y < y1; ++y)
                              apply(image.row(int(y)), size_t(image.width), image.channels,
                                    color_channels);
                      });
}

}  // namespace texkit
