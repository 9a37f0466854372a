// Private helpers shared by the envmap_*.cpp files.
#pragma once

#include <array>
#include <cmath>
#include <optional>

#include "texkit/envmap/envmap.h"

namespace texkit {

inline constexpr double kPi = 3.14159265358979323846;

// Which component of d gives sc, tc and ma on a cube face, and with which sign:
// sc = sc_sign * d[sc_axis], tc = tc_sign * d[tc_axis], ma = ma_sign * d[ma_axis].
struct FaceAxes {
    int sc_axis, sc_sign, tc_axis, tc_sign, ma_axis, ma_sign;
};
const FaceAxes& face_axes(int face);

// Solid angle per unit parameter area (u, v in [0,1]^2 of one plane) at (u, v):
// the texel solid angle is about density / (w h). Zero outside a probe's disc.
double param_density(EnvProjection p, double u, double v);

// An EnvImage of projection p whose texels are left unset (Image::create_uninitialized):
// six w x h planes for Cube, one otherwise. Only for outputs whose every texel the
// caller writes (the resamplers and prefilters here all do). Errors: those of
// Image::create (ResourceLimit).
Result<EnvImage> allocate_env_uninitialized(EnvProjection p, int w, int h, int channels);

// convert_env's fast path (envmap_direct.cpp): lat-long -> cube for orientations that
// keep +Y up, and cube -> lat-long for any orientation, resampled straight from the
// input's texels; nullopt for every other conversion (the EnvSampler path).
std::optional<Result<EnvImage>> convert_env_direct(const EnvImage& input, EnvProjection to,
                                                   int size, const EnvOrientation& o,
                                                   const Executor& exec);

inline double dot(Dir3 a, Dir3 b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
inline Dir3 sub(Dir3 a, Dir3 b) {
    return {a.x - b.x, a.y - b.y, a.z - b.z};
}
inline Dir3 add(Dir3 a, Dir3 b) {
    return {a.x + b.x, a.y + b.y, a.z + b.z};
}
inline Dir3 scale(Dir3 a, double s) {
    return {a.x * s, a.y * s, a.z * s};
}
inline double length(Dir3 a) {
    return std::sqrt(dot(a, a));
}
inline Dir3 apply(const std::array<double, 9>& m, Dir3 d) {
    return {m[0] * d.x + m[1] * d.y + m[2] * d.z, m[3] * d.x + m[4] * d.y + m[5] * d.z,
            m[6] * d.x + m[7] * d.y + m[8] * d.z};
}
// The transpose (the inverse of a rotation or reflection).
inline Dir3 apply_transposed(const std::array<double, 9>& m, Dir3 d) {
    return {m[0] * d.x + m[3] * d.y + m[6] * d.z, m[1] * d.x + m[4] * d.y + m[7] * d.z,
            m[2] * d.x + m[5] * d.y + m[8] * d.z};
}

}  // namespace texkit
