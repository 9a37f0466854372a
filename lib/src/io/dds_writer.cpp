// encode_dds: a DirectDraw Surface file (Microsoft "Programming Guide for DDS",
// DDS_HEADER / DDS_PIXELFORMAT / DDS_HEADER_DXT10 reference pages).
//
// File layout (little-endian u32s):
//   0    magic "DDS " (0x20534444)
//   4    DDS_HEADER, 124 bytes: dwSize(124) dwFlags dwHeight dwWidth dwPitchOrLinearSize
//        dwDepth(0) dwMipMapCount dwReserved1[11] DDS_PIXELFORMAT(32 bytes: dwSize(32)
//        dwFlags dwFourCC dwRGBBitCount R/G/B/A bit masks) dwCaps dwCaps2 dwCaps3
//        dwCaps4 dwReserved2
//   128  DDS_HEADER_DXT10, 20 bytes (DX10 style only): dxgiFormat resourceDimension(3 =
//        TEXTURE2D) miscFlag(4 = TEXTURECUBE for cubes) arraySize(1: one texture or one
//        cube) miscFlags2 (alpha mode: 1 straight, 2 premultiplied, 0 no alpha)
//   then for each face (+X, -X, +Y, -Y, +Z, -Z for a cube) its levels, largest first,
//   rows tightly packed: the pitch of an uncompressed format is width * texel bytes.
//   Block formats set DDSD_LINEARSIZE with the byte size of level 0 instead of a
//   pitch; legacy headers name them by FourCC DXT1 (bc1, bc1a), DXT5 (bc3), ATI1
//   (bc4), ATI2 (bc5). DX10 alpha mode: 0 (unknown) for formats without alpha (bc1,
//   bc4, bc5, bc6h and the 1/2-channel formats), else 1 straight / 2 premultiplied.
#include "texkit/io/containers.h"

namespace texkit {
namespace {

constexpr uint32_t kMagic = 0x20534444;  // "DDS "
// dwFlags
constexpr uint32_t kDdsdCaps = 0x1, kDdsdHeight = 0x2, kDdsdWidth = 0x4, kDdsdPitch = 0x8,
                   kDdsdPixelFormat = 0x1000, kDdsdMipMapCount = 0x20000,
                   kDdsdLinearSize = 0x80000;
// DDS_PIXELFORMAT dwFlags
constexpr uint32_t kDdpfAlphaPixels = 0x1, kDdpfFourCC = 0x4, kDdpfRgb = 0x40,
                   kDdpfLuminance = 0x20000;
// dwCaps / dwCaps2
constexpr uint32_t kCapsComplex = 0x8, kCapsTexture = 0x1000, kCapsMipmap = 0x400000;
constexpr uint32_t kCaps2Cubemap = 0x200, kCaps2AllFaces = 0xFC00;  // +X..-Z: 0x400..0x8000
constexpr uint32_t kDimensionTexture2D = 3, kMiscTextureCube = 0x4;
// D3DFMT codes used as FourCC for legacy float files (d3d9types.h).
constexpr uint32_t kD3dfmtA16B16G16R16F = 113, kD3dfmtA32B32G32R32F = 116;

void put(std::vector<uint8_t>& b, uint32_t v) {
    for (int k = 0; k < 4; ++k) b.push_back(uint8_t(v >> (8 * k)));
}

uint32_t fourcc(char a, char b, char c, char d) {
    return uint32_t(uint8_t(a)) | uint32_t(uint8_t(b)) << 8 | uint32_t(uint8_t(c)) << 16 |
           uint32_t(uint8_t(d)) << 24;
}

struct PixelFormat {
    uint32_t flags = 0, fourcc = 0, bits = 0, r = 0, g = 0, b = 0, a = 0;
};

PixelFormat legacy_pixel_format(ContainerFormat f) {
    switch (f) {
    case ContainerFormat::RGBA8:
    case ContainerFormat::RGBA8_SRGB:  // legacy DDS has no sRGB tag
        return {kDdpfRgb | kDdpfAlphaPixels, 0, 32, 0xff, 0xff00, 0xff0000, 0xff000000};
    case ContainerFormat::RG8:
    case ContainerFormat::RG8_SRGB: return {kDdpfRgb, 0, 16, 0xff, 0xff00, 0, 0};
    case ContainerFormat::R8:
    case ContainerFormat::R8_SRGB: return {kDdpfLuminance, 0, 8, 0xff, 0, 0, 0};
    case ContainerFormat::RGBA16F: return {kDdpfFourCC, kD3dfmtA16B16G16R16F};
    case ContainerFormat::RGBA32F: return {kDdpfFourCC, kD3dfmtA32B32G32R32F};
    case ContainerFormat::BC1:
    case ContainerFormat::BC1_SRGB:
    case ContainerFormat::BC1A:
    case ContainerFormat::BC1A_SRGB: return {kDdpfFourCC, fourcc('D', 'X', 'T', '1')};
    case ContainerFormat::BC3:
    case ContainerFormat::BC3_SRGB: return {kDdpfFourCC, fourcc('D', 'X', 'T', '5')};
    case ContainerFormat::BC4: return {kDdpfFourCC, fourcc('A', 'T', 'I', '1')};
    case ContainerFormat::BC5: return {kDdpfFourCC, fourcc('A', 'T', 'I', '2')};
    default: return {};  // bc6h, bc7: no FourCC (refused before)
    }
}

}  // namespace

Result<std::vector<uint8_t>> encode_dds(const ContainerImage& image, DdsHeader header) {
    if (Status s = validate_container(image); !s) return s;
    const ContainerFormat f = image.format;
    const bool dx10 = resolve_dds_header(header, f) == DdsHeader::DX10;
    const int levels = int(image.levels.size());
    const int faces = image.cube ? 6 : 1;
    const ConstImageView& base = image.levels[0][0];
    const bool compressed = container_is_compressed(f);
    if (auto b = container_block_format(f); b && compress::block_is_astc(*b))
        return Error{ErrorCode::InvalidArgument,
                     std::string(to_string(f)) + ": DDS has no ASTC format, write .ktx2"};
    if (!dx10 && legacy_pixel_format(f).flags == 0)
        return Error{ErrorCode::InvalidArgument,
                     std::string(to_string(f)) +
                         " has no legacy DDS header (no FourCC): use the DX10 header"};
    if (dx10 && dxgi_format_of(f) == 0)
        return Error{ErrorCode::InvalidArgument,
                     std::string(to_string(f)) +
                         " has no DXGI format: use the legacy DDS header or .ktx2"};
    Executor serial(1);
    const Executor& exec = image.exec ? *image.exec : serial;

    std::vector<uint8_t> b;
    put(b, kMagic);
    put(b, 124);
    uint32_t flags = kDdsdCaps | kDdsdHeight | kDdsdWidth | kDdsdPixelFormat |
                     (compressed ? kDdsdLinearSize : kDdsdPitch);
    if (levels > 1) flags |= kDdsdMipMapCount;
    put(b, flags);
    put(b, uint32_t(base.height));
    put(b, uint32_t(base.width));
    // Pitch: bytes per row of level 0; linear size: bytes of level 0 (block formats).
    put(b, compressed ? uint32_t(container_level_bytes(f, base.width, base.height))
                      : uint32_t(base.width) * uint32_t(container_texel_bytes(f)));
    put(b, 0);  // depth
    put(b, uint32_t(levels));
    for (int k = 0; k < 11; ++k) put(b, 0);  // dwReserved1
    const PixelFormat pf = dx10 ? PixelFormat{kDdpfFourCC, fourcc('D', 'X', '1', '0')}
                                : legacy_pixel_format(f);
    put(b, 32);
    put(b, pf.flags);
    put(b, pf.fourcc);
    put(b, pf.bits);
    put(b, pf.r);
    put(b, pf.g);
    put(b, pf.b);
    put(b, pf.a);
    uint32_t caps = kCapsTexture;
    if (levels > 1 || image.cube) caps |= kCapsComplex;
    if (levels > 1) caps |= kCapsMipmap;
    put(b, caps);
    put(b, image.cube ? kCaps2Cubemap | kCaps2AllFaces : 0);
    put(b, 0);  // dwCaps3
    put(b, 0);  // dwCaps4
    put(b, 0);  // dwReserved2
    if (dx10) {
        put(b, dxgi_format_of(f));
        put(b, kDimensionTexture2D);
        put(b, image.cube ? kMiscTextureCube : 0);
        put(b, 1);  // arraySize: one texture (for a cube: one cube of six faces)
        const bool has_alpha = container_channels(f) == 4 && f != ContainerFormat::BC1 &&
                               f != ContainerFormat::BC1_SRGB &&
                               f != ContainerFormat::BC6H &&
                               f != ContainerFormat::BC6H_SIGNED;
        put(b, has_alpha ? (image.alpha_premultiplied ? 2u : 1u) : 0u);
    }
    // The exact file size up front: growing the vector would hold two copies.
    size_t total = b.size();
    for (int l = 0; l < levels; ++l)
        total += size_t(faces) * container_level_bytes(f, image.levels[size_t(l)][0].width,
                                                       image.levels[size_t(l)][0].height);
    b.reserve(total);
    for (int face = 0; face < faces; ++face)
        for (int l = 0; l < levels; ++l)
            if (Status s = pack_level(image, size_t(l), size_t(face), exec, &b); !s)
                return s;
    return b;
}

}  // namespace texkit
