// texkit/mip/mipmap.h: mip chains in memory.
//
// Level l of a W x H image is max(1, floor(W / 2^l)) x max(1, floor(H / 2^l)), down to
// 1 x 1 (the floor rule). Each level is resampled from the previous one with the
// separable filters of texkit/core/filter.h: texel-centred (no half-texel shift), and odd
// sizes keep every row and column (polyphase weights). The caller supplies linear-light
// data; colour conversion is texkit/core/color.h's job (make_texture does both).
#pragma once

#include <cstddef>
#include <optional>
#include <string_view>
#include <vector>

#include "texkit/core/exec.h"
#include "texkit/core/export.h"
#include "texkit/core/filter.h"
#include "texkit/core/image.h"
#include "texkit/core/result.h"
#include "texkit/core/wrap.h"

TEXKIT_PUBLIC_BEGIN
namespace texkit {

struct LevelSize {
    int width = 0, height = 0;
};
int mip_level_count(int width, int height);  // floor(log2(max(w, h))) + 1
LevelSize mip_level_size(int width, int height, int level);

enum class NanPolicy { Refuse, Black, Neighbors };
std::optional<NanPolicy> parse_nan_policy(std::string_view name);  // "refuse"...
std::string_view to_string(NanPolicy policy);

struct NonFiniteStats {
    size_t count = 0;  // non-finite values (NaN or +-Inf), counted per channel
    int first_x = -1, first_y = -1, first_channel = -1;  // first in row-major order
};
// Counts NaN/Inf values. Deterministic; cost one pass over the image.
NonFiniteStats find_nonfinite(ConstImageView image, const Executor& exec);
// Replaces non-finite values: Black -> 0; Neighbors -> the mean of the finite values of
// the same channel among the 8 neighbours (0 if none). Refuse leaves the image alone.
void repair_nonfinite(ImageView image, NanPolicy policy, const Executor& exec);

struct MipmapOptions {
    FilterKind filter = FilterKind::Box;
    WrapMode wrap_s = WrapMode::Clamp;  // horizontal
    WrapMode wrap_t = WrapMode::Clamp;  // vertical
    int alpha_channel = -1;             // index of alpha, -1 for none
    bool premultiply = true;            // input has straight alpha: filter colour * alpha
    // Alpha-test coverage preservation: > 0 enables. Each level's alpha is scaled so
    // that the fraction of texels with alpha > cutoff equals level 0's.
    float alpha_coverage_cutoff = 0.f;
    // Channels 0..2 hold decoded unit vectors (not 0.5n + 0.5): each level is
    // renormalised after filtering (filtering itself uses the unnormalised mean).
    bool normal_map = false;
    int max_levels = 0;  // 0: down to 1x1
};

// Builds levels 1.. of the chain (level 0 is the input and is not copied): returns
// levels[0] = level 1. Values of alpha, premultiplication and normal renormalisation
// are as stored in a file (straight alpha, unit normals). Errors: InvalidArgument.
Result<std::vector<Image>> build_mip_chain(ConstImageView level0,
                                           const MipmapOptions& options,
                                           const Executor& exec);

// Fraction of texels whose alpha (channel alpha_channel) * scale > cutoff.
double alpha_coverage(ConstImageView image, int alpha_channel, float cutoff,
                      float scale = 1.f);

}  // namespace texkit
TEXKIT_PUBLIC_END
