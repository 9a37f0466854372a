// The format table, texel packing and validation shared by the KTX2 and DDS writers
// (texkit/io/containers.h), and write_container.
#include <Imath/half.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "core/util.h"
#include "texkit/io/containers.h"
#include "texkit/mip/mipmap.h"

namespace texkit {
namespace {

struct FormatRow {
    ContainerFormat format;
    std::string name;
    int channels;       // channels an image maps onto (4 for the RGB(A) block formats)
    int bytes;          // bytes of a texel, or of a 4x4 block for the block formats
    uint32_t vk, dxgi;  // 0: no such format in that API
    bool srgb;
    int block;  // compress::BlockFormat, or -1 for the uncompressed formats
};
using compress::BlockFormat;
constexpr int kNone = -1;
constexpr int bf(BlockFormat f) {
    return int(f);
}
// Vulkan VkFormat and DXGI_FORMAT enumerant values (vulkan_core.h, dxgiformat.h).
// DXGI has no one- or two-channel sRGB format (r8-srgb and rg8-srgb: legacy DDS only).
const FormatRow kFixedFormats[] = {
    {ContainerFormat::RGBA8, "rgba8", 4, 4, 37, 28, false, kNone},
    {ContainerFormat::RGBA8_SRGB, "rgba8-srgb", 4, 4, 43, 29, true, kNone},
    {ContainerFormat::RG8, "rg8", 2, 2, 16, 49, false, kNone},
    {ContainerFormat::RG8_SRGB, "rg8-srgb", 2, 2, 23, 0, true, kNone},
    {ContainerFormat::R8, "r8", 1, 1, 9, 61, false, kNone},
    {ContainerFormat::R8_SRGB, "r8-srgb", 1, 1, 15, 0, true, kNone},
    {ContainerFormat::RGBA16F, "rgba16f", 4, 8, 97, 10, false, kNone},
    {ContainerFormat::RGBA32F, "rgba32f", 4, 16, 109, 2, false, kNone},
    {ContainerFormat::BC1, "bc1", 4, 8, 131, 71, false, bf(BlockFormat::BC1)},
    {ContainerFormat::BC1_SRGB, "bc1-srgb", 4, 8, 132, 72, true, bf(BlockFormat::BC1)},
    {ContainerFormat::BC1A, "bc1a", 4, 8, 133, 71, false, bf(BlockFormat::BC1A)},
    {ContainerFormat::BC1A_SRGB, "bc1a-srgb", 4, 8, 134, 72, true, bf(BlockFormat::BC1A)},
    {ContainerFormat::BC3, "bc3", 4, 16, 137, 77, false, bf(BlockFormat::BC3)},
    {ContainerFormat::BC3_SRGB, "bc3-srgb", 4, 16, 138, 78, true, bf(BlockFormat::BC3)},
    {ContainerFormat::BC4, "bc4", 1, 8, 139, 80, false, bf(BlockFormat::BC4)},
    {ContainerFormat::BC5, "bc5", 2, 16, 141, 83, false, bf(BlockFormat::BC5)},
    {ContainerFormat::BC6H, "bc6h", 4, 16, 143, 95, false, bf(BlockFormat::BC6H)},
    {ContainerFormat::BC6H_SIGNED, "bc6h-signed", 4, 16, 144, 96, false,
     bf(BlockFormat::BC6H_SF)},
    {ContainerFormat::BC7, "bc7", 4, 16, 145, 98, false, bf(BlockFormat::BC7)},
    {ContainerFormat::BC7_SRGB, "bc7-srgb", 4, 16, 146, 99, true, bf(BlockFormat::BC7)},
};

// The fixed rows, then the ASTC rows of every block size i (compress::BlockFormat
// order): VK_FORMAT_ASTC_*_UNORM_BLOCK = 157 + 2i, *_SRGB_BLOCK = 158 + 2i,
// *_SFLOAT_BLOCK = 1000066000 + i (EXT_texture_compression_astc_hdr); no DXGI format.
std::vector<FormatRow> build_formats() {
    std::vector<FormatRow> rows(std::begin(kFixedFormats), std::end(kFixedFormats));
    for (int i = 0; i < compress::kAstcBlockSizes; ++i)
        for (int p = 0; p < 3; ++p) {
            const BlockFormat b = compress::astc_format(i, p);
            const int offset = int(b) - int(BlockFormat::ASTC_4x4);
            const uint32_t vk =
                p == 2 ? 1000066000u + uint32_t(i) : 157u + 2u * uint32_t(i) + uint32_t(p);
            rows.push_back({ContainerFormat(int(ContainerFormat::ASTC_4x4) + offset),
                            std::string(compress::to_string(b)), 4, 16, vk, 0, p == 1,
                            bf(b)});
        }
    return rows;
}

const std::vector<FormatRow>& formats() {
    static const std::vector<FormatRow> rows = build_formats();
    return rows;
}

const FormatRow& row_of(ContainerFormat f) {
    for (const auto& r : formats())
        if (r.format == f) return r;
    return formats()[0];
}

uint8_t unorm8(float v) {
    if (!(v > 0.f)) return 0;  // also NaN
    if (v >= 1.f) return 255;
    return uint8_t(std::lrint(v * 255.f));
}

}  // namespace

std::optional<ContainerFormat> parse_container_format(std::string_view name) {
    const std::string n = detail::lower(name);
    for (const auto& r : formats())
        if (n == r.name) return r.format;
    return std::nullopt;
}

std::string_view to_string(ContainerFormat format) {
    return row_of(format).name;
}

std::string container_format_names() {
    std::string s;
    for (const auto& r : formats()) {
        if (!s.empty()) s += '|';
        s += r.name;
    }
    return s;
}

int container_channels(ContainerFormat format) {
    return row_of(format).channels;
}
int container_texel_bytes(ContainerFormat format) {
    return row_of(format).bytes;
}
bool container_is_srgb(ContainerFormat format) {
    return row_of(format).srgb;
}
bool container_is_float(ContainerFormat format) {
    if (auto b = container_block_format(format)) return compress::block_is_float(*b);
    return format == ContainerFormat::RGBA16F || format == ContainerFormat::RGBA32F;
}
std::optional<compress::BlockFormat> container_block_format(ContainerFormat format) {
    const int b = row_of(format).block;
    if (b < 0) return std::nullopt;
    return compress::BlockFormat(b);
}
bool container_is_compressed(ContainerFormat format) {
    return row_of(format).block >= 0;
}
size_t container_level_bytes(ContainerFormat format, int width, int height) {
    if (auto b = container_block_format(format))
        return compress::level_block_bytes(*b, width, height);
    return size_t(width) * size_t(height) * size_t(row_of(format).bytes);
}
uint32_t vk_format_of(ContainerFormat format) {
    return row_of(format).vk;
}
uint32_t dxgi_format_of(ContainerFormat format) {
    return row_of(format).dxgi;
}

std::optional<ContainerKind> container_kind_for_path(std::string_view path) {
    if (detail::ends_with_ci(path, ".ktx2")) return ContainerKind::KTX2;
    if (detail::ends_with_ci(path, ".dds")) return ContainerKind::DDS;
    return std::nullopt;
}

std::optional<DdsHeader> parse_dds_header(std::string_view name) {
    const std::string n = detail::lower(name);
    if (n == "auto") return DdsHeader::Auto;
    if (n == "dx10") return DdsHeader::DX10;
    if (n == "legacy") return DdsHeader::Legacy;
    return std::nullopt;
}

std::string_view to_string(DdsHeader header) {
    switch (header) {
    case DdsHeader::Auto: return "auto";
    case DdsHeader::DX10: return "dx10";
    case DdsHeader::Legacy: return "legacy";
    }
    return "auto";
}

DdsHeader resolve_dds_header(DdsHeader header, ContainerFormat format) {
    if (header != DdsHeader::Auto) return header;
    switch (format) {
    case ContainerFormat::RGBA8:
    case ContainerFormat::RG8:
    case ContainerFormat::R8:
    case ContainerFormat::RG8_SRGB:  // no DXGI format: legacy, sRGB codes untagged
    case ContainerFormat::R8_SRGB:
    case ContainerFormat::BC1:  // FourCC DXT1/DXT5/ATI1/ATI2, what OIIO 2.4 reads
    case ContainerFormat::BC1A:
    case ContainerFormat::BC3:
    case ContainerFormat::BC4:
    case ContainerFormat::BC5: return DdsHeader::Legacy;
    default: return DdsHeader::DX10;
    }
}

Status check_container_channels(int channels, ContainerFormat format) {
    const int n = container_channels(format);
    if (channels == n || (n == 4 && channels >= 1 && channels <= 3)) return {};
    if (format == ContainerFormat::BC5 && channels == 3) return {};  // normal map x, y
    return {ErrorCode::InvalidArgument,
            std::to_string(channels) + (channels == 1 ? " channel" : " channels") +
                " cannot be stored as " + std::string(to_string(format)) + " (" +
                std::to_string(n) + " channels; " +
                (channels > n ? "choose a wider format or fewer channels"
                              : "use a format with as many channels") +
                ")"};
}

ContainerFormat default_container_format(int channels, PixelType type, bool srgb) {
    if (type == PixelType::Half) return ContainerFormat::RGBA16F;
    if (type == PixelType::Float) return ContainerFormat::RGBA32F;
    if (channels == 1) return srgb ? ContainerFormat::R8_SRGB : ContainerFormat::R8;
    // Grey + alpha in sRGB: rgba8-srgb keeps alpha linear (rg8-srgb would not).
    if (channels == 2) return srgb ? ContainerFormat::RGBA8_SRGB : ContainerFormat::RG8;
    return srgb ? ContainerFormat::RGBA8_SRGB : ContainerFormat::RGBA8;
}

Status pack_texels(ConstImageView image, ContainerFormat format,
                   std::vector<uint8_t>* out) {
    if (Status s = check_container_channels(image.channels, format); !s) return s;
    if (container_is_compressed(format))
        return {ErrorCode::InvalidArgument,
                std::string(to_string(format)) + " is a block format: use pack_level"};
    const int C = image.channels, N = container_channels(format);
    const int B = container_texel_bytes(format);
    // Each row is packed into a one-row buffer and appended: `out` (whose capacity the
    // containers' encoders reserve for the whole file) is written once, not zero-filled
    // by a resize first and then overwritten.
    const size_t row_bytes = size_t(image.width) * size_t(B);
    std::vector<uint8_t> row(row_bytes);
    if (format == ContainerFormat::RGBA32F && (C == 3 || C == 4) &&
        std::endian::native == std::endian::little) {
        // Float texels are stored as they are in memory (little-endian): rows copied,
        // alpha 1 appended to RGB.
        const float one = 1.f;
        for (int y = 0; y < image.height; ++y) {
            const float* r = image.row(y);
            if (C == 4) {
                const auto* bytes = reinterpret_cast<const uint8_t*>(r);
                out->insert(out->end(), bytes, bytes + row_bytes);
                continue;
            }
            uint8_t* dst = row.data();
            for (int x = 0; x < image.width; ++x, dst += 16) {
                std::memcpy(dst, r + size_t(x) * 3, 12);
                std::memcpy(dst + 12, &one, 4);
            }
            out->insert(out->end(), row.begin(), row.end());
        }
        return {};
    }
    float px[4];
    for (int y = 0; y < image.height; ++y) {
        const float* r = image.row(y);
        uint8_t* dst = row.data();
        for (int x = 0; x < image.width; ++x, dst += B) {
            const float* p = r + size_t(x) * size_t(C);
            // Channel mapping (texkit/io/containers.h).
            if (C == N) {
                std::copy(p, p + N, px);
            } else if (C == 3) {
                px[0] = p[0], px[1] = p[1], px[2] = p[2], px[3] = 1.f;
            } else {  // grey or grey + alpha into RGBA
                px[0] = px[1] = px[2] = p[0];
                px[3] = C == 2 ? p[1] : 1.f;
            }
            switch (format) {
            case ContainerFormat::RGBA16F:
                for (int c = 0; c < 4; ++c) {
                    const uint16_t h = Imath::half(px[c]).bits();
                    dst[2 * c] = uint8_t(h & 0xff);  // little-endian
                    dst[2 * c + 1] = uint8_t(h >> 8);
                }
                break;
            case ContainerFormat::RGBA32F:
                for (int c = 0; c < 4; ++c) {
                    uint32_t u;
                    std::memcpy(&u, &px[c], 4);
                    for (int k = 0; k < 4; ++k) dst[4 * c + k] = uint8_t(u >> (8 * k));
                }
                break;
            default:  // the 8-bit formats
                for (int c = 0; c < N; ++c) dst[c] = unorm8(px[c]);
                break;
            }
        }
        out->insert(out->end(), row.begin(), row.end());
    }
    return {};
}

Status pack_level(const ContainerImage& image, size_t level, size_t face,
                  const Executor& exec, std::vector<uint8_t>* out) {
    if (!image.blocks.empty()) {
        const std::vector<uint8_t>& b = image.blocks[level][face];
        out->insert(out->end(), b.begin(), b.end());
        return {};
    }
    const ConstImageView& v = image.levels[level][face];
    if (auto bf = container_block_format(image.format))
        return compress::encode_level(v, *bf, image.effort, exec, out);
    return pack_texels(v, image.format, out);
}

Status validate_container(const ContainerImage& image) {
    auto bad = [](const std::string& m) { return Status(ErrorCode::InvalidArgument, m); };
    if (image.levels.empty() || image.levels[0].empty()) return bad("no image to store");
    const int faces = image.cube ? 6 : 1;
    const ConstImageView& base = image.levels[0][0];
    if (base.empty()) return bad("empty image");
    if (image.cube && base.width != base.height)
        return bad("cube faces must be square, got " + std::to_string(base.width) + "x" +
                   std::to_string(base.height));
    if (int(image.levels.size()) > mip_level_count(base.width, base.height))
        return bad("more levels than the floor rule allows");
    for (size_t l = 0; l < image.levels.size(); ++l) {
        if (int(image.levels[l].size()) != faces)
            return bad("level " + std::to_string(l) + " has " +
                       std::to_string(image.levels[l].size()) + " faces, expected " +
                       std::to_string(faces));
        const LevelSize sz = mip_level_size(base.width, base.height, int(l));
        for (const ConstImageView& v : image.levels[l]) {
            if (v.width != sz.width || v.height != sz.height)
                return bad("level " + std::to_string(l) + " is " + std::to_string(v.width) +
                           "x" + std::to_string(v.height) + ", the floor rule gives " +
                           std::to_string(sz.width) + "x" + std::to_string(sz.height));
            if (v.channels != base.channels) return bad("levels differ in channel count");
        }
    }
    if (!image.blocks.empty()) {
        if (image.blocks.size() != image.levels.size())
            return bad("encoded blocks for " + std::to_string(image.blocks.size()) +
                       " levels, the image has " + std::to_string(image.levels.size()));
        for (size_t l = 0; l < image.levels.size(); ++l) {
            if (image.blocks[l].size() != size_t(faces))
                return bad("encoded blocks per face");
            const auto& v = image.levels[l][0];
            for (const auto& b : image.blocks[l])
                if (b.size() != container_level_bytes(image.format, v.width, v.height))
                    return bad("level " + std::to_string(l) + ": encoded size mismatch");
        }
    }
    if (auto bf = container_block_format(image.format);
        bf && !compress::block_format_available(*bf))
        return bad(std::string(to_string(image.format)) +
                   " is not implemented in this build");
    return check_container_channels(base.channels, image.format);
}

Status write_container(const std::string& path, const ContainerImage& image,
                       DdsHeader dds_header) {
    const auto kind = container_kind_for_path(path);
    if (!kind)
        return {ErrorCode::InvalidArgument, path + ": not a .ktx2 or .dds file name"};
    if (Status s = check_output_path(path); !s) return s;
    auto bytes =
        *kind == ContainerKind::KTX2 ? encode_ktx2(image) : encode_dds(image, dds_header);
    if (!bytes) return bytes.status();
    AtomicFile file(path);
    {
        std::ofstream f(file.temp_path(), std::ios::binary | std::ios::trunc);
        if (!f) return {ErrorCode::OutputError, path + ": cannot create the file"};
        f.write(reinterpret_cast<const char*>(bytes->data()),
                std::streamsize(bytes->size()));
        f.flush();
        if (!f) return {ErrorCode::OutputError, path + ": write failed (disk full?)"};
    }
    return file.commit();
}

}  // namespace texkit
