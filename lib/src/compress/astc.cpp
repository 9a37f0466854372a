// ASTC through ARM's libastcenc 4.2 (Debian libastcenc-dev): texkit does not write an
// ASTC codec of its own. One astcenc context per (block size, profile, effort) and per
// concurrent worker (a small pool, cached across calls: cached_pool), each
// single-threaded; the Executor runs fixed
// chunks of block rows, each compressed as its own sub-image. astcenc pads a partial
// block by clamping to the image edge and codes every block from its own texels only,
// so a chunk of whole block rows gives the same bytes as the whole image: the output
// is identical for any thread count (tests/unit/test_astc.cpp checks it).
#include <Imath/half.h>

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "compress/block_codec.h"
#include "io/astc_api.h"
#include "texkit/compress/compress.h"

namespace texkit::compress {
namespace {

struct AstcSize {
    int w, h;
};
constexpr AstcSize kSizes[kAstcBlockSizes] = {{4, 4},  {5, 4},   {5, 5},   {6, 5},  {6, 6},
                                              {8, 5},  {8, 6},   {8, 8},   {10, 5}, {10, 6},
                                              {10, 8}, {10, 10}, {12, 10}, {12, 12}};

// libastcenc's table (io/astc_api.h, loaded on first use): valid once an entry point's
// load_astc() succeeded, which every path to the calls below passes first.
const detail::AstcApi& astc() {
    return *detail::astc_api(nullptr);
}

// The one-line error when libastcenc cannot be loaded at run time.
Status load_astc() {
    std::string why;
    if (detail::astc_api(&why)) return {};
    return {ErrorCode::UnsupportedInput, "ASTC needs libastcenc: " + why};
}

int astc_offset(BlockFormat f) {
    return int(f) - int(BlockFormat::ASTC_4x4);
}

// Effort fast | normal | max = astcenc's -fast | -medium | -thorough presets.
float astc_preset(Effort e) {
    switch (e) {
    case Effort::Fast: return ASTCENC_PRE_FAST;
    case Effort::Normal: return ASTCENC_PRE_MEDIUM;
    case Effort::Max: return ASTCENC_PRE_THOROUGH;
    }
    return ASTCENC_PRE_MEDIUM;
}

astcenc_profile astc_profile(BlockFormat f) {
    switch (astc_offset(f) % 3) {
    case 0: return ASTCENC_PRF_LDR;
    case 1: return ASTCENC_PRF_LDR_SRGB;
    default: return ASTCENC_PRF_HDR;
    }
}

// Contexts handed out to concurrent chunks; a context serves one chunk at a time.
class ContextPool {
public:
    ContextPool(BlockFormat f, float preset, unsigned flags) {
        m_error =
            astc().config_init(astc_profile(f), unsigned(block_width(f)),
                               unsigned(block_height(f)), 1, preset, flags, &m_config);
    }
    ~ContextPool() {
        for (astcenc_context* c : m_free) astc().context_free(c);
    }
    astcenc_error error() const { return m_error; }  // of the configuration
    // Null when astcenc cannot allocate a context (then *err says why; the pool stays
    // usable).
    astcenc_context* acquire(astcenc_error* err) {
        {
            std::lock_guard<std::mutex> lock(m_mutex);
            if (!m_free.empty()) {
                astcenc_context* c = m_free.back();
                m_free.pop_back();
                return c;
            }
        }
        astcenc_context* c = nullptr;
        const astcenc_error e = astc().context_alloc(&m_config, 1, &c);
        if (e != ASTCENC_SUCCESS) {
            *err = e;
            return nullptr;
        }
        return c;
    }
    void release(astcenc_context* c) {
        std::lock_guard<std::mutex> lock(m_mutex);
        m_free.push_back(c);
    }

private:
    astcenc_config m_config{};
    astcenc_error m_error = ASTCENC_SUCCESS;
    std::mutex m_mutex;
    std::vector<astcenc_context*> m_free;
};

// Process-wide cache of context pools: allocating an astcenc context builds its
// block-size tables (tens of ms for 4x4, most of a second for 12x12 at -thorough), so
// a mip chain, a cube's faces and the automatic format's trials share one pool per
// (format, preset, flags) instead of allocating per level. The kMaxPools most recently
// used pools are kept (a pool holds one context per worker that used it at once:
// a few MB each for the large block sizes); an evicted pool lives on until its last
// user releases it. Thread-safe; the bytes do not depend on which context codes a
// chunk (each is reset before reuse).
std::shared_ptr<ContextPool> cached_pool(BlockFormat f, float preset, unsigned flags) {
    struct Entry {
        BlockFormat format;
        float preset;
        unsigned flags;
        std::shared_ptr<ContextPool> pool;
    };
    constexpr size_t kMaxPools = 4;
    static std::mutex mutex;
    static std::vector<Entry> entries;  // most recently used last
    std::lock_guard<std::mutex> lock(mutex);
    for (size_t i = 0; i < entries.size(); ++i)
        if (entries[i].format == f && entries[i].preset == preset &&
            entries[i].flags == flags) {
            Entry e = entries[i];
            entries.erase(entries.begin() + std::ptrdiff_t(i));
            entries.push_back(e);
            return e.pool;
        }
    auto pool = std::make_shared<ContextPool>(f, preset, flags);
    if (pool->error() != ASTCENC_SUCCESS) return pool;  // not cached
    if (entries.size() == kMaxPools) entries.erase(entries.begin());
    entries.push_back({f, preset, flags, pool});
    return pool;
}

constexpr astcenc_swizzle kRgba = {ASTCENC_SWZ_R, ASTCENC_SWZ_G, ASTCENC_SWZ_B,
                                   ASTCENC_SWZ_A};

// Normal maps, as the astcenc CLI's -normal: x and y coded as luminance and alpha
// (encode swizzle rrrg) under libastcenc's normal-map error metric
// (ASTCENC_FLG_MAP_NORMAL: it weighs the angle, not the channels); decoding gives x, y,
// z rebuilt by libastcenc as sqrt(1 - x^2 - y^2) in 0.5 n + 0.5 units, and 1 (decode
// swizzle raz1). LDR profiles only (the caller passes false for HDR).
constexpr astcenc_swizzle kNormalEncode = {ASTCENC_SWZ_R, ASTCENC_SWZ_R, ASTCENC_SWZ_R,
                                           ASTCENC_SWZ_G};
constexpr astcenc_swizzle kNormalDecode = {ASTCENC_SWZ_R, ASTCENC_SWZ_A, ASTCENC_SWZ_Z,
                                           ASTCENC_SWZ_1};
const astcenc_swizzle& encode_swizzle(bool normal_map) {
    return normal_map ? kNormalEncode : kRgba;
}
const astcenc_swizzle& decode_swizzle(bool normal_map) {
    return normal_map ? kNormalDecode : kRgba;
}
unsigned encode_flags(bool normal_map) {
    return normal_map ? unsigned(ASTCENC_FLG_MAP_NORMAL) : 0u;
}
constexpr size_t kRowsPerChunk = 4;  // block rows per parallel chunk

// Rows [y0, y1) of the level as interleaved RGBA (compress.h's channel mapping): 8-bit
// for LDR, float for HDR.
void gather_rows(ConstImageView img, int y0, int y1, bool hdr, std::vector<uint8_t>* u8,
                 std::vector<float>* f32) {
    const size_t n = size_t(img.width) * size_t(y1 - y0) * 4;
    hdr ? f32->resize(n) : u8->resize(n);
    size_t k = 0;
    float px[4];
    for (int y = y0; y < y1; ++y)
        for (int x = 0; x < img.width; ++x, k += 4) {
            map_rgba(img.pixel(x, y), img.channels, px);
            for (int c = 0; c < 4; ++c)
                hdr ? (*f32)[k + size_t(c)] = px[c] : (*u8)[k + size_t(c)] = unorm8(px[c]);
        }
}

Status astc_failure(const char* what, astcenc_error e) {
    return {ErrorCode::InvalidArgument,
            std::string("astcenc ") + what + ": " + astc().get_error_string(e)};
}

}  // namespace

bool block_is_astc(BlockFormat f) {
    return int(f) >= int(BlockFormat::ASTC_4x4);
}
bool block_is_srgb(BlockFormat f) {
    return block_is_astc(f) && astc_offset(f) % 3 == 1;
}
bool block_is_astc_hdr(BlockFormat f) {
    return block_is_astc(f) && astc_offset(f) % 3 == 2;
}
int block_width(BlockFormat f) {
    return block_is_astc(f) ? kSizes[astc_offset(f) / 3].w : 4;
}
int block_height(BlockFormat f) {
    return block_is_astc(f) ? kSizes[astc_offset(f) / 3].h : 4;
}
BlockFormat astc_format(int index, int profile) {
    return BlockFormat(int(BlockFormat::ASTC_4x4) + 3 * index + profile);
}

Status encode_astc_level(ConstImageView level, BlockFormat f, Effort effort,
                         bool normal_map, const Executor& exec, std::vector<uint8_t>* out) {
    const bool hdr = block_is_astc_hdr(f);
    normal_map = normal_map && !hdr;
    const int bw = block_width(f), bh = block_height(f);
    const size_t cols = size_t((level.width + bw - 1) / bw);
    const size_t rows = size_t((level.height + bh - 1) / bh), row_bytes = cols * 16;
    if (Status s = load_astc(); !s) return s;
    const std::shared_ptr<ContextPool> shared =
        cached_pool(f, astc_preset(effort), encode_flags(normal_map));
    ContextPool& pool = *shared;
    if (pool.error() != ASTCENC_SUCCESS) return astc_failure("config", pool.error());
    const size_t start = out->size();
    out->resize(start + rows * row_bytes);
    uint8_t* dst = out->data() + start;
    std::mutex failed_mutex;
    astcenc_error failed = ASTCENC_SUCCESS;
    exec.parallel_for(0, rows, kRowsPerChunk, [&](size_t r0, size_t r1) {
        const int y0 = int(r0) * bh, y1 = std::min(int(r1) * bh, level.height);
        std::vector<uint8_t> u8;
        std::vector<float> f32;
        gather_rows(level, y0, y1, hdr, &u8, &f32);
        void* slice = hdr ? static_cast<void*>(f32.data()) : static_cast<void*>(u8.data());
        astcenc_image img{unsigned(level.width), unsigned(y1 - y0), 1,
                          hdr ? ASTCENC_TYPE_F32 : ASTCENC_TYPE_U8, &slice};
        astcenc_error e = ASTCENC_SUCCESS;
        astcenc_context* ctx = pool.acquire(&e);
        if (ctx) {
            e = astc().compress_image(ctx, &img, &encode_swizzle(normal_map),
                                      dst + r0 * row_bytes, (r1 - r0) * row_bytes, 0);
            astc().compress_reset(ctx);
            pool.release(ctx);
        }
        if (e != ASTCENC_SUCCESS) {
            std::lock_guard<std::mutex> lock(failed_mutex);
            failed = e;
        }
    });
    if (failed != ASTCENC_SUCCESS) {
        out->resize(start);
        return astc_failure("compress", failed);
    }
    return {};
}

Status decode_astc_level(const uint8_t* blocks, BlockFormat f, bool normal_map,
                         const Executor& exec, ImageView out) {
    const bool hdr = block_is_astc_hdr(f);
    normal_map = normal_map && !hdr;
    const int bw = block_width(f), bh = block_height(f);
    const size_t cols = size_t((out.width + bw - 1) / bw);
    const size_t rows = size_t((out.height + bh - 1) / bh), row_bytes = cols * 16;
    if (Status s = load_astc(); !s) return s;
    const std::shared_ptr<ContextPool> shared =
        cached_pool(f, ASTCENC_PRE_FASTEST, ASTCENC_FLG_DECOMPRESS_ONLY);
    ContextPool& pool = *shared;
    if (pool.error() != ASTCENC_SUCCESS) return astc_failure("config", pool.error());
    std::mutex failed_mutex;
    astcenc_error failed = ASTCENC_SUCCESS;
    exec.parallel_for(0, rows, kRowsPerChunk, [&](size_t r0, size_t r1) {
        const int y0 = int(r0) * bh, y1 = std::min(int(r1) * bh, out.height);
        const size_t n = size_t(out.width) * size_t(y1 - y0) * 4;
        std::vector<uint8_t> u8(hdr ? 0 : n);
        std::vector<uint16_t> f16(hdr ? n : 0);  // half bit patterns
        void* slice = hdr ? static_cast<void*>(f16.data()) : static_cast<void*>(u8.data());
        astcenc_image img{unsigned(out.width), unsigned(y1 - y0), 1,
                          hdr ? ASTCENC_TYPE_F16 : ASTCENC_TYPE_U8, &slice};
        astcenc_error e = ASTCENC_SUCCESS;
        astcenc_context* ctx = pool.acquire(&e);
        if (ctx) {
            e = astc().decompress_image(ctx, blocks + r0 * row_bytes, (r1 - r0) * row_bytes,
                                        &img, &decode_swizzle(normal_map), 0);
            astc().decompress_reset(ctx);
            pool.release(ctx);
        }
        if (e != ASTCENC_SUCCESS) {
            std::lock_guard<std::mutex> lock(failed_mutex);
            failed = e;
            return;
        }
        size_t k = 0;
        for (int y = y0; y < y1; ++y)
            for (int x = 0; x < out.width; ++x, k += 4) {
                float* p = out.pixel(x, y);
                for (int c = 0; c < 4; ++c) {
                    Imath::half h;
                    if (hdr) h.setBits(f16[k + size_t(c)]);
                    p[c] = hdr ? float(h) : float(u8[k + size_t(c)]) / 255.f;
                }
            }
    });
    if (failed != ASTCENC_SUCCESS) return astc_failure("decompress", failed);
    return {};
}

}  // namespace texkit::compress
