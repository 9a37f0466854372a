// Scenes for texbench: JSON parsing, ray differentials, rendering through a Sampler,
// and the analytic and supersampled references (tools/texbench/engine/scene.h).
#include "engine/scene.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "texkit/io/io.h"

namespace texkit {
namespace {

constexpr double kPi = 3.14159265358979323846;

using V3 = SceneVec3;
V3 operator+(V3 a, V3 b) {
    return {a.x + b.x, a.y + b.y, a.z + b.z};
}
V3 operator-(V3 a, V3 b) {
    return {a.x - b.x, a.y - b.y, a.z - b.z};
}
V3 operator*(double s, V3 a) {
    return {s * a.x, s * a.y, s * a.z};
}
double dot(V3 a, V3 b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
V3 cross(V3 a, V3 b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
double length(V3 a) {
    return std::sqrt(dot(a, a));
}

// ---- JSON parsing ------------------------------------------------------------------

using nlohmann::json;

Error key_error(const std::string& key, const std::string& what) {
    return {ErrorCode::InvalidArgument, "scene key '" + key + "': " + what};
}

// Rejects keys of `obj` not in `allowed`.
Status check_keys(const json& obj, const std::string& prefix,
                  std::initializer_list<const char*> allowed) {
    for (auto it = obj.begin(); it != obj.end(); ++it) {
        bool ok = false;
        for (const char* a : allowed) ok = ok || it.key() == a;
        if (!ok) return key_error(prefix + it.key(), "unknown key");
    }
    return {};
}

Status get_number(const json& obj, const char* name, const std::string& key, double lo,
                  double hi, bool lo_open, double* out) {
    if (!obj.contains(name)) return {};
    const json& v = obj[name];
    if (!v.is_number()) return key_error(key, "must be a number");
    const double d = v.get<double>();
    if (!std::isfinite(d) || d < lo || d > hi || (lo_open && d == lo)) {
        std::ostringstream os;
        os << "must be in " << (lo_open ? "(" : "[") << lo << ", " << hi << "]";
        return key_error(key, os.str());
    }
    *out = d;
    return {};
}

Status get_int(const json& obj, const char* name, const std::string& key, int lo, int hi,
               int* out) {
    if (!obj.contains(name)) return {};
    const json& v = obj[name];
    if (!v.is_number_integer()) return key_error(key, "must be an integer");
    const int64_t i = v.get<int64_t>();
    if (i < lo || i > hi)
        return key_error(
            key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    *out = int(i);
    return {};
}

Status get_vec3(const json& obj, const char* name, const std::string& key, V3* out) {
    if (!obj.contains(name)) return {};
    const json& v = obj[name];
    if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() ||
        !v[2].is_number())
        return key_error(key, "must be an array of 3 numbers");
    V3 r{v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
    if (!std::isfinite(r.x) || !std::isfinite(r.y) || !std::isfinite(r.z))
        return key_error(key, "must be finite");
    *out = r;
    return {};
}

Status get_color(const json& obj, const char* name, const std::string& key,
                 std::array<float, 3>* out) {
    V3 c{(*out)[0], (*out)[1], (*out)[2]};
    if (Status s = get_vec3(obj, name, key, &c); !s) return s;
    if (c.x < 0 || c.y < 0 || c.z < 0 || c.x > 1e6 || c.y > 1e6 || c.z > 1e6)
        return key_error(key, "components must be in [0, 1e6]");
    *out = {float(c.x), float(c.y), float(c.z)};
    return {};
}

Status get_wrap(const json& obj, const char* name, const std::string& key, WrapMode* out) {
    if (!obj.contains(name)) return {};
    const json& v = obj[name];
    if (!v.is_string()) return key_error(key, "must be a string");
    auto w = parse_wrap_mode(v.get<std::string>());
    if (!w) return key_error(key, "unknown wrap '" + v.get<std::string>() + "'");
    *out = *w;
    return {};
}

// "plane.extent": [x0, z0, x1, z1], finite, x0 < x1 and z0 < z1.
Status get_extent(const json& pl, Scene* sc) {
    if (!pl.contains("extent")) return {};
    const json& v = pl["extent"];
    if (!v.is_array() || v.size() != 4)
        return key_error("plane.extent", "must be an array of 4 numbers [x0, z0, x1, z1]");
    std::array<double, 4> e{};
    for (size_t i = 0; i < 4; ++i) {
        if (!v[i].is_number() || !std::isfinite(v[i].get<double>()))
            return key_error("plane.extent", "must be 4 finite numbers");
        e[i] = v[i].get<double>();
    }
    if (!(e[0] < e[2]) || !(e[1] < e[3]))
        return key_error("plane.extent", "needs x0 < x1 and z0 < z1");
    sc->bounded = true;
    sc->extent = e;
    return {};
}

Status get_object(const json& obj, const char* name, const std::string& key,
                  const json** out) {
    *out = nullptr;
    if (!obj.contains(name)) return {};
    if (!obj[name].is_object()) return key_error(key, "must be an object");
    *out = &obj[name];
    return {};
}

#define TK_TRY(expr)                            \
    do {                                        \
        if (Status _s = (expr); !_s) return _s; \
    } while (0)

Status parse_kind(const json& j, Scene* sc) {
    if (!j.contains("kind")) return key_error("kind", "missing (plane or sphere)");
    if (!j["kind"].is_string()) return key_error("kind", "must be a string");
    const std::string kind = j["kind"].get<std::string>();
    if (kind == "plane") {
        sc->kind = SceneKind::Plane;
    } else if (kind == "sphere") {
        sc->kind = SceneKind::Sphere;
        sc->texture.wrap_s = WrapMode::Repeat;
        sc->texture.wrap_t = WrapMode::Clamp;
    } else {
        return key_error("kind", "must be plane or sphere, not '" + kind + "'");
    }
    return {};
}

Status parse_camera(const json& j, Scene* sc) {
    const json* cam = nullptr;
    TK_TRY(get_object(j, "camera", "camera", &cam));
    if (cam) {
        TK_TRY(check_keys(*cam, "camera.", {"position", "look_at", "up", "fov"}));
        TK_TRY(get_vec3(*cam, "position", "camera.position", &sc->camera.position));
        TK_TRY(get_vec3(*cam, "look_at", "camera.look_at", &sc->camera.look_at));
        TK_TRY(get_vec3(*cam, "up", "camera.up", &sc->camera.up));
        TK_TRY(
            get_number(*cam, "fov", "camera.fov", 0, 179, true, &sc->camera.fov_y_degrees));
    }
    const V3 f = sc->camera.look_at - sc->camera.position;
    if (length(f) == 0) return key_error("camera.look_at", "equals camera.position");
    if (length(cross(f, sc->camera.up)) <= 1e-12 * length(f) * length(sc->camera.up))
        return key_error("camera.up", "is zero or parallel to the view direction");

    return {};
}

// "texture": exactly one of a file (relative to the scene's directory) and a
// procedural checkerboard.
Status parse_texture(const json& j, const std::string& base_dir, Scene* sc) {
    if (!j.contains("texture")) return key_error("texture", "missing");
    const json* tex = nullptr;
    TK_TRY(get_object(j, "texture", "texture", &tex));
    TK_TRY(check_keys(*tex, "texture.", {"file", "checkerboard"}));
    if (tex->contains("file") == tex->contains("checkerboard"))
        return key_error("texture", "needs exactly one of 'file' and 'checkerboard'");
    if (tex->contains("file")) {
        const json& f2 = (*tex)["file"];
        if (!f2.is_string() || f2.get<std::string>().empty())
            return key_error("texture.file", "must be a non-empty string");
        std::filesystem::path p(f2.get<std::string>());
        if (p.is_relative() && !base_dir.empty()) p = std::filesystem::path(base_dir) / p;
        sc->texture.checkerboard = false;
        sc->texture.path = p.lexically_normal().string();
    } else {
        const json* cb = nullptr;
        TK_TRY(get_object(*tex, "checkerboard", "texture.checkerboard", &cb));
        TK_TRY(check_keys(*cb, "texture.checkerboard.",
                          {"checks", "color_a", "color_b", "resolution"}));
        sc->texture.checkerboard = true;
        TK_TRY(get_int(*cb, "checks", "texture.checkerboard.checks", 2, 4096,
                       &sc->texture.checks));
        if (sc->texture.checks % 2)
            return key_error("texture.checkerboard.checks", "must be even (to tile)");
        TK_TRY(get_color(*cb, "color_a", "texture.checkerboard.color_a",
                         &sc->texture.color_a));
        TK_TRY(get_color(*cb, "color_b", "texture.checkerboard.color_b",
                         &sc->texture.color_b));
        TK_TRY(get_int(*cb, "resolution", "texture.checkerboard.resolution", 2, 16384,
                       &sc->texture.resolution));
        if (sc->texture.resolution % sc->texture.checks)
            return key_error("texture.checkerboard.resolution",
                             "must be a multiple of checks");
    }
    return {};
}

Status parse_plane(const json& j, Scene* sc) {
    const json* pl = nullptr;
    TK_TRY(get_object(j, "plane", "plane", &pl));
    if (pl) {
        if (sc->kind != SceneKind::Plane) return key_error("plane", "only for kind plane");
        TK_TRY(check_keys(*pl, "plane.", {"height", "uv_scale", "uv_rotation", "extent"}));
        TK_TRY(
            get_number(*pl, "height", "plane.height", -1e6, 1e6, false, &sc->plane_height));
        TK_TRY(get_number(*pl, "uv_scale", "plane.uv_scale", 0, 1e6, true, &sc->uv_scale));
        TK_TRY(get_number(*pl, "uv_rotation", "plane.uv_rotation", -360, 360, false,
                          &sc->uv_rotation));
        TK_TRY(get_extent(*pl, sc));
    }
    return {};
}

Status parse_sphere(const json& j, Scene* sc) {
    const json* sp = nullptr;
    TK_TRY(get_object(j, "sphere", "sphere", &sp));
    if (sp) {
        if (sc->kind != SceneKind::Sphere)
            return key_error("sphere", "only for kind sphere");
        TK_TRY(check_keys(*sp, "sphere.", {"center", "radius"}));
        TK_TRY(get_vec3(*sp, "center", "sphere.center", &sc->sphere_center));
        TK_TRY(
            get_number(*sp, "radius", "sphere.radius", 0, 1e6, true, &sc->sphere_radius));
    }
    return {};
}

Status parse_into(const json& j, const std::string& base_dir, Scene* sc) {
    if (!j.is_object()) return key_error("(top level)", "must be an object");
    TK_TRY(check_keys(j, "",
                      {"kind", "width", "height", "background", "camera", "texture", "wrap",
                       "wrap_s", "wrap_t", "plane", "sphere", "comment"}));
    TK_TRY(parse_kind(j, sc));
    TK_TRY(get_int(j, "width", "width", 1, 16384, &sc->width));
    TK_TRY(get_int(j, "height", "height", 1, 16384, &sc->height));
    TK_TRY(get_color(j, "background", "background", &sc->background));
    TK_TRY(parse_camera(j, sc));
    TK_TRY(parse_texture(j, base_dir, sc));
    if (j.contains("wrap")) {
        TK_TRY(get_wrap(j, "wrap", "wrap", &sc->texture.wrap_s));
        sc->texture.wrap_t = sc->texture.wrap_s;
    }
    TK_TRY(get_wrap(j, "wrap_s", "wrap_s", &sc->texture.wrap_s));
    TK_TRY(get_wrap(j, "wrap_t", "wrap_t", &sc->texture.wrap_t));
    TK_TRY(parse_plane(j, sc));
    TK_TRY(parse_sphere(j, sc));
    return {};
}

#undef TK_TRY

// ---- Camera and ray differentials --------------------------------------------------

struct CameraBasis {
    V3 origin, forward, right, up;
    double tan_half = 1, aspect = 1;
};

CameraBasis camera_basis(const Scene& s) {
    CameraBasis b;
    b.origin = s.camera.position;
    V3 f = s.camera.look_at - s.camera.position;
    f = (1.0 / length(f)) * f;
    V3 r = cross(f, s.camera.up);
    r = (1.0 / length(r)) * r;
    b.forward = f;
    b.right = r;
    b.up = cross(r, f);
    b.tan_half = std::tan(s.camera.fov_y_degrees * kPi / 360.0);
    b.aspect = double(s.width) / double(s.height);
    return b;
}

// Unit ray direction through image point (px, py) and its derivatives along px, py.
struct RayDiff {
    V3 d, ddx, ddy;
};

RayDiff camera_ray(const CameraBasis& b, int width, int height, double px, double py) {
    const double sx = (2 * px / width - 1) * b.tan_half * b.aspect;
    const double sy = -(2 * py / height - 1) * b.tan_half;
    const V3 raw = b.forward + sx * b.right + sy * b.up;
    // d(raw)/dpx and d(raw)/dpy
    const V3 rx = (2.0 / width * b.tan_half * b.aspect) * b.right;
    const V3 ry = (-2.0 / height * b.tan_half) * b.up;
    const double len = length(raw);
    RayDiff r;
    r.d = (1.0 / len) * raw;
    // d(raw/|raw|) = (d raw - d (d . d raw)) / |raw|
    r.ddx = (1.0 / len) * (rx - dot(r.d, rx) * r.d);
    r.ddy = (1.0 / len) * (ry - dot(r.d, ry) * r.d);
    return r;
}

// Direction (not necessarily unit) and its derivatives -> lat-long (u, v) and the
// chain-rule derivatives (the header's formulas).
void latlong_with_derivatives(V3 w, V3 wx, V3 wy, ScenePixel* out) {
    const double rho2 = w.x * w.x + w.z * w.z;
    const double rho = std::sqrt(rho2);
    const double phi = rho > 0 ? std::atan2(w.x, w.z) : 0.0;
    const double theta = std::atan2(w.y, rho);
    double u = 0.5 - phi / (2 * kPi);
    if (u >= 1) u -= 1;
    if (u < 0) u += 1;
    out->u = u;
    out->v = 0.5 - theta / kPi;
    const double n2 = rho2 + w.y * w.y;
    if (rho > 0) {
        // u = 1/2 - atan2(x, z) / (2 pi): du = -(z dx - x dz) / (2 pi rho^2)
        out->fp.dudx = -(w.z * wx.x - w.x * wx.z) / (2 * kPi * rho2);
        out->fp.dudy = -(w.z * wy.x - w.x * wy.z) / (2 * kPi * rho2);
        // theta = atan2(y, rho): dtheta = (rho^2 dy - y (x dx + z dz)) / (rho |w|^2)
        out->fp.dvdx = -(rho2 * wx.y - w.y * (w.x * wx.x + w.z * wx.z)) / (rho * n2) / kPi;
        out->fp.dvdy = -(rho2 * wy.y - w.y * (w.x * wy.x + w.z * wy.z)) / (rho * n2) / kPi;
    } else {
        const double inf = std::numeric_limits<double>::infinity();
        const double nw = std::sqrt(n2);
        out->fp.dudx = inf;
        out->fp.dudy = inf;
        out->fp.dvdx = std::hypot(wx.x, wx.z) / nw / kPi;
        out->fp.dvdy = std::hypot(wy.x, wy.z) / nw / kPi;
    }
}

ScenePixel trace_ray(const Scene& s, const CameraBasis& b, const RayDiff& ray) {
    ScenePixel px;
    const V3 o = b.origin;
    const V3& d = ray.d;
    if (s.kind == SceneKind::Plane) {
        // Plane y = h, normal (0, 1, 0): t = (h - o.y) / d.y.
        if (d.y == 0) return px;
        const double t = (s.plane_height - o.y) / d.y;
        if (!(t > 0) || !std::isfinite(t)) return px;
        const V3 p = o + t * d;
        // Igehy's transfer with a fixed origin: dt = -t (n . dd) / (n . d), then
        // dp = t dd + dt d.
        const double tx = -t * ray.ddx.y / d.y;
        const double ty = -t * ray.ddy.y / d.y;
        const V3 px_ = t * ray.ddx + tx * d;
        const V3 py_ = t * ray.ddy + ty * d;
        if (s.bounded && !(p.x >= s.extent[0] && p.x <= s.extent[2] && p.z >= s.extent[1] &&
                           p.z <= s.extent[3]))
            return px;  // outside the quad
        // (u, v) = uv_scale R (x, z), R the rotation by uv_rotation; the derivatives
        // transform the same way (the map is linear).
        const double a = s.uv_rotation * kPi / 180;
        const double c = s.uv_scale * std::cos(a), sn = s.uv_scale * std::sin(a);
        px.hit = true;
        px.u = c * p.x + sn * p.z;
        px.v = c * p.z - sn * p.x;
        px.fp = {c * px_.x + sn * px_.z, c * px_.z - sn * px_.x, c * py_.x + sn * py_.z,
                 c * py_.z - sn * py_.x};
        return px;
    }
    // Sphere: |o + t d - c|^2 = R^2 with |d| = 1: t = -b -+ sqrt(b^2 - (|oc|^2 - R^2)).
    const V3 oc = o - s.sphere_center;
    const double bb = dot(oc, d);
    const double cc = dot(oc, oc) - s.sphere_radius * s.sphere_radius;
    const double disc = bb * bb - cc;
    double t = -1;
    if (disc >= 0) {
        const double sq = std::sqrt(disc);
        t = -bb - sq;
        if (!(t > 0)) t = -bb + sq;
    }
    px.hit = true;  // the backdrop covers every direction
    if (!(t > 0)) {
        latlong_with_derivatives(d, ray.ddx, ray.ddy, &px);
        return px;
    }
    const V3 p = o + t * d;
    const V3 n = (1.0 / s.sphere_radius) * (p - s.sphere_center);
    const double dn = dot(d, n);
    // dt = -(t dd . n) / (d . n); dp = t dd + dt d; dn = dp / R.
    const double tx = -t * dot(ray.ddx, n) / dn;
    const double ty = -t * dot(ray.ddy, n) / dn;
    const V3 px_ = t * ray.ddx + tx * d;
    const V3 py_ = t * ray.ddy + ty * d;
    const V3 nx = (1.0 / s.sphere_radius) * px_;
    const V3 ny = (1.0 / s.sphere_radius) * py_;
    // Mirror: r = d - 2 (d . n) n; dr = dd - 2 ((dd . n + d . dn) n + (d . n) dn).
    const V3 r = d - (2 * dn) * n;
    const V3 rx = ray.ddx - 2.0 * ((dot(ray.ddx, n) + dot(d, nx)) * n + dn * nx);
    const V3 ry = ray.ddy - 2.0 * ((dot(ray.ddy, n) + dot(d, ny)) * n + dn * ny);
    latlong_with_derivatives(r, rx, ry, &px);
    return px;
}

// ---- Checkerboard integration ------------------------------------------------------

// In cell units (x = checks u): sq(x) = (-1)^floor(x); S(x) = integral_0^x sq, a
// triangle wave of period 2 in [0, 1]; T(x) = integral_0^x S = x / 2 + P(x mod 2) with
// P(r) = r^2/2 - r/2 on [0, 1) and 3r/2 - r^2/2 - 1 on [1, 2) (P(0) = P(1) = P(2) = 0).
double mod2(double x) {
    double r = x - 2 * std::floor(x / 2);
    return r >= 2 ? 0.0 : (r < 0 ? 0.0 : r);
}
double tri_S(double x) {
    const double r = mod2(x);
    return r < 1 ? r : 2 - r;
}
double tri_P(double x) {
    const double r = mod2(x);
    return r < 1 ? 0.5 * r * r - 0.5 * r : 1.5 * r - 0.5 * r * r - 1;
}
double sq_wave(double x) {
    return (int64_t(std::floor(x)) & 1) ? -1.0 : 1.0;
}

constexpr double kMaxCrossings = double(1 << 22);

// integral over the edge (x0, y0) -> (x1, y1) of S(x) sq(y) dy (Green's theorem term).
// Returns NaN when the edge crosses more than kMaxCrossings horizontal grid lines.
double edge_integral(double x0, double y0, double x1, double y1) {
    const double dx = x1 - x0, dy = y1 - y0;
    if (dy == 0) return 0;
    const double k0 = std::floor(y0), k1 = std::floor(y1);
    if (std::abs(k1 - k0) > kMaxCrossings) return std::numeric_limits<double>::quiet_NaN();
    // Integrates S(x(tau)) over [ta, tb] where sq(y) is constant.
    auto seg = [&](double ta, double tb) {
        if (tb <= ta) return 0.0;
        const double xa = x0 + ta * dx, xb = x0 + tb * dx;
        if (std::abs(xb - xa) > 1e-9) return (tb - ta) * 0.5 + (tri_P(xb) - tri_P(xa)) / dx;
        return (tb - ta) * tri_S(0.5 * (xa + xb));  // S is linear here to 1e-9
    };
    double sum = 0, ta = 0;
    const double step = dy > 0 ? 1 : -1;
    // Grid lines y = k crossed between y0 and y1, in the order met.
    for (double k = dy > 0 ? k0 + 1 : k0; dy > 0 ? k <= y1 : k > y1; k += step) {
        const double tb = std::clamp((k - y0) / dy, 0.0, 1.0);
        const double ym = y0 + 0.5 * (ta + tb) * dy;
        sum += sq_wave(ym) * seg(ta, tb);
        ta = tb;
    }
    const double ym = y0 + 0.5 * (ta + 1) * dy;
    sum += sq_wave(ym) * seg(ta, 1.0);
    return sum * dy;
}

uint64_t splitmix64(uint64_t& state) {
    uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}
double uniform01(uint64_t& state) {
    return double(splitmix64(state) >> 11) * 0x1.0p-53;
}

void put_background(const Scene& s, float* out, int channels) {
    for (int c = 0; c < channels; ++c) out[c] = c < 3 ? s.background[size_t(c)] : 1.0f;
}

}  // namespace

std::string_view to_string(SceneKind kind) {
    return kind == SceneKind::Plane ? "plane" : "sphere";
}

Result<Scene> parse_scene(std::string_view text, const std::string& base_dir) {
    json j = json::parse(text.begin(), text.end(), nullptr, false);
    if (j.is_discarded())
        return Error{ErrorCode::InvalidArgument, "scene is not valid JSON"};
    Scene sc;
    if (Status s = parse_into(j, base_dir, &sc); !s) return s;
    return sc;
}

Result<Scene> load_scene(const std::string& path) {
    if (Status s = check_input_path(path); !s) return s;
    std::ifstream f(path, std::ios::binary);
    if (!f) return Error{ErrorCode::InputUnreadable, path + ": cannot open scene file"};
    std::string text((std::istreambuf_iterator<char>(f)), {});
    const std::string dir = std::filesystem::path(path).parent_path().string();
    auto r = parse_scene(text, dir);
    // A bad scene file is bad input (exit 3 in the tools), not a bad option.
    if (!r) return Error{ErrorCode::InputUnreadable, path + ": " + r.error().message};
    r->name = std::filesystem::path(path).stem().string();
    return r;
}

std::array<float, 3> checker_color(const SceneTexture& t, double u, double v) {
    const double x = std::floor(u * t.checks), y = std::floor(v * t.checks);
    const bool odd = (int64_t(x) + int64_t(y)) & 1;
    return odd ? t.color_b : t.color_a;
}

double checker_box_average(int checks, double u, double v, const Footprint& fp) {
    const double c = checks;
    // Cell coordinates, centre shifted by a whole period (2 cells) towards the origin
    // so that the vertices are small numbers (the checker has period 2 in cells).
    double cx = c * u, cy = c * v;
    cx -= 2 * std::floor(cx / 2);
    cy -= 2 * std::floor(cy / 2);
    const double ax = c * fp.dudx, ay = c * fp.dvdx, bx = c * fp.dudy, by = c * fp.dvdy;
    const double area = ax * by - ay * bx;  // signed
    const double scale = ax * ax + ay * ay + bx * bx + by * by;
    const bool finite = std::isfinite(area) && std::isfinite(scale);
    if (!finite) return 0.5;  // an infinite footprint covers both colours equally
    if (std::abs(area) <= 1e-12 * scale || scale == 0)
        return sq_wave(cx) * sq_wave(cy) < 0 ? 1.0 : 0.0;  // degenerate: point value
    // Vertices P0..P3 = centre + (-+1/2) a + (-+1/2) b, in order.
    const double px[4] = {cx - 0.5 * ax - 0.5 * bx, cx + 0.5 * ax - 0.5 * bx,
                          cx + 0.5 * ax + 0.5 * bx, cx - 0.5 * ax + 0.5 * bx};
    const double py[4] = {cy - 0.5 * ay - 0.5 * by, cy + 0.5 * ay - 0.5 * by,
                          cy + 0.5 * ay + 0.5 * by, cy - 0.5 * ay + 0.5 * by};
    // Green: integral over P of sq(x) sq(y) = closed-loop integral of S(x) sq(y) dy,
    // signed by the orientation, so the mean is the loop integral over the signed area.
    double loop = 0;
    for (int i = 0; i < 4; ++i) {
        const int k = (i + 1) & 3;
        const double e = edge_integral(px[i], py[i], px[k], py[k]);
        if (std::isnan(e)) return 0.5;
        loop += e;
    }
    const double mean = std::clamp(loop / area, -1.0, 1.0);  // of sq(x) sq(y)
    return 0.5 * (1 - mean);  // odd squares have sq(x) sq(y) = -1
}

Result<Image> load_scene_texture(const Scene& scene) {
    const SceneTexture& t = scene.texture;
    if (!t.checkerboard) return read_image(t.path);
    auto img = Image::create(t.resolution, t.resolution, 3);
    if (!img) return img.status();
    for (int j = 0; j < t.resolution; ++j)
        for (int i = 0; i < t.resolution; ++i) {
            const auto col =
                checker_color(t, (i + 0.5) / t.resolution, (j + 0.5) / t.resolution);
            for (int ch = 0; ch < 3; ++ch) img->at(i, j, ch) = col[size_t(ch)];
        }
    return img;
}

ScenePixel trace_scene_point(const Scene& scene, double px, double py) {
    const CameraBasis b = camera_basis(scene);
    return trace_ray(scene, b, camera_ray(b, scene.width, scene.height, px, py));
}

Result<std::vector<ScenePixel>> trace_scene(const Scene& scene, const Executor& exec) {
    const V3 f = scene.camera.look_at - scene.camera.position;
    if (length(f) == 0 ||
        length(cross(f, scene.camera.up)) <= 1e-12 * length(f) * length(scene.camera.up))
        return Error{ErrorCode::InvalidArgument, "scene camera is degenerate"};
    if (scene.width < 1 || scene.height < 1)
        return Error{ErrorCode::InvalidArgument, "scene size must be positive"};
    const CameraBasis b = camera_basis(scene);
    std::vector<ScenePixel> pixels(size_t(scene.width) * size_t(scene.height));
    exec.parallel_for(
        0, size_t(scene.height), Executor::row_grain(size_t(scene.width)),
        [&](size_t y0, size_t y1) {
            for (size_t y = y0; y < y1; ++y)
                for (int x = 0; x < scene.width; ++x)
                    pixels[y * size_t(scene.width) + size_t(x)] = trace_ray(
                        scene, b,
                        camera_ray(b, scene.width, scene.height, x + 0.5, double(y) + 0.5));
        });
    return pixels;
}

Result<Image> render_scene(const Scene& scene, const std::vector<ScenePixel>& pixels,
                           const SamplerTexture& texture, const SampleOptions& options,
                           const Executor& exec, RenderStats* stats) {
    if (pixels.size() != size_t(scene.width) * size_t(scene.height))
        return Error{ErrorCode::InvalidArgument, "render_scene: pixel count mismatch"};
    auto sampler = Sampler::create(texture, options);
    if (!sampler) return sampler.status();
    const int ch = texture.channels();
    auto img = Image::create(scene.width, scene.height, ch);
    if (!img) return img.status();
    ImageView out = img->view();
    const size_t rows = size_t(scene.height);
    std::vector<uint64_t> row_texels(rows, 0), row_hits(rows, 0);
    const auto t0 = std::chrono::steady_clock::now();
    exec.parallel_for(
        0, rows, Executor::row_grain(size_t(scene.width), 4096), [&](size_t y0, size_t y1) {
            for (size_t y = y0; y < y1; ++y) {
                uint64_t texels = 0, hits = 0;
                for (int x = 0; x < scene.width; ++x) {
                    const ScenePixel& p = pixels[y * size_t(scene.width) + size_t(x)];
                    float* o = out.pixel(x, int(y));
                    if (!p.hit) {
                        put_background(scene, o, ch);
                        continue;
                    }
                    texels += sampler->sample(p.u, p.v, p.fp, o);
                    ++hits;
                }
                row_texels[y] = texels;
                row_hits[y] = hits;
            }
        });
    const auto t1 = std::chrono::steady_clock::now();
    if (stats) {
        *stats = {};
        stats->seconds = std::chrono::duration<double>(t1 - t0).count();
        for (size_t y = 0; y < rows; ++y) {
            stats->texels_read += row_texels[y];
            stats->hit_pixels += row_hits[y];
        }
        stats->miss_pixels = pixels.size() - stats->hit_pixels;
    }
    return img;
}

bool has_analytic_reference(const Scene& scene) {
    return scene.kind == SceneKind::Plane && scene.texture.checkerboard &&
           scene.texture.wrap_s == WrapMode::Repeat &&
           scene.texture.wrap_t == WrapMode::Repeat;
}

Result<Image> analytic_reference(const Scene& scene, const std::vector<ScenePixel>& pixels,
                                 const Executor& exec) {
    if (!has_analytic_reference(scene))
        return Error{ErrorCode::UnsupportedInput,
                     "analytic reference needs the built-in checkerboard on a plane with "
                     "repeat wrap"};
    if (pixels.size() != size_t(scene.width) * size_t(scene.height))
        return Error{ErrorCode::InvalidArgument,
                     "analytic_reference: pixel count mismatch"};
    auto img = Image::create(scene.width, scene.height, 3);
    if (!img) return img.status();
    ImageView out = img->view();
    const SceneTexture& t = scene.texture;
    exec.parallel_for(0, size_t(scene.height), 1, [&](size_t y0, size_t y1) {
        for (size_t y = y0; y < y1; ++y)
            for (int x = 0; x < scene.width; ++x) {
                const ScenePixel& p = pixels[y * size_t(scene.width) + size_t(x)];
                float* o = out.pixel(x, int(y));
                if (!p.hit) {
                    put_background(scene, o, 3);
                    continue;
                }
                const double odd = checker_box_average(t.checks, p.u, p.v, p.fp);
                for (size_t c = 0; c < 3; ++c)
                    o[c] = float((1 - odd) * t.color_a[c] + odd * t.color_b[c]);
            }
    });
    return img;
}

std::string_view to_string(PixelFilter f) {
    return f == PixelFilter::Box ? "box" : "gaussian";
}

std::optional<PixelFilter> parse_pixel_filter(std::string_view name) {
    if (name == "box") return PixelFilter::Box;
    if (name == "gaussian") return PixelFilter::Gaussian;
    return std::nullopt;
}

Result<Image> supersampled_reference(const Scene& scene, const SamplerTexture* texture,
                                     int samples_per_pixel, const Executor& exec,
                                     uint32_t seed, PixelFilter filter) {
    if (samples_per_pixel < 1 || samples_per_pixel > 65536)
        return Error{ErrorCode::InvalidArgument,
                     "supersampled_reference: samples per pixel must be in [1, 65536]"};
    if (!texture && !scene.texture.checkerboard)
        return Error{ErrorCode::UnsupportedInput,
                     "supersampled_reference: no texture given for an image-file scene"};
    std::optional<Sampler> sampler;
    int ch = 3;
    if (texture) {
        SampleOptions so;
        so.method = SampleMethod::Bilinear;
        so.wrap_s = scene.texture.wrap_s;
        so.wrap_t = scene.texture.wrap_t;
        auto s = Sampler::create(*texture, so);
        if (!s) return s.status();
        sampler = std::move(s.value());
        ch = texture->channels();
    }
    auto img = Image::create(scene.width, scene.height, ch);
    if (!img) return img.status();
    ImageView out = img->view();
    const int n = int(std::ceil(std::sqrt(double(samples_per_pixel)) - 1e-9));
    const CameraBasis b = camera_basis(scene);
    // Box: the strata cover the pixel square, equal weights. Gaussian: they cover the
    // square of side 2 kGaussRadius around the pixel centre, weighted by
    // exp(-r^2 / (2 kGaussSigma^2)) (r in pixels) and normalised by the weights' sum.
    const bool gauss = filter == PixelFilter::Gaussian;
    const double span = gauss ? 2 * kGaussRadius : 1.0,
                 off = gauss ? 0.5 - kGaussRadius : 0;
    exec.parallel_for(0, size_t(scene.height), 1, [&](size_t y0, size_t y1) {
        std::vector<double> acc(static_cast<size_t>(ch));
        std::vector<float> tmp(static_cast<size_t>(ch));
        for (size_t y = y0; y < y1; ++y)
            for (int x = 0; x < scene.width; ++x) {
                // One independent stream per pixel: the same bits for any thread count.
                uint64_t state = (uint64_t(seed) << 40) ^ (uint64_t(y) << 20) ^ uint64_t(x);
                splitmix64(state);
                std::fill(acc.begin(), acc.end(), 0.0);
                double wsum = 0;
                for (int sy = 0; sy < n; ++sy)
                    for (int sx = 0; sx < n; ++sx) {
                        const double jx = off + span * (sx + uniform01(state)) / n;
                        const double jy = off + span * (sy + uniform01(state)) / n;
                        const double rx = jx - 0.5, ry = jy - 0.5;
                        const double w = gauss ? std::exp(-(rx * rx + ry * ry) /
                                                          (2 * kGaussSigma * kGaussSigma))
                                               : 1.0;
                        wsum += w;
                        const ScenePixel p =
                            trace_ray(scene, b,
                                      camera_ray(b, scene.width, scene.height, x + jx,
                                                 double(y) + jy));
                        if (!p.hit) {
                            put_background(scene, tmp.data(), ch);
                        } else if (sampler) {
                            sampler->sample(p.u, p.v, Footprint{}, tmp.data());
                        } else {
                            const auto c = checker_color(scene.texture, p.u, p.v);
                            for (int k = 0; k < 3; ++k) tmp[size_t(k)] = c[size_t(k)];
                        }
                        for (int k = 0; k < ch; ++k) acc[size_t(k)] += w * tmp[size_t(k)];
                    }
                float* o = out.pixel(x, int(y));
                for (int k = 0; k < ch; ++k) o[k] = float(acc[size_t(k)] / wsum);
            }
    });
    return img;
}

}  // namespace texkit
