// tools/texbench/engine/scene.h: minimal test scenes for comparing sampling methods
// (texbench).
//
// A scene is a small JSON file (samples/scenes/*.json, format in docs/methods.md): one
// pinhole camera, one textured object, the texture and its wrap modes, the output size.
// Only what the comparison needs is modelled:
// - Plane: the plane y = plane_height (world units, +Y up, right-handed), its texture
//   coordinates u = uv_scale * (x cos a + z sin a), v = uv_scale * (z cos a - x sin a)
//   with a = uv_rotation (degrees; 0: u = uv_scale x, v = uv_scale z), so the texture
//   repeats uv_scale times per world unit and its axes can be turned against the
//   screen's. Infinite, or (with an extent) the quad x0 <= x <= x1, z0 <= z <= z1 on it.
//   Rays that miss it (above the horizon, or outside the quad) get the fixed background
//   colour.
// - Sphere: a mirror sphere (centre, radius) inside a lat-long environment map; the
//   map is also the backdrop. Every lookup is a lat-long (u, v) (envmap.h conventions:
//   phi = 2 pi (0.5 - u), theta = pi (0.5 - v), d = (sin phi cos theta, sin theta,
//   cos phi cos theta)) so every SampleMethod works unchanged; u wraps (repeat), v
//   clamps. Every pixel hits (the backdrop covers the sky).
//
// Camera: pixel (x, y), row-major, y down, has its centre at (x + 0.5, y + 0.5); the ray
// through image point (px, py) (continuous pixel units) has direction
//   d = f + (2 px / W - 1) tan(fov_y / 2) (W / H) r - (2 py / H - 1) tan(fov_y / 2) up'
// with f = normalize(look_at - position), r = normalize(f x up), up' = r x f, and is
// normalised. fov_y is the vertical field of view in degrees.
//
// Derivatives (trace_scene) are exact ray differentials (Igehy 1999; pbrt-v4 ch. 10.1):
// the derivatives of the hit's (u, v) with respect to px and py, evaluated at the
// pixel centre, by the chain rule through the normalised direction, the hit distance
// and (for the sphere) the mirror reflection and the direction -> lat-long map. They
// linearise the pixel's pre-image: the pixel's footprint is the parallelogram
// (u, v) + s (du/dx, dv/dx) + t (du/dy, dv/dy), s, t in [-1/2, 1/2] (sampler.h).
//
// Poles of the lat-long map (sphere scene): with rho = sqrt(x^2 + z^2) of the lookup
// direction, du/dx = -(z dx/dx - x dz/dx) / (2 pi rho^2) grows like 1/rho: near a pole
// the footprint becomes very wide in u (correctly: the map's rows are squeezed there),
// and at rho == 0 exactly (u = 0.5 as latlong_coords gives) du/dx and du/dy are +inf,
// which the sampler reads as the coarsest level, and dv is the direction derivative's
// length over pi (its sign is undefined there). This is one of the failure regimes
// `texbench stability` sweeps.
//
// Thread safety: all functions are pure; those taking an Executor run rows in parallel
// and give identical bits for any thread count.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "texkit/core/exec.h"
#include "texkit/core/image.h"
#include "texkit/core/result.h"
#include "texkit/core/wrap.h"
#include "texkit/sample/sampler.h"

namespace texkit {

struct SceneVec3 {
    double x = 0, y = 0, z = 0;
};

enum class SceneKind { Plane, Sphere };
std::string_view to_string(SceneKind kind);  // "plane", "sphere"

struct SceneCamera {
    SceneVec3 position{0, 1, 0};
    SceneVec3 look_at{0, 0, 10};
    SceneVec3 up{0, 1, 0};
    double fov_y_degrees = 45;  // (0, 179]
};

// The texture: an image file, or the built-in checkerboard (the only one with an
// analytic reference). Checkerboard: `checks` squares per texture unit along each
// axis (even, so that it tiles under repeat); the square containing (u, v) has
// parity (floor(checks u) + floor(checks v)) mod 2, colour_a for even, colour_b for odd.
struct SceneTexture {
    bool checkerboard = true;
    std::string path;  // image file, resolved against the scene file's folder
    int checks = 16;
    std::array<float, 3> color_a{0.9f, 0.9f, 0.9f};
    std::array<float, 3> color_b{0.1f, 0.1f, 0.1f};
    int resolution = 1024;  // the checkerboard's raster size (texels per side) for the
                            // samplers; a multiple of checks so texel edges meet squares
    WrapMode wrap_s = WrapMode::Repeat;
    WrapMode wrap_t = WrapMode::Repeat;
};

struct Scene {
    std::string name;  // the file's stem ("plane") or "" for parsed strings
    SceneKind kind = SceneKind::Plane;
    SceneCamera camera;
    int width = 512, height = 512;  // output pixels
    SceneTexture texture;
    std::array<float, 3> background{0.0f, 0.0f, 0.0f};  // pixels whose ray misses
    // Plane
    double plane_height = 0;  // world y of the plane
    double uv_scale = 1;      // texture units per world unit (> 0)
    double uv_rotation = 0;   // degrees, the texture axes against world x / z
    bool bounded = false;     // true: only the quad `extent` of the plane exists
    std::array<double, 4> extent{0, 0, 0, 0};  // x0, z0, x1, z1 (x0 < x1, z0 < z1)
    // Sphere
    SceneVec3 sphere_center{0, 0, 0};
    double sphere_radius = 1;  // > 0
};

// Parses a scene. JSON keys (all optional except "kind" and "texture"):
//   {"kind": "plane"|"sphere", "width": W, "height": H, "background": [r,g,b],
//    "camera": {"position": [x,y,z], "look_at": [x,y,z], "up": [x,y,z], "fov": deg},
//    "texture": {"file": "rel/path.png"} or
//               {"checkerboard": {"checks": 16, "color_a": [..], "color_b": [..],
//                                 "resolution": 1024}},
//    "wrap": "repeat" | "clamp" | "mirror" | "black"  (both axes; or "wrap_s"/"wrap_t"),
//    "plane": {"height": y, "uv_scale": s, "uv_rotation": deg, "extent": [x0,z0,x1,z1]},
//    "sphere": {"center": [x,y,z], "radius": r}}
// Errors: InvalidArgument for unknown keys, wrong types, out-of-range values, invalid
// JSON, each naming the key ("scene key 'camera.fov': must be in (0, 179]"). The image
// file is not opened here (only its path is resolved against base_dir). For "sphere"
// the wrap defaults to repeat in u and clamp in v.
Result<Scene> parse_scene(std::string_view json, const std::string& base_dir);
// Reads and parses a scene file: InputNotFound / InputUnreadable for the file; the
// parse_scene errors become InputUnreadable, their message prefixed with the path.
Result<Scene> load_scene(const std::string& path);

// The texture the samplers read: the checkerboard rasterised at its resolution (texel
// (i, j) takes the colour of the square containing its centre), or the image file
// read as stored (no colour conversion). Level 0 only: call SamplerTexture::prepare for
// the structures a method needs. Errors: the file's read errors.
Result<Image> load_scene_texture(const Scene& scene);

struct ScenePixel {
    bool hit = false;     // false: the ray missed every object (background colour)
    double u = 0, v = 0;  // texture coordinates of the hit (not wrapped)
    Footprint fp;         // exact screen-space derivatives, uv units per pixel
};

// One ScenePixel per output pixel, row-major, y down. InvalidArgument for a degenerate
// camera (look_at == position, up parallel to the view direction). Cost: O(W H).
Result<std::vector<ScenePixel>> trace_scene(const Scene& scene, const Executor& exec);
// The same for a single ray through the continuous image point (px, py) (pixel centre
// of (x, y) is (x + 0.5, y + 0.5)); used by the references and the finite-difference
// tests. Requires a valid camera (trace_scene checks it).
ScenePixel trace_scene_point(const Scene& scene, double px, double py);

struct RenderStats {
    double seconds = 0;        // wall time of the sampling loop
    uint64_t texels_read = 0;  // sum of Sampler::sample's return values over hit pixels
    uint64_t hit_pixels = 0;
    uint64_t miss_pixels = 0;  // background, not sampled, not counted in texels_read
};

// Renders the traced pixels with one sampler configuration: out has the texture's
// channel count; hit pixels are Sampler::sample(u, v, fp), misses the background
// (then 1 for any channel past the third). Errors: Sampler::create's (prepare the
// texture for options.method first), InvalidArgument if pixels.size() != W H.
// stats may be null.
Result<Image> render_scene(const Scene& scene, const std::vector<ScenePixel>& pixels,
                           const SamplerTexture& texture, const SampleOptions& options,
                           const Executor& exec, RenderStats* stats);

// The analytic reference, where one exists: the built-in checkerboard on the plane with
// repeat wrap in both axes. "Exact" means: per hit pixel, the exact box-filtered
// average of the continuous (not rasterised) checkerboard over the pixel's linearised
// footprint, the parallelogram of ScenePixel::fp (not the true, projective pre-image of
// the pixel square, which differs from it to second order in the pixel size). Computed
// in closed form by Green's theorem from the integrated square wave (scene.cpp),
// to double rounding; footprints crossing more than 2^22 grid lines per edge (pixels at
// the horizon) take the mean colour (A + B) / 2, within 2^-21 of exact. Channels: 3.
// Errors: UnsupportedInput when the scene has no analytic reference.
Result<Image> analytic_reference(const Scene& scene, const std::vector<ScenePixel>& pixels,
                                 const Executor& exec);
bool has_analytic_reference(const Scene& scene);

// Heavy supersampling: per pixel n x n stratified jittered sub-rays over the pixel
// square, n = ceil(sqrt(samples_per_pixel)) (so 512 -> 23 x 23 = 529), each traced
// exactly and its hit point-sampled at level 0 with the texture's own reconstruction
// (bilinear, SampleMethod::Bilinear with a zero footprint), averaged with equal weights
// (a box filter over the true pixel pre-image). texture == nullptr point-samples the
// continuous checkerboard instead (checkerboard scenes only, else UnsupportedInput):
// that converges to the exact box-filtered checker over the true pre-image. Sub-rays
// that miss contribute the background. Deterministic (jitter from `seed`).
// Errors: InvalidArgument for samples_per_pixel < 1 or > 65536. Cost: O(W H spp).
//
// filter: the pixel filter. Box (the default) is the pixel square as above. Gaussian
// weights sub-rays by exp(-r^2 / (2 sigma^2)), r the distance in pixels from the pixel
// centre, sigma = kGaussSigma, truncated at kGaussRadius (the n x n strata then cover
// that larger square, so each pixel's reference overlaps its neighbours'): a smoother
// reconstruction, closer to what EWA's Gaussian weights approximate.
enum class PixelFilter { Box, Gaussian };
std::string_view to_string(PixelFilter filter);  // "box", "gaussian"
std::optional<PixelFilter> parse_pixel_filter(std::string_view name);
constexpr double kGaussSigma = 0.5, kGaussRadius = 1.5;  // pixels
Result<Image> supersampled_reference(const Scene& scene, const SamplerTexture* texture,
                                     int samples_per_pixel, const Executor& exec,
                                     uint32_t seed = 0,
                                     PixelFilter filter = PixelFilter::Box);

// The continuous checkerboard's colour at (u, v) (repeat wrap): colour_a or colour_b.
std::array<float, 3> checker_color(const SceneTexture& texture, double u, double v);
// The exact average over the parallelogram centre + s a + t b, s, t in [-1/2, 1/2]
// (uv units) of the continuous checkerboard's odd-square indicator, in [0, 1]. A zero
// area parallelogram gives the point value.
double checker_box_average(int checks, double u, double v, const Footprint& fp);

}  // namespace texkit
