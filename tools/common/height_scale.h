// --height-scale / --height-range / --texel-size, the height unit of every tool that
// reads a height map (texgen normal, texgen ao; texkit/normal/normalmap.h for the maths).
//
// A stored height value v (read as [0, 1]) stands for h = v * S texels:
//   --height-scale S                     S directly (default 1)
//   --height-range H --texel-size T      world units: S = H / T (both > 0, together)
// Giving --height-scale together with --height-range is an InvalidArgument error.
#pragma once

#include <CLI/CLI.hpp>

#include "texkit/core/result.h"

namespace texkit_cli {

struct HeightScaleFlags {
    double height_scale = 1.0;
    double height_range = 0.0;
    double texel_size = 0.0;
};

// Adds the three options to `sub`, parsed into *flags (which must outlive parsing).
void add_height_scale_options(CLI::App& sub, HeightScaleFlags* flags);

struct HeightScale {
    double scale = 1.0;  // S, texels per stored unit
    bool given = false;  // whether any of the three options was given
};
// The scale the options say, after parsing `sub`. Errors: InvalidArgument, one line
// naming the flags.
texkit::Result<HeightScale> resolve_height_scale(const HeightScaleFlags& flags,
                                                 const CLI::App& sub);

}  // namespace texkit_cli
