// The deflate codec stage (see deflate.h).
#include "io/deflate.h"

#include <libdeflate.h>

#include <bit>
#include <cstring>
#include <memory>
#include <new>

namespace texkit::detail {
namespace {

// The predictors and the EXR/TIFF sample layouts below assume a little-endian host.
static_assert(std::endian::native == std::endian::little);

struct CompressorDeleter {
    void operator()(libdeflate_compressor* c) const { libdeflate_free_compressor(c); }
};

// One compressor per thread and level (allocating one costs ~0.5 MiB and a few us).
libdeflate_compressor* thread_compressor(int level) {
    thread_local std::unique_ptr<libdeflate_compressor, CompressorDeleter> c;
    thread_local int c_level = -1;
    if (!c || c_level != level) {
        c.reset(libdeflate_alloc_compressor(level));
        if (!c) throw std::bad_alloc();
        c_level = level;
    }
    return c.get();
}

struct DecompressorDeleter {
    void operator()(libdeflate_decompressor* d) const { libdeflate_free_decompressor(d); }
};

libdeflate_decompressor* thread_decompressor() {
    thread_local std::unique_ptr<libdeflate_decompressor, DecompressorDeleter> d(
        libdeflate_alloc_decompressor());
    if (!d) throw std::bad_alloc();
    return d.get();
}

}  // namespace

void zlib_compress(const uint8_t* data, size_t n, int level, std::vector<uint8_t>& out) {
    libdeflate_compressor* c = thread_compressor(level);
    out.resize(libdeflate_zlib_compress_bound(c, n));
    const size_t got = libdeflate_zlib_compress(c, data, n, out.data(), out.size());
    if (got == 0) throw std::bad_alloc();  // cannot happen: the bound always fits
    out.resize(got);
}

void exr_zip_pack(const uint8_t* raw, size_t n, int level, std::vector<uint8_t>& out,
                  std::vector<uint8_t>& scratch) {
    scratch.resize(n);
    // Even-indexed bytes to the first half, odd-indexed to the second.
    uint8_t* t1 = scratch.data();
    uint8_t* t2 = scratch.data() + (n + 1) / 2;
    for (size_t i = 0; i + 1 < n; i += 2) {
        *t1++ = raw[i];
        *t2++ = raw[i + 1];
    }
    if (n % 2) *t1 = raw[n - 1];
    // Predictor: d[i] = t[i] - t[i-1] + 128 (mod 256), from the end so t[i-1] is intact.
    for (size_t i = n; i-- > 1;)
        scratch[i] = uint8_t(int(scratch[i]) - int(scratch[i - 1]) + 128);
    zlib_compress(scratch.data(), n, level, out);
    if (out.size() >= n) out.assign(raw, raw + n);
}

void tiff_horizontal_predict(uint8_t* tile, int width, int rows, int spp, int bytes) {
    const size_t wc = size_t(width) * size_t(spp);
    for (int y = 0; y < rows; ++y) {
        if (bytes == 1) {
            uint8_t* r = tile + size_t(y) * wc;
            for (size_t i = wc; i-- > size_t(spp);) r[i] = uint8_t(r[i] - r[i - spp]);
        } else {
            uint16_t* r = reinterpret_cast<uint16_t*>(tile) + size_t(y) * wc;
            for (size_t i = wc; i-- > size_t(spp);) r[i] = uint16_t(r[i] - r[i - spp]);
        }
    }
}

void tiff_float_predict(const uint8_t* tile, int width, int rows, int spp, int bytes,
                        uint8_t* out) {
    const size_t wc = size_t(width) * size_t(spp), rb = wc * size_t(bytes);
    for (int y = 0; y < rows; ++y) {
        const uint8_t* src = tile + size_t(y) * rb;
        uint8_t* dst = out + size_t(y) * rb;
        // Byte planes, most significant first (the host is little-endian: byte b of a
        // sample goes to plane bytes-1-b).
        for (size_t i = 0; i < wc; ++i)
            for (int b = 0; b < bytes; ++b)
                dst[size_t(bytes - 1 - b) * wc + i] = src[i * size_t(bytes) + size_t(b)];
        for (size_t i = rb; i-- > size_t(spp);) dst[i] = uint8_t(dst[i] - dst[i - spp]);
    }
}

bool exr_zip_unpack(const uint8_t* packed, size_t n, uint8_t* raw, size_t unpacked,
                    std::vector<uint8_t>& scratch) {
    if (n == unpacked) {
        std::memcpy(raw, packed, n);
        return true;
    }
    scratch.resize(unpacked);
    size_t got = 0;
    if (libdeflate_zlib_decompress(thread_decompressor(), packed, n, scratch.data(),
                                   unpacked, &got) != LIBDEFLATE_SUCCESS ||
        got != unpacked)
        return false;
    // Predictor: t[i] = t[i-1] + d[i] - 128 (mod 256).
    uint8_t* t = scratch.data();
    for (size_t i = 1; i < unpacked; ++i) t[i] = uint8_t(int(t[i - 1]) + int(t[i]) - 128);
    // The first half holds the even-indexed bytes, the second the odd ones.
    const uint8_t* t1 = t;
    const uint8_t* t2 = t + (unpacked + 1) / 2;
    for (size_t i = 0; i + 1 < unpacked; i += 2) {
        raw[i] = *t1++;
        raw[i + 1] = *t2++;
    }
    if (unpacked % 2) raw[unpacked - 1] = *t1;
    return true;
}

}  // namespace texkit::detail
