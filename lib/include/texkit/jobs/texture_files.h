// texkit/jobs/texture_files.h: files for the sampling structures texkit writes itself
// (OpenEXR API directly: OpenImageIO does not write rip-maps or 32-bit integer tables).
//
// - Rip-map: a tiled OpenEXR with RIPMAP_LEVELS and ROUND_DOWN (the floor rule), every
//   level (i, j) present as OpenEXR requires; levels outside a --max-aniso band hold
//   constant zero tiles (a few bytes each after compression) and are marked by the int
//   attribute "texkit:ripmapMaxDelta" (|i - j| <= delta are real). OIIO reads these
//   files (level 0 and, as OIIO maps rip levels, its own subset).
// - Summed-area table: a scanline OpenEXR of 32-bit UINT channels holding the SAT's
//   local table plus the quantisation parameters as attributes; the layout is specified
//   in docs/sat-format.md so that other tools can read it.
// Writers are atomic (temporary file + rename, see io.h AtomicFile).
#pragma once

#include <string>
#include <vector>

#include "texkit/core/export.h"
#include "texkit/core/result.h"
#include "texkit/io/io.h"
#include "texkit/mip/ripmap.h"
#include "texkit/mip/sat.h"
#include "texkit/sample/sampler.h"

TEXKIT_PUBLIC_BEGIN
namespace texkit {

struct RipmapWriteOptions {
    PixelType type = PixelType::Half;  // Half or Float (OpenEXR holds no 8/16-bit ints)
    std::string compression =
        "zip";  // none, rle, zips, zip, piz, pxr24, b44, b44a, dwaa, dwab
    int tile = 64;
    std::vector<std::string> channel_names;  // default R,G,B,A / Y,A / Y / channelN
    std::vector<std::pair<std::string, std::string>> attributes;  // extra string metadata
    int threads = 1;  // OpenEXR compression threads, the Executor rule: <= 0 one per
                      // core, 1 none (the jobs pass their Executor's count)
};
// Errors: InvalidArgument (empty rip-map, bad type/compression), OutputError.
Status write_ripmap_exr(const std::string& path, const Ripmap& ripmap,
                        const RipmapWriteOptions& options = {});
// Errors: InputNotFound, InputUnreadable, UnsupportedInput (not a ROUND_DOWN rip-map),
// ResourceLimit.
Result<Ripmap> read_ripmap_exr(const std::string& path, const ReadLimits& limits = {});

struct SatWriteOptions {
    std::string compression = "zip";
    std::vector<std::string> channel_names;
    std::vector<std::pair<std::string, std::string>> attributes;
    int threads = 1;  // as RipmapWriteOptions::threads
};
Status write_sat_exr(const std::string& path, const SummedAreaTable& sat,
                     const SatWriteOptions& options = {});
// Errors as read_ripmap_exr; UnsupportedInput for a file that is not a texkit SAT.
Result<SummedAreaTable> read_sat_exr(const std::string& path,
                                     const ReadLimits& limits = {});

// File to file, the engines behind `texgen ripmap` and `texgen sat`. The input is read
// whole, converted to linear light (colour channels; `data` and normal maps are not
// converted), checked for NaN/Inf (refused with the count and first position, or
// repaired), and straight alpha is premultiplied: both outputs are linear and
// premultiplied, as OpenEXR files are by convention.
struct MakeRipmapOptions {
    RipmapOptions rip;  // filter, wraps, coverage, normal_map, max_aniso
    NanPolicy nan = NanPolicy::Refuse;
    std::string colorspace;  // input space; "" = from the file
    int alpha_channel = -2;  // -2: from the file, -1: none
    RipmapWriteOptions write;
    ReadLimits limits;
};
struct MakeRipmapReport {
    int width = 0, height = 0, channels = 0, levels_x = 0, levels_y = 0;
    int levels_kept = 0;
    size_t texels = 0;  // texels stored in kept levels
    std::string input_colorspace;
    int alpha_channel = -1;
    size_t nonfinite_repaired = 0;
    double seconds = 0;
};
// Errors: those of read_image and write_ripmap_exr, NonFiniteData, InvalidArgument.
Result<MakeRipmapReport> make_ripmap_file(const std::string& input,
                                          const std::string& output,
                                          const MakeRipmapOptions& options,
                                          const Executor& exec);

struct MakeSatOptions {
    NanPolicy nan = NanPolicy::Refuse;
    std::string colorspace;
    int alpha_channel = -2;
    SatWriteOptions write;
    ReadLimits limits;
};
struct MakeSatReport {
    int width = 0, height = 0, channels = 0;
    std::string input_colorspace;
    int alpha_channel = -1;
    size_t nonfinite_repaired = 0;
    std::vector<double> offsets, scales;
    double seconds = 0;
};
Result<MakeSatReport> make_sat_file(const std::string& input, const std::string& output,
                                    const MakeSatOptions& options, const Executor& exec);

enum class TextureFileKind { Image, MipMapped, Ripmap, Sat };
std::string_view to_string(TextureFileKind kind);  // "image", "mipmap", "ripmap", "sat"
// Looks at the header only. Errors: InputNotFound, InputUnreadable, ResourceLimit (the
// header declares more pixels than limits allow; checked before any decoder opens it).
Result<TextureFileKind> probe_texture_file(const std::string& path,
                                           const ReadLimits& limits = {});

struct TextureLoadOptions {
    ReadLimits limits;
    // Colour space of the file's colour channels ("" = the file's tag / default, see
    // io.h default_colorspace); texels are converted to linear for filtering. Rip-map
    // and SAT files are linear already and never converted.
    std::string colorspace;
    int alpha_channel = -2;  // -2: from the file; -1: none
    // NaN/Inf texels of plain and mip-mapped images (every level is checked): Refuse ->
    // NonFiniteData naming the count and the first one; Black / Neighbors repair them
    // (mipmap.h repair_nonfinite). SAT files cannot hold them; rip-maps are not checked.
    NanPolicy nan = NanPolicy::Refuse;
};
// Loads any file for sampling: a SAT, a rip-map, a mip-mapped file (all levels, if
// they follow the floor rule; level 0 only otherwise) or a plain image.
Result<SamplerTexture> load_sampler_texture(const std::string& path,
                                            const TextureLoadOptions& options = {},
                                            TextureFileKind* kind = nullptr,
                                            ImageInfo* info = nullptr);

}  // namespace texkit
TEXKIT_PUBLIC_END
