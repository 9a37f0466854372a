// Built-in transfer functions are evaluated here in double precision; named spaces of
// an $OCIO config go through io/ocio_color.cpp. A conversion A -> B is
// to_linear(A) then from_linear(B), each either built-in or OCIO.
#include "texkit/core/color.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <mutex>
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

namespace {
// texkit's 8-bit writers' rounding of one float (tiff_tile_writer.cpp, OIIO's rule).
inline int round_8bit(float v) {
    const float s = std::clamp(v, 0.f, 1.f) * 255.f + 0.5f;
    return s == s ? int(s) : 0;  // NaN -> 0
}

// code(x) = round_8bit(float(encode(decode(x)))) for a per-channel conversion, exactly,
// without evaluating it: the conversion is non-decreasing (sRGB, gamma and identity
// curves are), so code(x) is a step function of x and is found from the 255 smallest
// floats at which it steps up. For x in (0, 1) the bucket of x's top 16 bits gives the
// code at the bucket's start (a step in y of 1/255 is wider than a bucket, 1/128 of an
// octave, except where the curve is steeper than 255/128 per octave: the scan below
// then passes more than one threshold, still exactly). The curves are odd (negative
// values map to values <= 0: code 0) and reach 1 at 1.
class Encode8 {
public:
    template <class F>
    explicit Encode8(F&& convert) {
        auto code = [&](uint32_t bits) {
            return round_8bit(float(convert(double(std::bit_cast<float>(bits)))));
        };
        m_low = code(0);
        m_high = code(kOne);
        for (int k = 0; k <= m_low; ++k) m_thr[k] = 0;
        for (int k = m_low + 1; k <= 255; ++k) {
            // The smallest bit pattern in (0, 1] whose code is >= k (kOne if none).
            uint32_t lo = 0, hi = kOne;
            while (hi - lo > 1) {
                const uint32_t mid = lo + (hi - lo) / 2;
                (code(mid) >= k ? hi : lo) = mid;
            }
            m_thr[k] = hi;
        }
        m_thr[256] = UINT32_MAX;
        for (uint32_t b = 0; b < kBuckets; ++b) {
            int k = m_low;
            while (k < 255 && m_thr[k + 1] <= (b << 16)) ++k;
            m_bucket[b] = uint8_t(k);
        }
    }
    int code(float x) const {
        if (!(x > 0.f)) return x == x ? m_low : 0;  // (NaN -> 0, as the writers do)
        const uint32_t bits = std::bit_cast<uint32_t>(x);
        if (bits >= kOne) return m_high;
        int k = m_bucket[bits >> 16];
        while (bits >= m_thr[k + 1]) ++k;
        return k;
    }

private:
    static constexpr uint32_t kOne = 0x3F800000u;  // 1.0f
    static constexpr uint32_t kBuckets = kOne >> 16;
    int m_low = 0, m_high = 255;
    uint32_t m_thr[257];  // m_thr[k]: smallest bits with code >= k (k = 1..255)
    uint8_t m_bucket[kBuckets];
};

// k / 255 for every 8-bit code k.
const std::array<float, 256> kCodeValue = [] {
    std::array<float, 256> t{};
    for (int k = 0; k < 256; ++k) t[size_t(k)] = float(k) / 255.f;
    return t;
}();
}  // namespace

struct ColorConverter::Impl {
    std::string from, to;
    Side in, out;  // in: to linear; out: from linear
    bool identity = true;
    std::once_flag encode8_once;  // apply_8bit's table, made on its first call
    std::unique_ptr<Encode8> encode8;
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

void ColorConverter::apply_8bit(ImageView image, int color_channels,
                                const Executor& exec) const {
    Impl& m = *m_impl;
    if (color_channels <= 0) return;
    const bool ocio = m.in.curve == Curve::Ocio || m.out.curve == Curve::Ocio;
    if (!ocio)
        std::call_once(m.encode8_once, [&m] {
            m.encode8 = std::make_unique<Encode8>(
                [&m](double v) { return m.identity ? v : encode(m.out, decode(m.in, v)); });
        });
    const int cc = color_channels >= 3 ? 3 : 1;
    exec.parallel_for(0, size_t(image.height), Executor::row_grain(size_t(image.width)),
                      [&](size_t y0, size_t y1) {
                          for (size_t y = y0; y < y1; ++y) {
                              float* r = image.row(int(y));
                              const size_t w = size_t(image.width);
                              if (ocio) apply(r, w, image.channels, color_channels);
                              for (size_t x = 0; x < w; ++x)
                                  for (int c = 0; c < cc; ++c) {
                                      float& v = r[x * size_t(image.channels) + size_t(c)];
                                      const int k =
                                          ocio ? round_8bit(v) : m.encode8->code(v);
                                      v = kCodeValue[k];
                                  }
                          }
                      });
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
