// texkit/jobs/texture.h: file to mip-mapped texture file, the engine behind `texgen mipmap`
// (texkit's counterpart of OIIO's make_texture / maketx).
//
// Pipeline: level 0 is streamed from the input in strips of one tile row: each strip
// is linearised (texkit/core/color.h), premultiplied when alpha is straight, checked for
// NaN/Inf, written to the output as level 0 (unchanged values when nothing needs
// changing, so 8-bit in -> 8-bit out is bit-exact at level 0), and filtered into
// level 1 as it passes. Only level 1 and coarser (a third of level 0's texels) are
// ever held in memory, as float. Levels 1.. are then built in memory (texkit/mip/mipmap.h),
// converted back to the output colour space and appended. The output is written to a
// temporary file and renamed into place only on success.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "texkit/core/exec.h"
#include "texkit/core/export.h"
#include "texkit/core/result.h"
#include "texkit/io/io.h"
#include "texkit/mip/mipmap.h"

TEXKIT_PUBLIC_BEGIN
namespace texkit {

// Return false to cancel (the job then fails with ErrorCode::Cancelled).
using ProgressCallback = std::function<bool(float fraction)>;

struct MakeTextureOptions {
    MipmapOptions mip;  // filter, wrap, coverage, normal_map, max_levels
    NanPolicy nan = NanPolicy::Refuse;
    std::string colorspace;         // input space; "" = from the file (default_colorspace)
    std::string output_colorspace;  // "" = the input's; linear for OpenEXR outputs
    PixelType type = PixelType::Auto;  // Auto: the input's type (8/16-bit -> half in EXR)
    std::string compression = "zip";
    int tile_width = 64, tile_height = 64;
    bool levels_as_files = false;  // one file per level: NAME.mipN.EXT
    bool update = false;           // skip when OUT carries the same texkit:hash
    int alpha_channel = -2;        // -2: from the file, -1: no alpha, else the index
    ReadLimits limits;
    // maketx's detection flags (docs/mipmap.md), each checked in one more pass over the
    // input before anything is written (one more decode, only when a flag is set; it
    // stops at the first texel that rules out every flag given). "Equal" is exact
    // equality of the decoded input values (texkit/core/pixel_stats.h: 8/16-bit codes;
    // half/float bits): one texel a code off, or alpha 254/255, is not a match. .exr,
    // .tif and level files; KTX2/DDS outputs refuse them (InvalidArgument).
    // Every texel the same value: written as a min(tile, width) x min(tile, height)
    // texture of that value (maketx's constant texture; oiio:ConstantColor says so).
    bool constant_color_detect = false;
    // Alpha (the last channel, maketx's rule) 1 everywhere: dropped, no alpha written.
    bool opaque_detect = false;
    // Exactly 3 channels and no alpha (after opaque_detect) with R == G == B
    // everywhere: one channel, "Y". Refused with mip.normal_map (vectors, not grey).
    bool monochrome_detect = false;
    // .ktx2/.dds outputs only (texkit/io/containers.h): the container format by name
    // ("" = chosen from the input; "auto" = the BC format with the fewest bits per
    // texel meeting the bounds below, "auto-astc" the same among the ASTC block sizes;
    // ContainerTextureOptions::auto_family) and the DDS header style
    // (auto|dx10|legacy). Block formats: encoder effort (fast|normal|max), KTX2
    // Zstandard level (0 = none), per-level error measurement (level_errors).
    std::string container_format;
    std::string dds_header = "auto";
    std::string effort = "normal";
    int zstd_level = 0;
    bool measure_error = false;
    // The automatic format's bounds on level 0 (compress::ErrorBound; every one given,
    // > 0, must hold; at least one): PSNR in dB and RMSE over the stored values (8-bit
    // steps; HDR: tone-mapped units), mean angle in degrees (normal maps only).
    double min_psnr = 0;
    double max_error = 0;
    double max_angle_deg = 0;
};

// One candidate the automatic format choice tried on level 0 (faces pooled), in the
// order tried: its container format name, cost and measured error
// (compress::FormatTrial), and whether it met the bound.
struct FormatTrialReport {
    std::string format;
    double bits_per_texel = 0;
    double psnr = 0, rmse = 0, max_error = 0, mean_angle_deg = 0;
    bool meets = false;
};

struct MakeTextureReport {
    std::vector<LevelSize> levels;
    std::vector<std::string> outputs;  // files written (one, or one per level)
    bool skipped = false;              // --update found the output up to date
    std::string hash;                  // hex XXH3-64 of input bytes + options + version
    std::string input_colorspace, output_colorspace;
    PixelType type = PixelType::Auto;  // the output's pixel type
    std::string container_format;      // KTX2/DDS (texkit/io/containers.h): "rgba8"...
    int alpha_channel = -1;
    bool output_premultiplied = false;
    size_t nonfinite_repaired = 0;
    // What the detection flags found and applied (MakeTextureOptions::*_detect).
    bool constant_color = false;  // written as a constant tile
    bool dropped_alpha = false;   // opaque alpha dropped
    bool monochrome = false;      // written as one channel
    double seconds = 0;
    std::vector<std::string> warnings;
    // Block-compressed containers with error measurement (texkit/compress/compress.h
    // LevelError, level 0 first; faces pooled for cubes): PSNR in dB over the stored
    // values, max error in 8-bit steps, normal maps' mean / max angle in degrees.
    struct LevelQuality {
        double psnr = 0, max_error = 0, mean_angle_deg = 0, max_angle_deg = 0;
    };
    std::vector<LevelQuality> level_errors;
    // Automatic format: every candidate tried (the choice is container_format; when
    // none met the bound it is the uncompressed format, which is exact for 8-bit data).
    std::vector<FormatTrialReport> format_trials;
};

// The output's extension chooses the writer: .ktx2/.dds go to make_container_file
// (texkit/io/containers.h; --update is refused there: those files cannot record
// texkit:hash), every other format to the tiled (or --levels-as-files) path above.
// Errors: those of ImageReader::open and the writers, NonFiniteData (NaN/Inf found
// with NanPolicy::Refuse: the message gives the count and the first position),
// InvalidArgument (bad options), Cancelled.
Result<MakeTextureReport> make_mipmap_file(const std::string& input,
                                           const std::string& output,
                                           const MakeTextureOptions& options,
                                           const Executor& exec,
                                           const ProgressCallback& progress = {});

// The texkit:hash make_mipmap_file would record for this input, output name and
// options, without doing the work.
Result<std::string> texture_hash(const std::string& input, const std::string& output,
                                 const MakeTextureOptions& options);

// The file name of level `level` under --levels-as-files ("a/b.png" -> "a/b.mip2.png").
std::string level_file_name(const std::string& output, int level);

}  // namespace texkit
TEXKIT_PUBLIC_END
