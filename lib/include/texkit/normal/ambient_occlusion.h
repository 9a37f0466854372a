// texkit/normal/ambient_occlusion.h: ambient occlusion of a height field.
//
// The height field is h(x, y) = value * height_scale in texel units (as normalmap.h),
// sampled bilinearly between texel centres, with the wrap mode outside the image
// (Repeat, Clamp or Mirror; Black is refused). The occlusion is the cosine-weighted
// visible fraction of the upper hemisphere around the geometric up vector (0, 0, 1),
// counting only occluders within a horizontal distance `radius` texels:
//     AO = (1 / pi) * integral over the hemisphere of V(w) cos(theta) dw
// For a height field a direction at azimuth phi and elevation e is blocked iff
// e < horizon(phi) = max(0, max_{0 < t <= R} atan((h(p + t d) - h(p)) / t)), so
//     AO = (1 / 2 pi) * integral_0^{2 pi} cos^2(horizon(phi)) dphi.
// A flat field gives exactly 1; AO is in [0, 1].
#pragma once

#include <string>
#include <vector>

#include "texkit/core/exec.h"
#include "texkit/core/export.h"
#include "texkit/core/image.h"
#include "texkit/core/result.h"
#include "texkit/core/wrap.h"
#include "texkit/mip/mipmap.h"
#include "texkit/normal/normalmap.h"

TEXKIT_PUBLIC_BEGIN
namespace texkit {

struct AmbientOcclusionOptions {
    int directions = 16;  // azimuths phi_k = 2 pi (k + 0.5) / directions
    float radius = 16.f;  // texels, > 0
    int steps =
        0;  // samples per direction at t = R * i / steps, i = 1..steps; 0: ceil(2 R)
    WrapMode wrap = WrapMode::Clamp;
    double height_scale = 1.0;  // texel units per stored unit
};

// Horizon-based AO (the integral above with `directions` azimuths and `steps` samples
// of the horizon per azimuth) of a one-channel height field, as a one-channel image.
// Cost: O(W * H * directions * steps) bilinear lookups. Errors: InvalidArgument.
Result<Image> ambient_occlusion(ConstImageView height,
                                const AmbientOcclusionOptions& options,
                                const Executor& exec);

// Brute-force reference: `azimuths` x `elevations` cosine-weighted stratified rays per
// texel (elevation strata equal in sin^2, i.e. equal cosine-weighted solid angle),
// each ray marched in steps of `step` texels out to the radius and tested against the
// bilinear height field. Slow (meant for small fields in tests and the accuracy table).
Result<Image> ambient_occlusion_reference(ConstImageView height,
                                          const AmbientOcclusionOptions& options,
                                          int azimuths, int elevations, double step,
                                          const Executor& exec);

}  // namespace texkit
TEXKIT_PUBLIC_END
