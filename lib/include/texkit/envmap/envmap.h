// texkit/envmap/envmap.h: environment maps: direction <-> texel maps, texel solid angles,
// cube-face packing, a footprint-filtered direction lookup, and the conversions between
// projections (docs/envmap.md).
//
// Conventions (../shared/REFERENCE.md section 1; every function here follows them):
// - Directions are right-handed, +Y up. A direction need not be normalised on input;
//   every function that returns one returns it normalised.
// - Lat-long (equirectangular, 2:1), texel-centred like OIIO: for (u, v) in [0,1]^2
//     phi = 2*pi*(0.5 - u), theta = pi*(0.5 - v),
//     d = (sin(phi) cos(theta), sin(theta), cos(phi) cos(theta))
//   so the top row looks up (+Y), the image centre along +Z and u = 0.25 along +X; the
//   seam u = 0/1 looks along -Z. (OpenEXR's exrenvmap puts pixel edges, not centres, on
//   the seam and the poles: half a texel different.)
// - Cube maps: faces in the order +X, -X, +Y, -Y, +Z, -Z. A direction picks the face of
//   its largest |component| (ties: z over y over x, the Vulkan rule) and (sc, tc, ma):
//     +X: (-z, -y, x)  -X: (+z, -y, -x)  +Y: (+x, +z, y)
//     -Y: (+x, -z, -y) +Z: (+x, -y, z)   -Z: (-x, -y, -z)
//   s = (sc/|ma| + 1)/2, t = (tc/|ma| + 1)/2, (s, t) = (0, 0) at the top-left of the
//   face image as stored (the OpenGL/D3D table, as DDS and KTX store faces).
// - Light probe (Debevec's angular map, as `maketx --lightprobe` reads it): a disc
//   inscribed in a square image; the centre looks along +Z, image right is +X, image up
//   (row 0) is +Y, and the distance from the centre (1 at the rim) is
//   r = acos(d.z) / pi, so the rim is -Z.
// - Mirror ball: the same disc and axes, r = sin(acos(d.z) / 2) (a chrome ball seen
//   orthographically from +Z); the rim is -Z, and resolution there is poor.
// - Octahedral: the square [-1,1]^2 with p = (d.x, d.z) / (|d.x|+|d.y|+|d.z|) for the
//   upper hemisphere (d.y >= 0, the image centre looks up, +Y); the lower hemisphere is
//   folded into the corners: p = (sign(p.x) (1 - |p.y|), sign(p.y) (1 - |p.x|)).
//   Image u = (p.x + 1)/2 (right = +X), v = (p.y + 1)/2 (down = +Z).
//
// Threading: every function is thread-safe; functions that take an Executor run rows in
// parallel and give the same bits for any thread count.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "texkit/core/exec.h"
#include "texkit/core/export.h"
#include "texkit/core/image.h"
#include "texkit/core/result.h"

TEXKIT_PUBLIC_BEGIN
namespace texkit {

struct Dir3 {
    double x = 0, y = 0, z = 0;
};
Dir3 normalize(Dir3 d);  // (0,0,0) stays (0,0,0)

// The mathematical mapping of a map (how directions land on its plane(s)).
enum class EnvProjection { LatLong, Cube, LightProbe, MirrorBall, Octahedral };
std::optional<EnvProjection> parse_env_projection(std::string_view name);
// "latlong", "cube", "lightprobe", "mirrorball", "octahedral"
std::string_view to_string(EnvProjection p);

// How a map is stored in files. For every projection other than Cube the only layout
// is the projection itself (one image); cube maps have several packings.
//   faces      six files, suffixes px nx py ny pz nz
//   strip-h    one 6N x N image, faces left to right in face order
//   strip-v    one N x 6N image, faces top to bottom in face order
//   cross-h    4N x 3N: middle row -X +Z +X -Z, +Y above +Z, -Y below +Z
//   cross-v    3N x 4N: +Y top, middle row -X +Z +X, -Y below +Z, -Z at the bottom
//              rotated 180 degrees (so that it touches -Y along a shared edge)
//   subimages  one file with six subimages (OpenEXR multi-part, multi-page TIFF)
enum class EnvLayout {
    LatLong,
    Faces,
    StripH,
    StripV,
    CrossH,
    CrossV,
    Subimages,
    LightProbe,
    MirrorBall,
    Octahedral
};
std::optional<EnvLayout> parse_env_layout(std::string_view name);
std::string_view to_string(EnvLayout layout);
EnvProjection projection_of(EnvLayout layout);
// The layout names for --help ("latlong, faces, strip-h, ...").
std::string env_layout_names();

enum class CubeFace { PosX = 0, NegX, PosY, NegY, PosZ, NegZ };
// "px", "nx", "py", "ny", "pz", "nz"
std::string_view face_suffix(int face);

// Lat-long: (u, v) of any real values -> direction (the formula extends beyond
// [0,1]^2: u wraps, v past a pole continues down the opposite meridian).
Dir3 latlong_direction(double u, double v);
// Direction -> (u, v), u in [0, 1), v in [0, 1]. At the poles u = 0.5.
void latlong_coords(Dir3 d, double* u, double* v);

struct CubeCoord {
    int face = 0;         // 0..5 in face order
    double s = 0, t = 0;  // [0,1]^2 on the face, (0,0) top-left
};
CubeCoord cube_coords(Dir3 d);
// (s, t) on `face` -> direction. s, t outside [0,1] extend the face plane (the result
// then lies on a neighbouring face): used to fill seam borders.
Dir3 cube_direction(int face, double s, double t);
// (s, t) of d projected onto the plane of `face` (d must have a positive component
// along the face axis; otherwise returns false).
bool cube_coords_on_face(Dir3 d, int face, double* s, double* t);

// Light probe, mirror ball and octahedral maps over (u, v) in [0,1]^2. *valid is set
// false where (u, v) holds no direction (outside the disc of the two probe formats).
Dir3 probe_direction(EnvProjection p, double u, double v, bool* valid);
void probe_coords(EnvProjection p, Dir3 d, double* u, double* v);

// Texel solid angles in steradians (REFERENCE.md section 1):
// cube texel (i, j) of an n x n face: with face coords [x0,x1]x[y0,y1] in [-1,1] and
// A(x, y) = atan2(x y, sqrt(x^2 + y^2 + 1)), omega = A(x0,y0)-A(x0,y1)-A(x1,y0)+A(x1,y1).
// The 6 n^2 texels sum to 4 pi.
double cube_texel_solid_angle(int n, int i, int j);
// Lat-long texel in row j of a w x h map: (2 pi / w) (cos(a_top) - cos(a_bottom)) with
// a the polar angle of the row's edges. The w h texels sum to 4 pi.
double latlong_texel_solid_angle(int w, int h, int j);
// Solid angle of texel (i, j) of a w x h image of any projection (cube: w == h is one
// face). Probe texels whose centre lies outside the disc have 0; probe and octahedral
// texels are integrated numerically (4x4 points per texel, relative error < 1e-3).
double texel_solid_angle(EnvProjection p, int w, int h, int i, int j);

// An environment in memory: `planes` holds the six faces (face order, all n x n) for
// Cube, one image otherwise. All planes have the same channel count.
struct EnvImage {
    EnvProjection projection = EnvProjection::LatLong;
    std::vector<Image> planes;

    int channels() const { return planes.empty() ? 0 : planes[0].channels(); }
    // Checks the shape rules (2:1 lat-long, square probes/octahedral, six equal
    // square faces). Errors: InvalidArgument naming the rule broken.
    Status validate() const;
};

// Cube packing. pack_cube places six n x n faces into the strip/cross image of
// `layout` (unused cross cells are zero); unpack_cube cuts them out again.
// Errors: InvalidArgument when the layout is not a single-image cube layout or the
// image size does not match it ("cross-h needs 4N x 3N, got 1000 x 700").
Result<Image> pack_cube(const EnvImage& cube, EnvLayout layout);
Result<EnvImage> unpack_cube(ConstImageView packed, EnvLayout layout);
// Size of the packed image of faces of size n.
void packed_size(EnvLayout layout, int n, int* width, int* height);

// The layout a single image of this shape must be, if its shape says so: 2:1 ->
// latlong, 6:1 strip-h, 1:6 strip-v, 4:3 cross-h, 3:4 cross-v. Square images are
// ambiguous (light probe, mirror ball, octahedral): nullopt, as for any other shape.
std::optional<EnvLayout> detect_layout(int width, int height);

// Orientation of the input relative to texkit's convention, applied as
// d_out = R_up(rotate) * F(flip) * U(up) * d_in, where d_in is the direction the input
// texel has under texkit's formulas:
//   up: Y (default, no change) or Z: the input was made with +Z up (Blender, 3ds Max
//       and other Z-up worlds): U maps the input's (x, y, z) to (x, z, -y), a rotation
//       that brings its +Z up to +Y and its +Y to -Z;
//   flip: mirror horizontally (x -> -x), for maps that are seen from outside;
//   rotate_degrees: rotation about +Y, counter-clockwise seen from above (+X turns
//       toward -Z): a feature at longitude phi moves to phi + rotate.
enum class UpAxis { Y, Z };
struct EnvOrientation {
    UpAxis up = UpAxis::Y;
    bool flip = false;
    double rotate_degrees = 0;
    bool is_identity() const { return up == UpAxis::Y && !flip && rotate_degrees == 0; }
};
// The input-to-output rotation/reflection as a row-major 3x3 matrix.
std::array<double, 9> orientation_matrix(const EnvOrientation& o);

// A direction lookup with a footprint over any EnvImage. Creation premultiplies every
// texel by its solid angle (plus a weight channel holding the solid angle), builds the
// mip chain of that with build_mip_chain (box filter; lat-long wraps in u) and adds a
// one-texel border to every level filled across the seams (cube edges from the
// neighbouring face, lat-long across u = 0/1 and across the poles, octahedral by its
// fold symmetry). A lookup divides the filtered value by the filtered weight, so every
// result is a solid-angle-weighted mean: a constant map gives that constant exactly
// (to float rounding), the poles add no energy and the seams are continuous.
// Memory: about 4/3 x (channels+1)/channels of the input. Cost of create: a few
// passes over the input.
class EnvSampler {
public:
    // Errors: InvalidArgument for an invalid EnvImage.
    static Result<EnvSampler> create(const EnvImage& input, const Executor& exec);

    EnvSampler();
    ~EnvSampler();
    EnvSampler(EnvSampler&&) noexcept;
    EnvSampler& operator=(EnvSampler&&) noexcept;

    int channels() const;
    EnvProjection projection() const;

    // The mean over the footprint centred at direction d whose two axes are the
    // tangent vectors dx, dy (full widths, in radians: a parallelogram d +- dx/2 +- dy/2
    // on the tangent plane). The footprint's image in the input's texels is split along
    // its long axis into trilinear probes sized by its short axis (footprint assembly):
    // at most max_aniso^2 probes (and 2048), beyond which the probes grow. A footprint
    // smaller than an input texel gives one bilinear lookup. `out` receives channels()
    // floats. Cost: 1..2*max_aniso^2 bilinear lookups.
    void sample(Dir3 d, Dir3 dx, Dir3 dy, float* out, int max_aniso = 16) const;
    // An isotropic footprint: a square of side 2*radius radians around d.
    void sample_cone(Dir3 d, double radius, float* out) const;
    // Point value (bilinear on level 0), for tests and the interop checks.
    void sample_point(Dir3 d, float* out) const;
    // Local texel density of the input at d along tangent t: input texels per radian.
    double texels_per_radian(Dir3 d, Dir3 t) const;
    // Solid angle of the input texel at d, in steradians.
    double texel_solid_angle_at(Dir3 d) const;

private:
    friend struct EnvSamplerAccess;
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

struct EnvConvertOptions {
    EnvOrientation orientation;
    // Minimum sub-samples per axis inside each output texel when the output texel
    // covers more than one input texel (2 = 2x2). Upsizing uses one bilinear lookup.
    int min_samples = 2;
    // At most max_aniso^2 (and 2048) probes per output texel. Lat-long texels next to a
    // pole are ~W texels long: the default lets them be covered at full resolution
    // (the cost stays bounded: about W probes per ring of output texels there).
    int max_aniso = 45;
};

// Output size keeping the input's angular resolution: the size at which the output
// has the same number of texels over the sphere as the input (the same mean solid angle
// per texel, so no more texels than the input can fill). Cube: face size; lat-long:
// width (height is width/2); square projections: the side.
int auto_env_size(const EnvImage& input, EnvProjection to);

// Resamples `input` into projection `to` of size `size` (cube: face size; lat-long:
// width, height = size/2; others: side). Each output texel is the solid-angle-weighted
// mean of the input over the texel's own footprint (sub-samples in the output texel,
// each weighted by the output's solid-angle density, each a footprint lookup of
// EnvSampler). Lat-long -> cube (orientations that keep +Y up) and cube -> lat-long
// (any orientation) take a direct path with the same filter in closed form, read
// straight from the input's texels (no pyramid, no copy of the input; min_samples and
// max_aniso do not apply; docs/envmap.md). Channels pass through unchanged (callers
// convert colour to linear light first and premultiply alpha). Errors: InvalidArgument
// (bad size, invalid input), ResourceLimit (allocation). Cost: O(output texels x
// samples); the direct path about 0.3-0.5 CPU seconds per output megapixel.
Result<EnvImage> convert_env(const EnvImage& input, EnvProjection to, int size,
                             const EnvConvertOptions& options, const Executor& exec);
// The same from a prepared sampler (reuse it for several outputs or mip levels); always
// the EnvSampler path.
Result<EnvImage> convert_env(const EnvSampler& input, EnvProjection to, int size,
                             const EnvConvertOptions& options, const Executor& exec);

// Seam-aware cube mip chain: level l (faces of max(1, n >> l)) is resampled from level 0
// through EnvSampler, so texels at face edges and corners are filtered across the
// neighbouring faces. Returns levels 1.. (levels[0] is level 1).
Result<std::vector<EnvImage>> build_cube_mip_chain(const EnvImage& cube,
                                                   const Executor& exec);

// What a layout costs (for --report).
struct EnvMapStats {
    EnvProjection projection = EnvProjection::LatLong;
    int width = 0, height = 0;  // of one plane
    int planes = 1;
    size_t texels = 0;             // with a non-zero solid angle
    double total_solid_angle = 0;  // steradians (4 pi up to quadrature error)
    double min_texel_solid_angle = 0, max_texel_solid_angle = 0;
    double distortion = 0;  // max / min texel solid angle
};
EnvMapStats env_map_stats(EnvProjection p, int width, int height);

struct EnvConversionReport {
    EnvMapStats input, output;
    // Output texels whose solid angle is at least that of the input texel in the same
    // direction: the input has a texel of its own for each of them.
    size_t output_texels_fillable = 0;
    double fillable_fraction = 0;
};
EnvConversionReport env_conversion_report(const EnvImage& input, EnvProjection to, int size,
                                          const EnvConvertOptions& options,
                                          const Executor& exec);

// The plane size of an output of projection p and `size` (see convert_env).
void env_plane_size(EnvProjection p, int size, int* width, int* height);

}  // namespace texkit
TEXKIT_PUBLIC_END
