// texkit/io/containers.h: engine containers, KTX2 (Khronos KTX 2.0) and DDS (Direct3D),
// written by hand (no libktx in Debian 12). docs/containers.md describes every field.
//
// Formats:
//   name         KTX2 vkFormat                 DXGI format                 texel/block
//   bytes rgba8        37 R8G8B8A8_UNORM             28 R8G8B8A8_UNORM           4
//   rgba8-srgb   43 R8G8B8A8_SRGB              29 R8G8B8A8_UNORM_SRGB      4
//   rg8          16 R8G8_UNORM                 49 R8G8_UNORM               2
//   rg8-srgb     23 R8G8_SRGB                   - (legacy DDS, untagged)   2
//   r8            9 R8_UNORM                   61 R8_UNORM                 1
//   r8-srgb      15 R8_SRGB                     - (legacy DDS, untagged)   1
//   rgba16f      97 R16G16B16A16_SFLOAT        10 R16G16B16A16_FLOAT       8
//   rgba32f     109 R32G32B32A32_SFLOAT         2 R32G32B32A32_FLOAT      16
//   bc1         131 BC1_RGB_UNORM_BLOCK        71 BC1_UNORM (FourCC DXT1)  8 per 4x4
//   bc1-srgb    132 BC1_RGB_SRGB_BLOCK         72 BC1_UNORM_SRGB           8
//   bc1a        133 BC1_RGBA_UNORM_BLOCK       71 BC1_UNORM (FourCC DXT1)  8
//   bc1a-srgb   134 BC1_RGBA_SRGB_BLOCK        72 BC1_UNORM_SRGB           8
//   bc3         137 BC3_UNORM_BLOCK            77 BC3_UNORM (FourCC DXT5) 16
//   bc3-srgb    138 BC3_SRGB_BLOCK             78 BC3_UNORM_SRGB          16
//   bc4         139 BC4_UNORM_BLOCK            80 BC4_UNORM (FourCC ATI1)  8
//   bc5         141 BC5_UNORM_BLOCK            83 BC5_UNORM (FourCC ATI2) 16
//   bc6h        143 BC6H_UFLOAT_BLOCK          95 BC6H_UF16               16
//   bc6h-signed 144 BC6H_SFLOAT_BLOCK          96 BC6H_SF16               16
//   bc7         145 BC7_UNORM_BLOCK            98 BC7_UNORM               16
//   bc7-srgb    146 BC7_SRGB_BLOCK             99 BC7_UNORM_SRGB          16
//   astc-WxH    157 + 2i ASTC_WxH_UNORM_BLOCK   - (KTX2 only)             16 per WxH
//   astc-WxH-srgb 158 + 2i ASTC_WxH_SRGB_BLOCK  -                        16
//   astc-WxH-hdr  1000066000 + i ASTC_WxH_SFLOAT_BLOCK (EXT_texture_compression_astc_hdr)
//   for the block sizes i = 0..13: 4x4 5x4 5x5 6x5 6x6 8x5 8x6 8x8 10x5 10x6 10x8 10x10
//   12x10 12x12 (libastcenc; DDS has no ASTC format: writing one is InvalidArgument).
// The block formats are encoded by texkit/compress/compress.h (its channel mapping and
// edge padding); a level of W x H holds ceil(W/4) * ceil(H/4) blocks, rows of blocks
// top first. bc5 also takes a 3-channel normal map (x and y are stored).
//
// Values handed to the writers are already in the container's encoding: sRGB-encoded
// colour in [0, 1] for rgba8-srgb (alpha linear), linear light or data otherwise.
// Quantisation: UNORM8 = round(clamp(v, 0, 1) * 255) (NaN -> 0); half rounds to
// nearest even (Imath::half); float is stored bit for bit. Channel mapping from an
// image of C channels into a format of N: C == N as is; N == 4 and C == 3 adds alpha
// 1; N == 4 and C == 1 (grey) or 2 (grey + alpha) replicates grey into RGB. Anything
// else (C > N, or 1 channel into rg8) is InvalidArgument.
//
// Layout rules: levels follow the floor rule (texkit/mip/mipmap.h) from level 0; a cube has
// six square faces per level in the order +X, -X, +Y, -Y, +Z, -Z with (0, 0) at the
// top-left of each face as stored (docs/envmap.md), which is the order and orientation
// both KTX2 and DDS use. Rows are stored top row first, tightly packed.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "texkit/compress/compress.h"
#include "texkit/core/exec.h"
#include "texkit/core/export.h"
#include "texkit/core/image.h"
#include "texkit/core/result.h"
#include "texkit/envmap/envmap.h"
#include "texkit/io/io.h"
#include "texkit/jobs/texture.h"

TEXKIT_PUBLIC_BEGIN
namespace texkit {

// Values keep their order of introduction (the first six are the uncompressed formats
// of texkit 1.x); the table above is the order of the names.
enum class ContainerFormat {
    RGBA8,
    RGBA8_SRGB,
    RG8,
    R8,
    RGBA16F,
    RGBA32F,
    RG8_SRGB,
    R8_SRGB,
    BC1,
    BC1_SRGB,
    BC1A,
    BC1A_SRGB,
    BC3,
    BC3_SRGB,
    BC4,
    BC5,
    BC6H,
    BC6H_SIGNED,
    BC7,
    BC7_SRGB,
    // ASTC, three per block size in the order of compress::BlockFormat (see below).
    ASTC_4x4,
    ASTC_4x4_SRGB,
    ASTC_4x4_HDR,
    ASTC_5x4,
    ASTC_5x4_SRGB,
    ASTC_5x4_HDR,
    ASTC_5x5,
    ASTC_5x5_SRGB,
    ASTC_5x5_HDR,
    ASTC_6x5,
    ASTC_6x5_SRGB,
    ASTC_6x5_HDR,
    ASTC_6x6,
    ASTC_6x6_SRGB,
    ASTC_6x6_HDR,
    ASTC_8x5,
    ASTC_8x5_SRGB,
    ASTC_8x5_HDR,
    ASTC_8x6,
    ASTC_8x6_SRGB,
    ASTC_8x6_HDR,
    ASTC_8x8,
    ASTC_8x8_SRGB,
    ASTC_8x8_HDR,
    ASTC_10x5,
    ASTC_10x5_SRGB,
    ASTC_10x5_HDR,
    ASTC_10x6,
    ASTC_10x6_SRGB,
    ASTC_10x6_HDR,
    ASTC_10x8,
    ASTC_10x8_SRGB,
    ASTC_10x8_HDR,
    ASTC_10x10,
    ASTC_10x10_SRGB,
    ASTC_10x10_HDR,
    ASTC_12x10,
    ASTC_12x10_SRGB,
    ASTC_12x10_HDR,
    ASTC_12x12,
    ASTC_12x12_SRGB,
    ASTC_12x12_HDR
};
// The names in the table above ("rgba8", ..., "bc7-srgb"), case-insensitive.
std::optional<ContainerFormat> parse_container_format(std::string_view name);
std::string_view to_string(ContainerFormat format);
std::string container_format_names();               // "rgba8|rgba8-srgb|...|bc7-srgb"
int container_channels(ContainerFormat format);     // channels an image maps onto
int container_texel_bytes(ContainerFormat format);  // texel bytes; block bytes for BCn
bool container_is_srgb(ContainerFormat format);
// rgba16f, rgba32f, bc6h, bc6h-signed, astc-*-hdr
bool container_is_float(ContainerFormat format);
bool container_is_compressed(ContainerFormat format);
std::optional<compress::BlockFormat> container_block_format(ContainerFormat format);
// Bytes of one face of a W x H level.
size_t container_level_bytes(ContainerFormat format, int width, int height);
uint32_t vk_format_of(ContainerFormat format);
uint32_t dxgi_format_of(ContainerFormat format);  // 0 (UNKNOWN): no DXGI format

enum class ContainerKind { KTX2, DDS };
// By extension, case-insensitive: .ktx2 -> KTX2, .dds -> DDS, anything else nullopt.
std::optional<ContainerKind> container_kind_for_path(std::string_view path);

// DDS header style. DX10: DDS_HEADER + DDS_HEADER_DXT10 (DXGI format; keeps sRGB and
// float). Legacy: DDS_HEADER alone with DDPF_RGB/ALPHAPIXELS/LUMINANCE bit masks for
// rgba8 (rgba8-srgb loses its sRGB tag), rg8 and r8, and the D3DFMT FourCC codes 113
// (A16B16G16R16F) and 116 (A32B32G32R32F) for the float formats. Auto: legacy for
// rgba8, rg8 and r8 (the same bytes, and the form OpenImageIO 2.4 can read back: it
// rejects every uncompressed DX10 file), DX10 for rgba8-srgb and the float formats.
// Block formats: legacy FourCC DXT1 (bc1, bc1a), DXT5 (bc3), ATI1 (bc4), ATI2 (bc5)
// under Auto for the linear ones (what OIIO 2.4 reads); DX10 for the -srgb ones, bc6h
// and bc7 (no FourCC exists; Legacy for those is InvalidArgument). r8-srgb and
// rg8-srgb have no DXGI format: Auto gives Legacy (sRGB codes, no tag), DX10 fails.
enum class DdsHeader { Auto, DX10, Legacy };
std::optional<DdsHeader> parse_dds_header(std::string_view name);  // auto|dx10|legacy
std::string_view to_string(DdsHeader header);
// The header style Auto resolves to for this format.
DdsHeader resolve_dds_header(DdsHeader header, ContainerFormat format);

// InvalidArgument unless an image of `channels` channels maps onto `format` (above).
Status check_container_channels(int channels, ContainerFormat format);
// The format texkit picks when none is given, keeping the input's encoding: 1 channel
// -> r8-srgb when the stored colour is sRGB else r8; 2 -> rgba8-srgb (grey + alpha:
// alpha stays linear) when sRGB else rg8; 3-4 -> rgba8-srgb when sRGB else rgba8;
// float input (half -> rgba16f, float -> rgba32f) whatever the channel count.
ContainerFormat default_container_format(int channels, PixelType type, bool srgb);

// Appends the texels of `image` in an uncompressed `format` to *out (row 0 first,
// tightly packed). Errors: InvalidArgument (channel mapping, a block format). Cost:
// one pass over the image.
Status pack_texels(ConstImageView image, ContainerFormat format, std::vector<uint8_t>* out);

// What a container holds: levels[l][f] is face f of mip level l (one face unless a
// cube map). The views must outlive the call.
struct ContainerImage {
    ContainerFormat format = ContainerFormat::RGBA8;
    bool cube = false;
    bool alpha_premultiplied = false;  // KTX2 DFD flag; DDS has no such field (DX10's
                                       // miscFlags2 alpha mode is written: 1 straight,
                                       // 2 premultiplied)
    std::vector<std::vector<ConstImageView>> levels;
    // Block formats: blocks[l][f], the encoded bytes of levels[l][f] when the caller
    // has encoded them already (to measure their error); empty: the writer encodes the
    // views with `effort` on `exec` (serially when exec is null).
    std::vector<std::vector<std::vector<uint8_t>>> blocks;
    compress::Effort effort = compress::Effort::Normal;
    const Executor* exec = nullptr;
    // KTX2 only: Zstandard supercompression (scheme 2) of every level at this level
    // (1..22, libzstd); 0 stores levels as they are. DDS ignores it.
    int zstd_level = 0;
};
// Appends the bytes of face `face` of level `level` of `image` in its format to *out:
// the pre-encoded blocks, the encoded views, or the packed texels.
Status pack_level(const ContainerImage& image, size_t level, size_t face,
                  const Executor& exec, std::vector<uint8_t>* out);
// InvalidArgument unless the levels follow the floor rule from level 0, every level
// has 1 face (6 and square for a cube), all views are non-empty and map onto format.
Status validate_container(const ContainerImage& image);

// The whole file in memory. KTX2: identifier, header, index, level index, DFD (one
// basic block), key/value data (KTXorientation "rd", KTXwriter "texkit VERSION"), then
// the level data smallest level first, each level aligned to lcm(texel size, 4).
// DDS: "DDS ", DDS_HEADER (124 bytes), DDS_HEADER_DXT10 (DX10 style), then per face
// the levels largest first. Cost: the size of the file, one pass over the texels.
Result<std::vector<uint8_t>> encode_ktx2(const ContainerImage& image);
Result<std::vector<uint8_t>> encode_dds(const ContainerImage& image,
                                        DdsHeader header = DdsHeader::Auto);

// Writes the container chosen by the extension of `path` through texkit::AtomicFile
// (temporary beside it, renamed on success). Errors: InvalidArgument (not .ktx2/.dds,
// bad image), OutputError.
Status write_container(const std::string& path, const ContainerImage& image,
                       DdsHeader dds_header = DdsHeader::Auto);

struct ContainerTextureOptions {
    std::optional<ContainerFormat> format;  // nullopt: default_container_format
    DdsHeader dds_header = DdsHeader::Auto;
    compress::Effort effort = compress::Effort::Normal;  // block formats
    int zstd_level = 0;                                  // KTX2 (ContainerImage)
    // Block formats: decode every level and fill MakeTextureReport::level_errors.
    bool measure_error = false;
    // `--format auto` (auto_family BC) / `auto-astc` (ASTC): the block format of the
    // family with the fewest bits per texel whose level 0 meets `bound`
    // (compress::auto_candidates and choose_block_format), in the transfer of the
    // fallback, the uncompressed format chosen when no candidate meets it: for 8-bit
    // input default_container_format (the -srgb formats for sRGB colour; rgba8 for
    // normal maps), for float input rgba16f with the HDR candidates (BC6H, ASTC HDR).
    // Overrides `format`; the choice is MakeTextureReport::container_format and every
    // trial is in format_trials. ASTC goes to KTX2 only (auto-astc in DDS is
    // InvalidArgument).
    std::optional<compress::FormatFamily> auto_family;
    compress::ErrorBound bound;
};

// `texgen mipmap IN -o OUT.ktx2|OUT.dds`: reads IN whole, decodes it to linear light
// (options.colorspace, the file's tag, or data for normal maps), applies the NaN
// policy, builds the chain with build_mip_chain (options.mip: filter, wrap, alpha,
// coverage, normal_map, max_levels), encodes every level for the format (sRGB for
// rgba8-srgb, linear light otherwise; normals 0.5n + 0.5) and writes the container
// atomically. Unused options: type, compression, tile, levels_as_files, update.
// Errors: those of read_image, InvalidArgument (format/channels, bad options),
// NonFiniteData, OutputError. Memory: the input as float plus a third for the chain.
Result<MakeTextureReport> make_container_file(const std::string& input,
                                              const std::string& output,
                                              const MakeTextureOptions& options,
                                              const ContainerTextureOptions& container,
                                              const Executor& exec);

// A cube map (six faces, linear light; colour premultiplied by alpha when
// alpha_channel >= 0) as a KTX2/DDS cube: with `mipmap` the levels come from
// build_cube_mip_chain (seam-aware). Each level is un-premultiplied when the format
// stores straight alpha (always, for these formats) and encoded to the format's
// transfer (`colorspace` "data" is stored unconverted). Errors: InvalidArgument,
// OutputError.
struct CubeContainerOptions {
    ContainerTextureOptions container;
    int alpha_channel = -1;
    std::string colorspace = "linear";  // of the input: picks the default format
    PixelType input_type = PixelType::Float;
    bool mipmap = false;
};
// `report` (optional) receives the format written and, for the automatic format, the
// trials (MakeTextureReport::container_format and format_trials; nothing else is set).
Status write_cube_container(const std::string& path, const EnvImage& linear_premultiplied,
                            const CubeContainerOptions& options, const Executor& exec,
                            MakeTextureReport* report = nullptr);
// The same for a mip chain the caller made (levels[0] is level 0; the levels must
// follow the floor rule; options.mipmap is ignored), e.g. a prefiltered radiance chain
// (texkit/envmap/prefilter.h). The levels are encoded in place.
Status write_cube_container(const std::string& path, std::vector<EnvImage> levels,
                            const CubeContainerOptions& options, const Executor& exec,
                            MakeTextureReport* report = nullptr);

}  // namespace texkit
TEXKIT_PUBLIC_END
