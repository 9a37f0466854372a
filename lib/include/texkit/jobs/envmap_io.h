// texkit/jobs/envmap_io.h: reading and writing environment maps in every layout, and the
// whole file-to-file conversion behind `texconv` (docs/envmap.md).
//
// File naming for the `faces` layout: a path containing "{face}" is a pattern
// ("sky_{face}.exr" -> sky_px.exr ... sky_nz.exr); any other path "DIR/NAME.EXT" means
// DIR/NAME_px.EXT ... DIR/NAME_nz.EXT. On input, naming one face file (sky_px.exr)
// also selects its five siblings.
//
// Metadata written: every output carries "texkit:envlayout" (the layout name) and
// "oiio:updirection" = "y" where the format keeps string attributes; OpenEXR lat-long
// outputs also carry OpenEXR's `envmap` attribute (ENVMAP_LATLONG), which OIIO reads as
// textureformat "LatLong Environment". Cube outputs do not get envmap = ENVMAP_CUBE:
// OpenEXR's cube convention (a vertical strip with its own face rotations) is not the
// OpenGL/D3D face orientation texkit writes.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "texkit/core/exec.h"
#include "texkit/core/export.h"
#include "texkit/core/result.h"
#include "texkit/envmap/envmap.h"
#include "texkit/io/containers.h"
#include "texkit/io/io.h"
#include "texkit/io/texture_output.h"
#include "texkit/mip/mipmap.h"

TEXKIT_PUBLIC_BEGIN
namespace texkit {

// The file of one face for the `faces` layout (see above).
std::string face_file_path(const std::string& path, int face);

struct EnvFileInfo {
    EnvLayout layout = EnvLayout::LatLong;
    ImageInfo info;                  // of the (first) file read
    std::vector<std::string> paths;  // the files read (six for faces)
};

// Reads an environment map. The layout is `layout` if given (--from-layout), else
// detected: six equal square subimages -> subimages; a face-file name or pattern ->
// faces; a single image by its shape (2:1 latlong, 6:1, 1:6, 4:3, 3:4). Square and
// other shapes need an explicit layout.
// Errors: InputNotFound (a missing file or face file, named), InputUnreadable,
// UnsupportedInput (shape does not fit the layout, faces differ in size or channels,
// undetectable layout), ResourceLimit.
Result<EnvImage> read_env(const std::string& path, std::optional<EnvLayout> layout,
                          EnvFileInfo* info = nullptr, const ReadLimits& limits = {});

struct EnvWriteOptions {
    EnvLayout layout = EnvLayout::Faces;  // must fit the image's projection
    WriteOptions write;  // type, compression, channel names, alpha; its attributes follow
    // The tags every file carries (texkit/io/texture_output.h): the colour space of the
    // values written (environment maps are linear light unless the caller says).
    OutputTags tags = [] {
        OutputTags t;
        t.colorspace = "linear";
        return t;
    }();
    // Cube maps, faces layout only: each face file is a tiled mip-mapped texture whose
    // levels come from build_cube_mip_chain (seam-aware).
    bool mipmap = false;
};

// Writes `env` in options.layout. Several files (faces) are all written to temporaries
// first and renamed into place only when all six succeeded. Returns the paths written.
// Errors: InvalidArgument (layout does not fit), OutputError.
Result<std::vector<std::string>> write_env(const std::string& path, const EnvImage& env,
                                           const EnvWriteOptions& options,
                                           const Executor& exec);

// The whole conversion: read, decode to linear light (and premultiply straight alpha),
// NaN policy, resample, re-encode to the input's colour space, write.
struct EnvConvertJob {
    std::string input, output;
    std::optional<EnvLayout> from_layout;
    EnvProjection to = EnvProjection::Cube;
    std::optional<EnvLayout> layout;  // default: faces for cube, else the projection
    int size = 0;                     // 0: auto_env_size (cube: face size, latlong: width)
    bool size_pow2 = false;           // with size 0: auto_env_size rounded to the nearest
                                      // power of two (texconv --face-size auto-pow2)
    EnvConvertOptions convert;
    std::string colorspace;  // of the input; "" = the file's (default_colorspace)
    NanPolicy nan = NanPolicy::Refuse;
    PixelType type = PixelType::Auto;
    std::string compression;
    bool mipmap = false;
    // A .ktx2/.dds output holds the cube itself (layout ignored; --to cube only):
    // format and DDS header style (texkit/io/containers.h, write_cube_container).
    ContainerTextureOptions container;
    bool dry_run = false;  // read and report only, write nothing
    bool report = false;   // fill EnvJobResult::report (one extra pass over the output)
    ReadLimits limits;     // checked from the input's header (--max-pixels/--max-memory)
};
struct EnvJobResult {
    EnvFileInfo input;
    EnvLayout layout = EnvLayout::Faces;
    int size = 0;
    EnvConversionReport report;
    std::vector<std::string> outputs;
    size_t nonfinite_repaired = 0;
    // clipped_warning (texkit/io/texture_output.h) when an 8/16-bit output clipped
    // values outside [0, 1], the wording of texgen mipmap.
    std::vector<std::string> warnings;
    // .ktx2/.dds outputs: the format written and, for the automatic format, every
    // candidate tried (texkit/io/containers.h, write_cube_container).
    std::string container_format;
    std::vector<FormatTrialReport> format_trials;
};
Result<EnvJobResult> make_envmap_file(const EnvConvertJob& job, const Executor& exec);

}  // namespace texkit
TEXKIT_PUBLIC_END
