// texkit/jobs/noise_file.h: the file job of the noise family, behind `texgen noise -o`.
// The field itself (plan_noise, render_noise) is texkit/noise/noise.h.
#pragma once

#include <string>
#include <vector>

#include "texkit/core/exec.h"
#include "texkit/core/export.h"
#include "texkit/core/result.h"
#include "texkit/io/io.h"
#include "texkit/noise/noise.h"

TEXKIT_PUBLIC_BEGIN
namespace texkit {

struct NoiseFileOptions {
    NoiseOptions noise;  // the field and its grid (width, height, depth > 1: a volume)
    NoiseOutputOptions output;  // raw / ramp / dither of the stored values
    double z_texel = 0.5;       // the slice of a 2D output, in texels (slice k: k + 0.5)
    PixelType type = PixelType::Auto;  // Auto: the format's usual type (io.h)
    std::string compression;           // "" = the format's default
};

struct NoiseFileReport {
    NoisePlan plan;                    // what plan_noise resolved (octaves, periods, range)
    double seconds = 0;                // rendering only, not the write
    PixelType type = PixelType::Auto;  // stored (2D outputs; volumes: as requested)
};

// Plans, renders and writes the noise atomically. 2D: one image through write_texture
// (texture_output.h), tagged colorspace "data" (noise, and a ramp's colours stored as
// given, imply no transfer function). A volume (depth > 1): one subimage per slice of
// an OpenEXR or TIFF, with "texkit:volume_depth". Both carry "texkit:noise" and an
// ImageDescription with the field's parameters. Errors: those of plan_noise and
// render_noise (InvalidArgument with Error::option, ResourceLimit), InvalidArgument
// (option "depth") for a volume to a format without subimages, and the writers'
// OutputError; the output is never half-written.
Result<NoiseFileReport> make_noise_file(const std::string& output,
                                        const NoiseFileOptions& options,
                                        const Executor& exec);

}  // namespace texkit
TEXKIT_PUBLIC_END
