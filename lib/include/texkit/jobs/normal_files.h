// texkit/jobs/normal_files.h: the file-to-file jobs of the normal family, behind
// `texgen normal` and `texgen ao`. The in-memory maths (height_to_normals,
// encode_normals, build_normal_mip_chain, ambient_occlusion) is in texkit/normal/.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "texkit/core/exec.h"
#include "texkit/core/export.h"
#include "texkit/core/result.h"
#include "texkit/io/io.h"
#include "texkit/normal/ambient_occlusion.h"
#include "texkit/normal/normalmap.h"

TEXKIT_PUBLIC_BEGIN
namespace texkit {

// The file pipeline behind `texgen normal`: read (read_image, values as stored: height
// is data), check NaN/Inf, extract the height channel (or decode a normal map), bake,
// optionally build the mip chain, encode, write atomically (write_image, or
// TiledTextureWriter with --mipmap). The output's metadata records the convention:
//   texkit:normal_convention = "opengl" | "directx", texkit:normal_encoding =
//   "0.5n+0.5", texkit:normal_channels = "xyz" | "xy" (+ ",toksvig" / ",roughness"),
//   texkit:normal_kernel, texkit:height_scale, texkit:wrap, and an ImageDescription
//   sentence saying the same (the only text PNG and TIFF keep for sure).
enum class NormalSource { Height, Normal };
std::optional<NormalSource> parse_normal_source(std::string_view name);  // "height"...
std::string_view to_string(NormalSource source);

struct NormalMapFileOptions {
    NormalSource source = NormalSource::Height;
    HeightChannel channel = HeightChannel::Auto;  // for Height
    NormalMapOptions normal;                      // kernel, convention, wrap, scale
    NormalConvention input_convention = NormalConvention::OpenGL;  // for Normal
    bool two_channel = false;
    bool dither = false;  // 8/16-bit outputs only
    // Auto: half for .exr, uint16 for .tif/.tiff, uint8 otherwise. Integer types are
    // quantised by texkit (round to nearest, or stochastic with dither) before writing.
    PixelType type = PixelType::Auto;
    bool mipmap = false;   // needs a format that holds mip levels (.exr, .tif)
    NormalMipOptions mip;  // filter, variance channel (wrap: normal.wrap)
    NanPolicy nan = NanPolicy::Refuse;
    std::string compression;  // "" = the format's default
    int tile = 64;            // tile size of --mipmap output
    ReadLimits limits;
};

struct NormalMapFileReport {
    int width = 0, height = 0;
    int channels = 0;  // written
    int levels = 1;
    PixelType type = PixelType::Auto;  // resolved
    std::string height_channel;        // what was used ("r", "luminance", "normal map")
    size_t nonfinite_repaired = 0;
    std::vector<std::string> warnings;
    double seconds = 0;
};

// Errors: those of read_image and the writers (InputNotFound, InputUnreadable,
// ResourceLimit, OutputError), UnsupportedInput (colour height without a channel),
// InvalidArgument (options, a channel the file lacks, --mipmap to a single-level
// format), NonFiniteData (NaN/Inf with NanPolicy::Refuse: count and first position).
// Peak memory for W x H: the input as float, 3 floats per texel of normals (encoded in
// place), plus the mip chain (a third more; two chains with a variance channel).
Result<NormalMapFileReport> make_normal_map_file(const std::string& input,
                                                 const std::string& output,
                                                 const NormalMapFileOptions& options,
                                                 const Executor& exec);

// The file pipeline behind `texgen ao`: read the height (data, as normalmap.h), pick
// the channel (HeightChannel rules of extract_height), check NaN/Inf, bake, write one
// channel atomically ("Y"), with texkit:ao_directions, texkit:ao_radius,
// texkit:ao_steps, texkit:height_scale and texkit:wrap in the metadata.
struct AmbientOcclusionFileOptions {
    HeightChannel channel = HeightChannel::Auto;
    AmbientOcclusionOptions ao;
    PixelType type = PixelType::Auto;  // Auto: half for .exr, uint16 for .tif, else uint8
    NanPolicy nan = NanPolicy::Refuse;
    std::string compression;
    ReadLimits limits;
};
struct AmbientOcclusionFileReport {
    int width = 0, height = 0;
    PixelType type = PixelType::Auto;
    std::string height_channel;
    double min_ao = 1, mean_ao = 1;
    size_t nonfinite_repaired = 0;
    std::vector<std::string> warnings;
    double seconds = 0;
};
// Errors as make_normal_map_file.
Result<AmbientOcclusionFileReport> make_ambient_occlusion_file(
    const std::string& input, const std::string& output,
    const AmbientOcclusionFileOptions& options, const Executor& exec);

}  // namespace texkit
TEXKIT_PUBLIC_END
