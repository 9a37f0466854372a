// texkit/io/texture_output.h: the one output path of every texture a texkit job writes
// (texgen mipmap level files, normal, ao, noise, brdf-lut; texconv's environment and
// prefiltered outputs; the streamed chains of texgen mipmap and the rip-map writer end
// with its check). The contract is docs/conventions.md ("Colour, tags and metadata"):
//
// - every tag comes from OutputTags, in one order: wrapmodes, oiio:ColorSpace, Software,
//   texkit:filter, texkit:hash, texkit:colorspace, texkit:normalmap; then maketx's
//   oiio:ConstantColor (an image of one value per channel) and oiio:AverageColor (the
//   mean of every channel of level 0 as stored, "v0,v1,...": maketx's format); then
//   the job's own attributes (WriteOptions::attributes);
// - the file is written through the one atomic writer (io.h AtomicFile): to a temporary
//   beside the destination, renamed into place only after the check below passed;
// - the header is reopened before the rename: it must declare exactly the levels
//   written, at the size written, or the file is not published (ErrorCode::Internal);
// - the type reported is the type the file stores (OIIO's TIFF writer, for one, stores
//   half as float), read back from that header.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "texkit/core/exec.h"
#include "texkit/core/export.h"
#include "texkit/core/image.h"
#include "texkit/core/pixel_stats.h"
#include "texkit/core/result.h"
#include "texkit/io/io.h"

TEXKIT_PUBLIC_BEGIN
namespace texkit {

// OIIO's/OCIO's name of a texkit colour space, the value of oiio:ColorSpace:
// srgb -> "sRGB", linear -> "Linear", data -> "Raw", gammaN -> "GammaN"; other (OCIO)
// names unchanged.
std::string oiio_colorspace_name(const std::string& colorspace);

// The tags every output carries (docs/conventions.md), from what the stored values
// are. Empty fields are left out.
struct OutputTags {
    std::string colorspace;   // of the stored values (canonical): required
    std::string filter;       // texkit:filter
    std::string hash;         // texkit:hash (hash_file)
    std::string wrapmodes;    // OIIO's "wrapmodes" ("periodic,clamp")
    bool normal_map = false;  // texkit:normalmap = "1"
};
// wrapmodes, oiio:ColorSpace, Software, then the non-empty others, texkit:colorspace.
std::vector<std::pair<std::string, std::string>> output_attributes(const OutputTags& tags);

struct TextureOutputOptions {
    OutputTags tags;  // tags.colorspace is required (InvalidArgument when empty)
    // Type (Auto: the format's default), compression, channel names, alpha; its
    // attributes are the job's own and follow the tags.
    WriteOptions write;
    // One level: 0 writes a scanline file, N > 0 square tiles of N. Several levels:
    // the tile size of the mip-mapped file (0: 64).
    int tile = 0;
    int threads = 1;  // OpenEXR compression threads (the Executor rule of io.h)
};

// What the file that was written declares, read back from its header.
struct WrittenTexture {
    std::string path;
    PixelType type = PixelType::Auto;  // as stored
    int levels = 1;                    // mip levels of subimage 0
    int width = 0, height = 0, channels = 0;
};

// maketx's colour statistics of level 0 as stored: oiio:ConstantColor (when
// stats.constant(): the value of each channel) then oiio:AverageColor (the mean of
// each channel), each "v0,v1,..." in shortest round-trip float text (maketx's form).
// Empty when no texel was added.
std::vector<std::pair<std::string, std::string>> color_stat_attributes(
    const PixelStats& stats);

// Adds color_stat_attributes(stats) to the header of a finished tiled (mip-mapped)
// OpenEXR or TIFF at `path`: for writers that stream level 0 into a header written
// before its pixels were read (texgen mipmap's one-file chain). Call it on the
// temporary before check_written_texture and the rename.
//   OpenEXR: the header cannot grow in place (the chunk table and chunks follow it), so
//   the file is copied chunk by chunk, still compressed (OpenEXR's Core API; no pixel
//   is decoded), behind a new header; cost: one read and one write of the file.
//   TIFF: the lines go into directory 0's ImageDescription as write_texture puts them;
//   libtiff rewrites that directory at the end of the file (a few hundred bytes).
// Errors: OutputError (cannot read or rewrite; the file is left as it was),
// InvalidArgument (neither a tiled OpenEXR nor a TIFF).
Status add_color_stats_to_file(const std::string& path, const PixelStats& stats);

// Values of `image` outside [0, 1] (every channel; NaN counts too): what an 8/16-bit
// output clips. Cost: one pass, parallel through `exec`.
size_t count_clipped(ConstImageView image, const Executor& exec);
// The one wording of the clip warning of every job (texgen mipmap, texconv): "N values
// of level 0 are outside [0, 1] and were clipped to fit TYPE (write .exr or --type
// half|float to keep them)".
std::string clipped_warning(size_t count, PixelType stored);
inline bool is_integer_pixel_type(PixelType t) {
    return t == PixelType::UInt8 || t == PixelType::UInt16;
}

// Writes `levels` (level 0 first) as one file: one view is a plain image, several a
// tiled mip-mapped file (.exr or .tif: floor-rule sizes, level l+1 of level l's
// floor-halved size). Errors: InvalidArgument (no level, no colour space, sizes off the
// floor rule, several levels into a format that holds one), OutputError (write_image /
// TiledTextureWriter), Internal (the written header disagrees; nothing is published).
// Cost: the write, plus one header read.
Result<WrittenTexture> write_texture(const std::string& path,
                                     const std::vector<ConstImageView>& levels,
                                     const TextureOutputOptions& options);

// The check write_texture ends with, for writers that stream their levels themselves:
// reopens `path`'s header and requires `levels` mip levels (0: do not check the count)
// with level 0 of width x height. Call it on the temporary before renaming, or on the
// published file (the caller then removes it on failure). Errors: InputUnreadable (the
// file does not reopen), Internal (a mismatch, named).
Result<WrittenTexture> check_written_texture(const std::string& path, int levels, int width,
                                             int height);

}  // namespace texkit
TEXKIT_PUBLIC_END
