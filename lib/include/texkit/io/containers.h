// texkit/io/containers.h: engine containers, KTX2 (Khronos KTX 2.0) and DDS (Direct3D),
// written by hand (no libktx in Debian 12). docs/containers.md describes every field.
//
// Formats (uncompressed only; no BCn/ASTC encoder):
//   name         KTX2 vkFormat                 DXGI format                 texel bytes
//   rgba8        37 R8G8B8A8_UNORM             28 R8G8B8A8_UNORM           4
//   rgba8-srgb   43 R8G8B8A8_SRGB              29 R8G8B8A8_UNORM_SRGB      4
//   rg8          16 R8G8_UNORM                 49 R8G8_UNORM               2
//   r8            9 R8_UNORM                   61 R8_UNORM                 1
//   rgba16f      97 R16G16B16A16_SFLOAT        10 R16G16B16A16_FLOAT       8
//   rgba32f     109 R32G32B32A32_SFLOAT         2 R32G32B32A32_FLOAT      16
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

#include "texkit/envmap/envmap.h"
#include "texkit/core/exec.h"
#include "texkit/core/image.h"
#include "texkit/io/io.h"
#include "texkit/core/result.h"
#include "texkit/jobs/texture.h"

namespace texkit {

enum class ContainerFormat { RGBA8, RGBA8_SRGB, RG8, R8, RGBA16F, RGBA32F };
// "rgba8", "rgba8-srgb", "rg8", "r8", "rgba16f", "rgba32f".
std::optional<ContainerFormat> parse_container_format(std::string_view name);
std::string_view to_string(ContainerFormat format);
std::string container_format_names();  // "rgba8|rgba8-srgb|rg8|r8|rgba16f|rgba32f"
int container_channels(ContainerFormat format);     // 4, 4, 2, 1, 4, 4
int container_texel_bytes(ContainerFormat format);  // 4, 4, 2, 1, 8, 16
bool container_is_srgb(ContainerFormat format);
bool container_is_float(ContainerFormat format);
uint32_t vk_format_of(ContainerFormat format);
uint32_t dxgi_format_of(ContainerFormat format);

enum class ContainerKind { KTX2, DDS };
// By extension, case-insensitive: .ktx2 -> KTX2, .dds -> DDS, anything else nullopt.
std::optional<ContainerKind> container_kind_for_path(std::string_view path);

// DDS header style. DX10: DDS_HEADER + DDS_HEADER_DXT10 (DXGI format; keeps sRGB and
// float). Legacy: DDS_HEADER alone with DDPF_RGB/ALPHAPIXELS/LUMINANCE bit masks for
// rgba8 (rgba8-srgb loses its sRGB tag), rg8 and r8, and the D3DFMT FourCC codes 113
// (A16B16G16R16F) and 116 (A32B32G32R32F) for the float formats. Auto: legacy for
// rgba8, rg8 and r8 (the same bytes, and the form OpenImageIO 2.4 can read back: it
// rejects every uncompressed DX10 file), DX10 for rgba8-srgb and the float formats.
enum class DdsHeader { Auto, DX10, Legacy };
std::optional<DdsHeader> parse_dds_header(std::string_view name);  // auto|dx10|legacy
std::string_view to_string(DdsHeader header);
// The header style Auto resolves to for this format.
DdsHeader resolve_dds_header(DdsHeader header, ContainerFormat format);

// InvalidArgument unless an image of `channels` channels maps onto `format` (above).
Status check_container_channels(int channels, ContainerFormat format);
// The format texkit picks when none is given: 1 channel -> r8, 2 -> rg8, 3-4 ->
// rgba8-srgb when the stored colour is sRGB else rgba8; float input (half -> rgba16f,
// float -> rgba32f) whatever the channel count.
ContainerFormat default_container_format(int channels, PixelType type, bool srgb);

// Appends the texels of `image` in `format` to *out (row 0 first, tightly packed).
// Errors: InvalidArgument (channel mapping). Cost: one pass over the image.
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
};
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
};

// `texgen mipmap IN -o OUT.ktx2|OUT.dds`: reads IN whole, decodes it to linear light
// (options.colorspace, the file's tag, or data for normal maps), applies the NaN
// policy, builds the chain with build_mip_chain (options.mip: filter, wrap, alpha,
// coverage, normal_map, max_levels), encodes every level for the format (sRGB for
// rgba8-srgb, linear light otherwise; normals 0.5n + 0.5) and writes the container
// atomically. Unused options: type, compression, tile, levels_as_files, update.
// Errors: those of read_image, InvalidArgument (format/channels, bad options),
// NonFiniteData, OutputError. Memory: the input as float plus a third for the chain.
Result<MakeTextureReport> make_container_texture(const std::string& input,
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
Status write_cube_container(const std::string& path, const EnvImage& linear_premultiplied,
                            const CubeContainerOptions& options, const Executor& exec);
// The same for a mip chain the caller made (levels[0] is level 0; the levels must
// follow the floor rule; options.mipmap is ignored), e.g. a prefiltered radiance chain
// (texkit/envmap/prefilter.h). The levels are encoded in place.
Status write_cube_container(const std::string& path, std::vector<EnvImage> levels,
                            const CubeContainerOptions& options, const Executor& exec);

}  // namespace texkit
