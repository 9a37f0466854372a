// texkit/jobs/input.h: the one input path and the one set of output tags of every
// file-to-file job (texgen mipmap/ripmap/sat/normal/ao, the KTX2/DDS containers,
// texconv). Each job used to carry its own copy of "read -> alpha -> colour space ->
// NaN check/repair -> linearise -> decode normals -> premultiply" and its own tag
// writing; they had drifted (issue 15). The contract is docs/conventions.md
// ("Colour, tags and metadata").
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "texkit/core/exec.h"
#include "texkit/core/export.h"
#include "texkit/core/result.h"
#include "texkit/io/io.h"
#include "texkit/io/texture_output.h"
#include "texkit/mip/mipmap.h"

TEXKIT_PUBLIC_BEGIN
namespace texkit {

// How a job reads its input.
struct InputOptions {
    std::string colorspace;  // of the colour channels; "" = the file's (default_colorspace)
    int alpha_channel = -2;  // -2: the file's alpha (if any), -1: none, else the index
    NanPolicy nan = NanPolicy::Refuse;
    ReadLimits limits;
    // Channels 0..2 hold 0.5 n + 0.5: the input is data (never colour-converted) and
    // prepare_input decodes it to n = 2 v - 1. Needs 3 or more channels.
    bool normal_map = false;
    // prepare_input multiplies straight colour by alpha (true), or leaves alpha as
    // stored (false: the caller's mip builder premultiplies, or alpha is not colour).
    bool premultiply = true;
};

// What the header and the options decide before any pixel is read.
struct InputDecision {
    std::string colorspace;      // canonical (texkit/core/color.h); "data" for normal maps
    int alpha_channel = -1;      // -1: none
    bool premultiplied = false;  // the file stores premultiplied (associated) colour
};
// Errors: InvalidArgument (alpha index past the channels), UnsupportedInput
// (normal_map with fewer than 3 channels).
Result<InputDecision> decide_input(const ImageInfo& info, const InputOptions& options);

// The one wording of a refused NaN/Inf input (ErrorCode::NonFiniteData):
// "PATH: N non-finite values (NaN/Inf)[ in level L], the first at x=X y=Y channel C;
// use --nan black or --nan neighbors to repair them". `level` < 0 leaves it out.
Error nonfinite_error(const std::string& path, const NonFiniteStats& stats, int level = -1);
// The one wording of the warning after a repair: "repaired N non-finite values (POLICY)".
std::string nonfinite_repaired_warning(size_t count, NanPolicy policy);

// Checks `image` against the policy: NonFiniteData (nonfinite_error) under Refuse,
// otherwise repairs in place and returns the number of values repaired (0: none found).
Result<size_t> apply_nan_policy(ImageView image, NanPolicy policy, const std::string& path,
                                const Executor& exec, int level = -1);

// The one file hasher (the texkit:hash of every output, `--update`): hex XXH3-64 of
// the file's bytes followed by `key` (the canonical text of the options that change the
// output). Cost: one sequential read of the file. Errors: InputUnreadable.
Result<std::string> hash_file(const std::string& path, std::string_view key);

// The input read whole and made ready for filtering: values in linear light (colour
// channels; data is left as stored), NaN policy applied, normals decoded, straight
// alpha premultiplied when options.premultiply.
struct PreparedInput {
    Image image;
    ImageInfo info;
    InputDecision decision;
    size_t nonfinite_repaired = 0;
};
// Errors: those of read_image and decide_input, NonFiniteData, colour conversion
// errors (an unknown space). Cost: one read, O(texels) work, parallel through `exec`.
Result<PreparedInput> prepare_input(const std::string& path, const InputOptions& options,
                                    const Executor& exec);

// Formats whose values are linear light by definition (OpenEXR, Radiance HDR): a job
// always writes linear values there (or data), never sRGB-encoded ones.
bool is_linear_format(const std::string& path);

// OutputTags, output_attributes and the one output path: texkit/io/texture_output.h.

}  // namespace texkit
TEXKIT_PUBLIC_END
