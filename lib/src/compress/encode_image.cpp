// The image-level block codec (texkit/compress/compress.h): gathers 4x4 blocks with
// edge padding, runs the per-block codecs (compress/block_codec.h) in parallel over
// block rows, decodes back and measures the error for --report.
#include <Imath/half.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "compress/block_codec.h"
#include "core/util.h"
#include "texkit/compress/compress.h"

namespace texkit::compress {

uint8_t unorm8(float v) {
    if (!(v > 0.f)) return 0;  // also NaN
    if (v >= 1.f) return 255;
    return uint8_t(std::lrint(v * 255.f));
}

void map_rgba(const float* p, int C, float out[4]) {
    if (C >= 3) {
        out[0] = p[0], out[1] = p[1], out[2] = p[2], out[3] = C >= 4 ? p[3] : 1.f;
    } else {
        out[0] = out[1] = out[2] = p[0];
        out[3] = C == 2 ? p[1] : 1.f;
    }
}

namespace {

// Block (bx, by) of the level as RGBA floats, edge texels repeated past the border.
// `raw` (BC4, BC5): channels 0 and 1 as they are, no grey replication.
void gather(ConstImageView img, int bx, int by, bool raw, float rgba[16][4]) {
    for (int j = 0; j < 4; ++j) {
        const int y = std::min(by * 4 + j, img.height - 1);
        for (int i = 0; i < 4; ++i) {
            const int x = std::min(bx * 4 + i, img.width - 1);
            const float* p = img.pixel(x, y);
            float* o = rgba[4 * j + i];
            if (raw) {
                o[0] = p[0], o[1] = img.channels > 1 ? p[1] : 0.f, o[2] = o[3] = 0.f;
            } else {
                map_rgba(p, img.channels, o);
            }
        }
    }
}

void encode_block(const float px[16][4], BlockFormat f, Effort effort, uint8_t* out) {
    uint8_t q[16][4];
    for (int i = 0; i < 16; ++i)
        for (int c = 0; c < 4; ++c) q[i][c] = unorm8(px[i][c]);
    switch (f) {
    case BlockFormat::BC1: encode_bc1_block(q, false, effort, out); return;
    case BlockFormat::BC1A: encode_bc1_block(q, true, effort, out); return;
    case BlockFormat::BC3: encode_bc3_block(q, effort, out); return;
    case BlockFormat::BC7: encode_bc7_block(q, effort, out); return;
    case BlockFormat::BC4: {
        uint8_t v[16];
        for (int i = 0; i < 16; ++i) v[i] = q[i][0];
        encode_bc4_block(v, effort, out);
        return;
    }
    case BlockFormat::BC5: {
        uint8_t rg[16][2];
        for (int i = 0; i < 16; ++i) rg[i][0] = q[i][0], rg[i][1] = q[i][1];
        encode_bc5_block(rg, effort, out);
        return;
    }
    case BlockFormat::BC6H:
    case BlockFormat::BC6H_SF: {
        uint16_t h[16][3];
        for (int i = 0; i < 16; ++i)
            for (int c = 0; c < 3; ++c) h[i][c] = Imath::half(px[i][c]).bits();
        encode_bc6h_block(h, f == BlockFormat::BC6H_SF, effort, out);
        return;
    }
    default: return;  // ASTC: a whole level at a time (encode_astc_level)
    }
}

// Decodes one block into N = block_channels(f) floats per texel.
void decode_block(const uint8_t* in, BlockFormat f, float out[16][4]) {
    uint8_t q[16][4] = {};
    switch (f) {
    case BlockFormat::BC1:
    case BlockFormat::BC1A: decode_bc1_block(in, q); break;
    case BlockFormat::BC3: decode_bc3_block(in, q); break;
    case BlockFormat::BC7: decode_bc7_block(in, q); break;
    case BlockFormat::BC4: {
        uint8_t v[16];
        decode_bc4_block(in, v);
        for (int i = 0; i < 16; ++i) q[i][0] = v[i];
        break;
    }
    case BlockFormat::BC5: {
        uint8_t rg[16][2];
        decode_bc5_block(in, rg);
        for (int i = 0; i < 16; ++i) q[i][0] = rg[i][0], q[i][1] = rg[i][1];
        break;
    }
    case BlockFormat::BC6H:
    case BlockFormat::BC6H_SF: {
        uint16_t h[16][3];
        decode_bc6h_block(in, f == BlockFormat::BC6H_SF, h);
        for (int i = 0; i < 16; ++i)
            for (int c = 0; c < 3; ++c) {
                Imath::half v;
                v.setBits(h[i][c]);
                out[i][c] = float(v);
            }
        return;
    }
    default: break;  // ASTC: a whole level at a time (decode_astc_level)
    }
    for (int i = 0; i < 16; ++i)
        for (int c = 0; c < 4; ++c) out[i][c] = float(q[i][c]) / 255.f;
}

int blocks_along(int n) {  // BCn: 4-texel blocks
    return (n + 3) / 4;
}

}  // namespace

std::optional<Effort> parse_effort(std::string_view name) {
    const std::string n = detail::lower(name);
    if (n == "fast") return Effort::Fast;
    if (n == "normal") return Effort::Normal;
    if (n == "max") return Effort::Max;
    return std::nullopt;
}

std::string_view to_string(Effort effort) {
    switch (effort) {
    case Effort::Fast: return "fast";
    case Effort::Normal: return "normal";
    case Effort::Max: return "max";
    }
    return "normal";
}

std::string_view to_string(BlockFormat f) {
    switch (f) {
    case BlockFormat::BC1: return "bc1";
    case BlockFormat::BC1A: return "bc1a";
    case BlockFormat::BC3: return "bc3";
    case BlockFormat::BC4: return "bc4";
    case BlockFormat::BC5: return "bc5";
    case BlockFormat::BC6H: return "bc6h";
    case BlockFormat::BC6H_SF: return "bc6h-signed";
    case BlockFormat::BC7: return "bc7";
    default: break;
    }
    if (block_is_astc(f)) {
        static const std::vector<std::string> names = [] {
            std::vector<std::string> n;
            for (int i = 0; i < kAstcBlockSizes; ++i) {
                const BlockFormat b = astc_format(i, 0);
                const std::string base = "astc-" + std::to_string(block_width(b)) + "x" +
                                         std::to_string(block_height(b));
                n.insert(n.end(), {base, base + "-srgb", base + "-hdr"});
            }
            return n;
        }();
        return names[size_t(int(f) - int(BlockFormat::ASTC_4x4))];
    }
    return "bc1";
}

int block_bytes(BlockFormat f) {
    return f == BlockFormat::BC1 || f == BlockFormat::BC1A || f == BlockFormat::BC4 ? 8
                                                                                    : 16;
}

int block_channels(BlockFormat f) {
    switch (f) {
    case BlockFormat::BC4: return 1;
    case BlockFormat::BC5: return 2;
    case BlockFormat::BC6H:
    case BlockFormat::BC6H_SF: return 3;
    default: return 4;
    }
}

bool block_is_float(BlockFormat f) {
    return f == BlockFormat::BC6H || f == BlockFormat::BC6H_SF || block_is_astc_hdr(f);
}

size_t level_block_bytes(BlockFormat f, int width, int height) {
    const size_t bw = size_t(block_width(f)), bh = size_t(block_height(f));
    return (size_t(width) + bw - 1) / bw * ((size_t(height) + bh - 1) / bh) *
           size_t(block_bytes(f));
}

bool block_format_available(BlockFormat) {
    return true;  // every codec is in this build (BC7/BC6H: compress/bc7.cpp, bc6h.cpp)
}

Status encode_level(ConstImageView level, BlockFormat f, Effort effort,
                    const Executor& exec, std::vector<uint8_t>* out) {
    return encode_level(level, f, effort, false, exec, out);
}

Status encode_level(ConstImageView level, BlockFormat f, Effort effort, bool normal_map,
                    const Executor& exec, std::vector<uint8_t>* out) {
    if (level.empty()) return {ErrorCode::InvalidArgument, "empty image"};
    if (!block_format_available(f))
        return {ErrorCode::InvalidArgument,
                std::string(to_string(f)) + " is not implemented in this build"};
    if (level.channels > 4)
        return {ErrorCode::InvalidArgument, std::to_string(level.channels) +
                                                " channels cannot be stored as " +
                                                std::string(to_string(f))};
    if (f == BlockFormat::BC5 && level.channels < 2)
        return {ErrorCode::InvalidArgument, "bc5 needs 2 or more channels"};
    if (block_is_astc(f)) return encode_astc_level(level, f, effort, normal_map, exec, out);
    const int bw = blocks_along(level.width), bh = blocks_along(level.height);
    const size_t B = size_t(block_bytes(f)), row_bytes = size_t(bw) * B;
    const size_t start = out->size();
    out->resize(start + row_bytes * size_t(bh));
    uint8_t* dst = out->data() + start;
    const bool raw = f == BlockFormat::BC4 || f == BlockFormat::BC5;
    // Block rows are independent: each writes its own byte range.
    exec.parallel_for(0, size_t(bh), 1, [&](size_t r0, size_t r1) {
        float px[16][4];
        for (size_t r = r0; r < r1; ++r)
            for (int bx = 0; bx < bw; ++bx) {
                gather(level, bx, int(r), raw, px);
                encode_block(px, f, effort, dst + r * row_bytes + size_t(bx) * B);
            }
    });
    return {};
}

Result<Image> decode_level(const uint8_t* blocks, size_t size, int width, int height,
                           BlockFormat f, const Executor& exec) {
    return decode_level(blocks, size, width, height, f, false, exec);
}

Result<Image> decode_level(const uint8_t* blocks, size_t size, int width, int height,
                           BlockFormat f, bool normal_map, const Executor& exec) {
    if (width <= 0 || height <= 0) return Error{ErrorCode::InvalidArgument, "empty level"};
    if (!block_format_available(f))
        return Error{ErrorCode::InvalidArgument,
                     std::string(to_string(f)) + " is not implemented in this build"};
    if (size != level_block_bytes(f, width, height))
        return Error{ErrorCode::InvalidArgument,
                     "a " + std::to_string(width) + "x" + std::to_string(height) + " " +
                         std::string(to_string(f)) + " level holds " +
                         std::to_string(level_block_bytes(f, width, height)) +
                         " bytes, got " + std::to_string(size)};
    auto made = Image::create(width, height, block_channels(f));
    if (!made) return made.error();
    Image img = std::move(made.value());
    ImageView v = img.view();
    if (block_is_astc(f)) {
        if (Status s = decode_astc_level(blocks, f, normal_map, exec, v); !s)
            return s.error();
        return img;
    }
    const int bw = blocks_along(width), bh = blocks_along(height), N = v.channels;
    const size_t B = size_t(block_bytes(f));
    exec.parallel_for(0, size_t(bh), 1, [&](size_t r0, size_t r1) {
        float px[16][4];
        for (size_t r = r0; r < r1; ++r)
            for (int bx = 0; bx < bw; ++bx) {
                decode_block(blocks + (r * size_t(bw) + size_t(bx)) * B, f, px);
                for (int j = 0; j < 4 && int(r) * 4 + j < height; ++j)
                    for (int i = 0; i < 4 && bx * 4 + i < width; ++i)
                        std::copy(px[4 * j + i], px[4 * j + i] + N,
                                  v.pixel(bx * 4 + i, int(r) * 4 + j));
            }
    });
    return img;
}

}  // namespace texkit::compress
