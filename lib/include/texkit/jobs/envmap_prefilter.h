// texkit/jobs/envmap_prefilter.h: the file-to-file prefiltering job behind
// `texconv IN --prefilter radiance|irradiance|sh9 -o OUT` (docs/envmap.md).
//
// Outputs:
//   radiance    .ktx2 / .dds cube with the whole mip chain (level i = roughness r_i),
//               rgba16f (default) or rgba32f, linear light
//   irradiance  .ktx2 / .dds cube (one level), or .exr / .hdr in any cube layout
//               (default faces: NAME_px.exr ...), linear light, E / pi
//   sh9         .json: {"coefficients": [[r, g, b], ... 9], "order": [...], ...}
// The input is read with read_env (any layout), decoded to linear light (the file's
// colour space or `colorspace`), NaN/Inf handled by `nan`, straight alpha
// premultiplied; the orientation (--up/--flip/--rotate) is applied by a first
// resampling to a cube of the input's own resolution. Every output is written
// atomically (nothing is left behind on error).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "texkit/core/export.h"
#include "texkit/envmap/prefilter.h"
#include "texkit/io/containers.h"
#include "texkit/jobs/envmap_io.h"

TEXKIT_PUBLIC_BEGIN
namespace texkit {

enum class PrefilterKind { Radiance, Irradiance, Sh9 };
std::optional<PrefilterKind> parse_prefilter_kind(std::string_view name);  // radiance|...
std::string_view to_string(PrefilterKind kind);

struct EnvPrefilterJob {
    std::string input, output;
    std::optional<EnvLayout> from_layout;
    std::optional<EnvLayout> layout;  // irradiance image outputs only (default faces)
    PrefilterKind kind = PrefilterKind::Radiance;
    EnvOrientation orientation;
    RadianceOptions radiance;
    IrradianceOptions irradiance;
    std::optional<ContainerFormat> format;  // rgba16f (default) or rgba32f
    DdsHeader dds_header = DdsHeader::Auto;
    std::string colorspace;  // of the input; "" = the file's (default_colorspace)
    NanPolicy nan = NanPolicy::Refuse;
    ReadLimits limits;
};

struct EnvPrefilterResult {
    EnvFileInfo input;
    int face_size = 0;              // of level 0 (cube outputs)
    std::vector<double> roughness;  // radiance: r_i per level
    std::vector<int> samples;       // radiance: samples per texel per level
    Sh9 sh;                         // sh9
    std::vector<std::string> outputs;
    size_t nonfinite_repaired = 0;
};

// Errors: those of read_env; InvalidArgument (output kind does not fit, format not
// rgba16f/rgba32f, bad sizes); NonFiniteData; OutputError.
Result<EnvPrefilterResult> make_prefiltered_envmap_file(const EnvPrefilterJob& job,
                                                        const Executor& exec);

// `texgen brdf-lut -o lut.exr`: brdf_lut written as a float OpenEXR (or any float format
// OIIO writes) with channels R (scale) and G (bias), row 0 = the file's first row
// (roughness (0.5)/size), and the attribute "texkit:brdf_lut" naming the visibility
// term ("schlick-ggx" or "height-correlated"). Atomic. Errors: InvalidArgument (bad
// options, output not .exr/.hdr/.tif), OutputError.
Status make_brdf_lut_file(const std::string& path, const BrdfLutOptions& options,
                          const Executor& exec);

}  // namespace texkit
TEXKIT_PUBLIC_END
