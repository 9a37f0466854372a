// The bad-input catalogue's files (tests/badinput/catalogue.json), made by code rather
// than committed: valid bases come from OpenImageIO's writers, broken ones are written
// byte by byte or cut and patched from the valid ones. make_badinput_file(name, dir)
// writes the catalogue entry `name` into `dir` and returns its path ("" for an unknown
// name). Each generator states what the file declares; all are tiny (< 4 KiB), even
// the ones whose headers declare 10^6 x 10^6 pixels.
#pragma once

#include <OpenImageIO/deepdata.h>
#include <OpenImageIO/imageio.h>
#include <dlfcn.h>

#include <cstddef>
#include <cstdio>
// jpeglib.h needs FILE and size_t declared before it.
#include <jpeglib.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "texkit/core/image.h"
#include "texkit/io/io.h"

namespace texkit_badinput {

namespace OIIO = OIIO_NAMESPACE;
using Bytes = std::string;

inline Bytes slurp(const std::string& p) {
    std::ifstream f(p, std::ios::binary);
    return Bytes(std::istreambuf_iterator<char>(f), {});
}
inline bool spit(const std::string& p, const Bytes& b) {
    std::ofstream f(p, std::ios::binary | std::ios::trunc);
    f << b;
    return bool(f);
}

// The reference pattern of every valid base: 8 x 4 (a 2:1 lat-long for texconv),
// value(x, y, c) = ((x + 2y + 3c) mod 8) / 7, exactly representable in 8 bits after
// rounding (k * 255 / 7 rounds to a code that reads back within 0.5/255).
inline float pattern(int x, int y, int c) {
    return float((x + 2 * y + 3 * c) % 8) / 7.f;
}
inline constexpr int kW = 8, kH = 4;

inline bool write_oiio(const std::string& path, int w, int h, int nch, OIIO::TypeDesc type,
                       const std::function<float(int, int, int)>& value,
                       const std::function<void(OIIO::ImageSpec&)>& tweak = {}) {
    auto out = OIIO::ImageOutput::create(path);
    if (!out) return false;
    OIIO::ImageSpec spec(w, h, nch, type);
    if (tweak) tweak(spec);
    if (!out->open(path, spec)) return false;
    std::vector<float> px(size_t(w) * h * nch);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < nch; ++c)
                px[(size_t(y) * w + x) * nch + c] = value(x, y, c);
    return out->write_image(OIIO::TypeDesc::FLOAT, px.data()) && out->close();
}
inline bool write_base(const std::string& path, int nch = 3,
                       OIIO::TypeDesc type = OIIO::TypeDesc::UINT8) {
    return write_oiio(path, kW, kH, nch, type, pattern);
}

// PNG chunk with its CRC (zlib's crc32 through OIIO would be a dependency; the table
// CRC is short).
inline uint32_t crc32(const Bytes& b) {
    uint32_t c = 0xffffffffu;
    for (unsigned char ch : b) {
        c ^= ch;
        for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
    }
    return c ^ 0xffffffffu;
}
inline Bytes be32(uint32_t v) {
    return Bytes{char(v >> 24), char(v >> 16), char(v >> 8), char(v)};
}
inline Bytes le16(uint16_t v) {
    return Bytes{char(v), char(v >> 8)};
}
inline Bytes le32(uint32_t v) {
    return Bytes{char(v), char(v >> 8), char(v >> 16), char(v >> 24)};
}
inline Bytes png_chunk(const char* type, const Bytes& data) {
    const Bytes td = Bytes(type, 4) + data;
    return be32(uint32_t(data.size())) + td + be32(crc32(td));
}
// zlib stream of stored (uncompressed) deflate blocks: no zlib needed to write PNGs.
inline Bytes zlib_stored(const Bytes& raw) {
    Bytes z = "\x78\x01";
    size_t pos = 0;
    do {
        const size_t n = std::min<size_t>(65535, raw.size() - pos);
        const bool last = pos + n == raw.size();
        z += char(last ? 1 : 0);
        z += le16(uint16_t(n)) + le16(uint16_t(~n));
        z += raw.substr(pos, n);
        pos += n;
    } while (pos < raw.size());
    uint32_t a = 1, b = 0;  // Adler-32
    for (unsigned char ch : raw) {
        a = (a + ch) % 65521;
        b = (b + a) % 65521;
    }
    return z + be32((b << 16) | a);
}
inline Bytes png_file(uint32_t w, uint32_t h, int depth, int colour, int interlace,
                      const Bytes& raw_scanlines, const Bytes& plte = {}) {
    Bytes ihdr = be32(w) + be32(h);
    ihdr += char(depth);
    ihdr += char(colour);
    ihdr += char(0);
    ihdr += char(0);
    ihdr += char(interlace);
    Bytes f = "\x89PNG\r\n\x1a\n";
    f += png_chunk("IHDR", ihdr);
    if (!plte.empty()) f += png_chunk("PLTE", plte);
    f += png_chunk("IDAT", zlib_stored(raw_scanlines));
    f += png_chunk("IEND", "");
    return f;
}

// Palette PNG, 8 x 4, 2-bit indices into {red, green, blue, white}: pixel (x, y) has
// index (x + y) % 4.
inline const unsigned char kPalette[4][3] = {
    {255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {255, 255, 255}};
inline Bytes palette_png() {
    Bytes raw;
    for (int y = 0; y < kH; ++y) {
        raw += char(0);  // filter: none
        for (int x0 = 0; x0 < kW; x0 += 4) {
            unsigned byte = 0;
            for (int k = 0; k < 4; ++k) byte = (byte << 2) | unsigned((x0 + k + y) % 4);
            raw += char(byte);
        }
    }
    Bytes plte;
    for (auto& p : kPalette) plte += Bytes(reinterpret_cast<const char*>(p), 3);
    return png_file(kW, kH, 2, 3, 0, raw, plte);
}

// Adam7-interlaced RGB8 PNG, 8 x 4, of the reference pattern (the seven passes' pixels
// written by hand).
inline Bytes interlaced_png() {
    const int passes[7][4] = {{0, 0, 8, 8}, {4, 0, 8, 8}, {0, 4, 4, 8}, {2, 0, 4, 4},
                              {0, 2, 2, 4}, {1, 0, 2, 2}, {0, 1, 1, 2}};
    Bytes raw;
    for (auto& p : passes) {
        std::vector<int> xs, ys;
        for (int x = p[0]; x < kW; x += p[2]) xs.push_back(x);
        for (int y = p[1]; y < kH; y += p[3]) ys.push_back(y);
        if (xs.empty() || ys.empty()) continue;
        for (int y : ys) {
            raw += char(0);
            for (int x : xs)
                for (int c = 0; c < 3; ++c)
                    raw += char(int(std::lround(pattern(x, y, c) * 255.f)));
        }
    }
    return png_file(kW, kH, 8, 2, 1, raw);
}

// Minimal little-endian baseline TIFF: one strip, uncompressed, 8-bit samples.
inline Bytes tiff_file(uint32_t w, uint32_t h, uint16_t spp, uint16_t photometric,
                       const Bytes& pixels) {
    struct Entry {
        uint16_t tag, type;
        uint32_t count, value;
    };
    const uint32_t data_off = 8;
    const uint32_t ifd_off = data_off + uint32_t(pixels.size() + (pixels.size() & 1));
    std::vector<Entry> e = {
        {256, 4, 1, w},   {257, 4, 1, h},           {258, 3, 1, 8},
        {259, 3, 1, 1},   {262, 3, 1, photometric}, {273, 4, 1, data_off},
        {277, 3, 1, spp}, {278, 4, 1, h},           {279, 4, 1, uint32_t(pixels.size())}};
    Bytes f = "II*";
    f += char(0);
    f += le32(ifd_off);
    f += pixels;
    if (pixels.size() & 1) f += char(0);
    f += le16(uint16_t(e.size()));
    for (auto& x : e) {
        f += le16(x.tag) + le16(x.type) + le32(x.count);
        f += x.type == 3 ? le16(uint16_t(x.value)) + le16(0) : le32(x.value);
    }
    f += le32(0);
    return f;
}

// Overwrites the four ints of an OpenEXR box2i attribute (dataWindow/displayWindow).
inline bool patch_exr_box(Bytes& f, const char* name, int x0, int y0, int x1, int y1) {
    const Bytes key = Bytes(name) + Bytes("\0box2i\0", 7) + le32(16);
    const size_t at = f.find(key);
    if (at == Bytes::npos) return false;
    f.replace(
        at + key.size(), 16,
        le32(uint32_t(x0)) + le32(uint32_t(y0)) + le32(uint32_t(x1)) + le32(uint32_t(y1)));
    return true;
}

// CMYK JPEG through libjpeg (dlopen: OIIO cannot write one). C = x/8, M = y/4, Y = 0.5,
// K = 0 ... as Adobe-style inverted CMYK is what Photoshop writes and what OIIO/libjpeg
// read back; values here are the stored bytes.
inline bool write_cmyk_jpeg(const std::string& path) {
    void* lib = dlopen("libjpeg.so.62", RTLD_NOW | RTLD_LOCAL);
    if (!lib) return false;
    auto sym = [&](const char* n) { return dlsym(lib, n); };
    auto std_error = (jpeg_error_mgr * (*)(jpeg_error_mgr*)) sym("jpeg_std_error");
    auto create = (void (*)(j_compress_ptr, int, size_t))sym("jpeg_CreateCompress");
    auto dest = (void (*)(j_compress_ptr, FILE*))sym("jpeg_stdio_dest");
    auto defaults = (void (*)(j_compress_ptr))sym("jpeg_set_defaults");
    auto start = (void (*)(j_compress_ptr, boolean))sym("jpeg_start_compress");
    auto write =
        (JDIMENSION(*)(j_compress_ptr, JSAMPARRAY, JDIMENSION))sym("jpeg_write_scanlines");
    auto finish = (void (*)(j_compress_ptr))sym("jpeg_finish_compress");
    auto destroy = (void (*)(j_compress_ptr))sym("jpeg_destroy_compress");
    if (!std_error || !create || !dest || !defaults || !start || !write || !finish ||
        !destroy)
        return false;
    FILE* fp = std::fopen(path.c_str(), "wb");
    if (!fp) return false;
    jpeg_compress_struct cinfo{};
    jpeg_error_mgr jerr{};
    cinfo.err = std_error(&jerr);
    create(&cinfo, JPEG_LIB_VERSION, sizeof(cinfo));
    dest(&cinfo, fp);
    cinfo.image_width = kW;
    cinfo.image_height = kH;
    cinfo.input_components = 4;
    cinfo.in_color_space = JCS_CMYK;
    defaults(&cinfo);
    start(&cinfo, TRUE);
    std::vector<unsigned char> row(kW * 4);
    for (int y = 0; y < kH; ++y) {
        for (int x = 0; x < kW; ++x) {
            row[size_t(x) * 4 + 0] = (unsigned char)(255 - 32 * x);
            row[size_t(x) * 4 + 1] = (unsigned char)(255 - 64 * y);
            row[size_t(x) * 4 + 2] = 128;
            row[size_t(x) * 4 + 3] = 255;
        }
        JSAMPROW r = row.data();
        write(&cinfo, &r, 1);
    }
    finish(&cinfo);
    destroy(&cinfo);
    std::fclose(fp);
    return true;
}

inline bool write_deep_exr(const std::string& path) {
    auto out = OIIO::ImageOutput::create(path);
    if (!out) return false;
    OIIO::ImageSpec spec(4, 2, 2, OIIO::TypeDesc::FLOAT);
    spec.channelnames = {"A", "Z"};
    spec.z_channel = 1;
    spec.alpha_channel = 0;
    spec.deep = true;
    if (!out->open(path, spec)) return false;
    OIIO::DeepData dd(spec);
    for (int p = 0; p < 8; ++p) dd.set_samples(p, p % 3);
    for (int p = 0; p < 8; ++p)
        for (int s = 0; s < int(dd.samples(p)); ++s) {
            dd.set_deep_value(p, 0, s, 0.5f);
            dd.set_deep_value(p, 1, s, float(s + 1));
        }
    return out->write_deep_image(dd) && out->close();
}

// Two-part OpenEXR: part 0 is the 8 x 4 reference pattern, part 1 a 4 x 2 constant 0.25
// named "second". (OpenEXR requires every part to share the display window.)
inline bool write_multipart_exr(const std::string& path) {
    auto out = OIIO::ImageOutput::create(path);
    if (!out || !out->supports("multiimage")) return false;
    OIIO::ImageSpec specs[2] = {OIIO::ImageSpec(kW, kH, 3, OIIO::TypeDesc::HALF),
                                OIIO::ImageSpec(4, 2, 3, OIIO::TypeDesc::HALF)};
    specs[1].full_width = kW;
    specs[1].full_height = kH;
    specs[0].attribute("name", "first");
    specs[1].attribute("name", "second");
    if (!out->open(path, 2, specs)) return false;
    std::vector<float> a(size_t(kW) * kH * 3), b(4 * 2 * 3, 0.25f);
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x)
            for (int c = 0; c < 3; ++c) a[(size_t(y) * kW + x) * 3 + c] = pattern(x, y, c);
    if (!out->write_image(OIIO::TypeDesc::FLOAT, a.data())) return false;
    if (!out->open(path, specs[1], OIIO::ImageOutput::AppendSubimage)) return false;
    return out->write_image(OIIO::TypeDesc::FLOAT, b.data()) && out->close();
}

// Writes catalogue file `name` into dir; "" when the name is unknown or writing failed.
inline std::string make_badinput_file(const std::string& name, const std::string& dir) {
    const std::string p = dir + "/" + name;
    const std::string base = dir + "/.base-" + name;
    auto from_base = [&](const std::string& ext, int nch, OIIO::TypeDesc t,
                         const std::function<Bytes(Bytes)>& edit) -> bool {
        const std::string b = base + ext;
        if (!write_base(b, nch, t)) return false;
        const Bytes bytes = slurp(b);
        std::remove(b.c_str());
        return spit(p, edit(bytes));
    };
    auto cut = [](double frac) {
        return [frac](Bytes b) { return b.substr(0, size_t(double(b.size()) * frac)); };
    };
    const OIIO::TypeDesc U8 = OIIO::TypeDesc::UINT8, HALF = OIIO::TypeDesc::HALF;
    bool ok = false;
    if (name == "zero_length.png")
        ok = spit(p, "");
    else if (name == "zero_length.exr")
        ok = spit(p, "");
    else if (name == "wrong_magic.png")  // a GIF header under a .png name, then junk
        ok = spit(p, "GIF89a\x08\x00\x04\x00" + Bytes(64, '\x55'));
    else if (name == "text_as.exr")
        ok = spit(p, "this is a text file, not an image\n");
    else if (name == "truncated_header.png")
        ok = from_base(".png", 3, U8, [](Bytes b) {
            return b.substr(0, 20);  // the signature and part of IHDR
        });
    else if (name == "truncated_pixels.png")
        ok = from_base(".png", 3, U8, cut(0.6));
    else if (name == "truncated.exr")
        ok = from_base(".exr", 3, HALF, cut(0.7));
    else if (name == "truncated.tif")
        ok = from_base(".tif", 3, U8, cut(0.5));
    else if (name == "truncated.jpg")
        ok = from_base(".jpg", 3, U8, cut(0.3));
    else if (name == "bad_crc.png")
        ok = from_base(".png", 3, U8, [](Bytes b) {
            if (b.size() > 29)
                b.replace(29, 1, 1, char(b[29] ^ 0x5a));  // a byte of the IHDR CRC
            return b;
        });
    else if (name == "bomb.png")  // IHDR says 10^6 x 10^6 RGB8; a few bytes follow
        ok = spit(p, png_file(1000000, 1000000, 8, 2, 0, Bytes(16, '\0')));
    else if (name == "bomb.tif")
        ok = spit(p, tiff_file(1000000, 1000000, 3, 2, Bytes(48, '\x40')));
    else if (name == "bomb.exr")
        ok = from_base(".exr", 3, HALF, [](Bytes b) {
            patch_exr_box(b, "dataWindow", 0, 0, 999999, 999999);
            patch_exr_box(b, "displayWindow", 0, 0, 999999, 999999);
            return b;
        });
    else if (name == "bomb.ppm")
        ok = spit(p, "P6\n1000000 1000000\n255\n" + Bytes(64, 'x'));
    else if (name == "bomb.hdr")
        ok = spit(p, "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 1000000 +X 1000000\n" +
                         Bytes(64, '\x80'));
    else if (name == "negative_width.ppm")
        ok = spit(p, "P6\n-8 4\n255\n" + Bytes(96, 'x'));
    else if (name == "negative_width.bmp") {
        // BITMAPINFOHEADER with width -8 (a negative *height* is legal: top-down rows).
        Bytes px(size_t(8) * 4 * 3, '\x7f');
        Bytes f = "BM" + le32(uint32_t(54 + px.size())) + le32(0) + le32(54);
        f += le32(40) + le32(uint32_t(-8)) + le32(4) + le16(1) + le16(24) + le32(0) +
             le32(uint32_t(px.size())) + le32(2835) + le32(2835) + le32(0) + le32(0);
        ok = spit(p, f + px);
    } else if (name == "inverted_window.exr")
        ok = from_base(".exr", 3, HALF, [](Bytes b) {
            patch_exr_box(b, "dataWindow", 0, 0, -5, -5);  // max < min: negative size
            return b;
        });
    else if (name == "zero_size.ppm")
        ok = spit(p, "P6\n0 0\n255\n");
    else if (name == "zero_channels.tif")
        ok = spit(p, tiff_file(kW, kH, 0, 2, Bytes(size_t(kW) * kH * 3, '\x40')));
    else if (name == "many_channels.tif")  // 100 samples per pixel: over the 64 limit
        ok = spit(p, tiff_file(2, 2, 100, 1, Bytes(400, '\x40')));
    else if (name == "sixteen_channels.exr")
        ok = write_oiio(p, kW, kH, 16, HALF, pattern);
    else if (name == "nan_inf.exr")
        ok = write_oiio(p, kW, kH, 3, OIIO::TypeDesc::FLOAT, [](int x, int y, int c) {
            if (x == 3 && y == 1 && c == 0) return std::numeric_limits<float>::quiet_NaN();
            if (x == 6 && y == 2 && c == 2) return std::numeric_limits<float>::infinity();
            return pattern(x, y, c);
        });
    else if (name == "interlaced.png")
        ok = spit(p, interlaced_png());
    else if (name == "palette.png")
        ok = spit(p, palette_png());
    else if (name == "grey_alpha16.png")
        ok = write_oiio(p, kW, kH, 2, OIIO::TypeDesc::UINT16, pattern,
                        [](OIIO::ImageSpec& s) {
                            s.channelnames = {"Y", "A"};
                            s.alpha_channel = 1;
                        });
    else if (name == "cmyk.jpg")
        ok = write_cmyk_jpeg(p);
    else if (name == "multipart.exr")
        ok = write_multipart_exr(p);
    else if (name == "deep.exr")
        ok = write_deep_exr(p);
    else if (name == "one_pixel.png")
        ok = write_oiio(p, 1, 1, 3, U8, pattern);
    else if (name == "fake_sat.exr")  // claims to be a texkit SAT, has no SAT attributes
        ok = write_oiio(p, kW, kH, 3, HALF, pattern,
                        [](OIIO::ImageSpec& s) { s.attribute("texkit:kind", "sat"); });
    return ok ? p : std::string();
}

}  // namespace texkit_badinput
