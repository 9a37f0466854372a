// texkit/sample/lookup.h: the elementary texel lookups every sampler builds on.
//
// Coordinates are texel-space (x = u*W, y = v*H; texel (i, j) has its centre at
// (i + 0.5, j + 0.5)). Outside the image the wrap modes apply per axis; Black reads 0.
// `out` receives image.channels floats. Cost: nearest reads 1 texel, bilinear 4.
// A non-finite coordinate reads index 0 along its axis (never NaN output).
#pragma once

#include "texkit/core/export.h"
#include "texkit/core/image.h"
#include "texkit/core/wrap.h"

TEXKIT_PUBLIC_BEGIN
namespace texkit {

void nearest_lookup(ConstImageView image, double x, double y, WrapMode wrap_s,
                    WrapMode wrap_t, float* out);
void bilinear_lookup(ConstImageView image, double x, double y, WrapMode wrap_s,
                     WrapMode wrap_t, float* out);

}  // namespace texkit
TEXKIT_PUBLIC_END
