// Environment-map geometry: direction <-> texel maps of every projection, texel solid
// angles, cube packing and layout detection. The conventions are those of
// texkit/envmap/envmap.h (REFERENCE.md section 1); every formula below is commented with
// the axis it moves.
#include <algorithm>
#include <cmath>
#include <string>

#include "core/util.h"
#include "envmap/envmap_pvt.h"
#include "texkit/envmap/envmap.h"

namespace texkit {

Dir3 normalize(Dir3 d) {
    const double n = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
    if (!(n > 0) || !std::isfinite(n)) return {0, 0, 0};
    return {d.x / n, d.y / n, d.z / n};
}

std::optional<EnvProjection> parse_env_projection(std::string_view name) {
    const std::string n = detail::lower(name);
    if (n == "latlong" || n == "latlon" || n == "equirect" || n == "equirectangular")
        return EnvProjection::LatLong;
    if (n == "cube" || n == "cubemap") return EnvProjection::Cube;
    if (n == "lightprobe" || n == "probe" || n == "angular")
        return EnvProjection::LightProbe;
    if (n == "mirrorball" || n == "mirror-ball" || n == "ball")
        return EnvProjection::MirrorBall;
    if (n == "octahedral" || n == "octahedron" || n == "oct")
        return EnvProjection::Octahedral;
    return std::nullopt;
}

std::string_view to_string(EnvProjection p) {
    switch (p) {
    case EnvProjection::LatLong: return "latlong";
    case EnvProjection::Cube: return "cube";
    case EnvProjection::LightProbe: return "lightprobe";
    case EnvProjection::MirrorBall: return "mirrorball";
    case EnvProjection::Octahedral: return "octahedral";
    }
    return "latlong";
}

namespace {
struct LayoutName {
    EnvLayout layout;
    const char* name;
};
constexpr LayoutName kLayoutNames[] = {
    {EnvLayout::LatLong, "latlong"},       {EnvLayout::Faces, "faces"},
    {EnvLayout::StripH, "strip-h"},        {EnvLayout::StripV, "strip-v"},
    {EnvLayout::CrossH, "cross-h"},        {EnvLayout::CrossV, "cross-v"},
    {EnvLayout::Subimages, "subimages"},   {EnvLayout::LightProbe, "lightprobe"},
    {EnvLayout::MirrorBall, "mirrorball"}, {EnvLayout::Octahedral, "octahedral"},
};
}  // namespace

std::optional<EnvLayout> parse_env_layout(std::string_view name) {
    std::string n = detail::lower(name);
    std::replace(n.begin(), n.end(), '_', '-');
    for (const auto& l : kLayoutNames)
        if (n == l.name) return l.layout;
    if (n == "hstrip" || n == "strip") return EnvLayout::StripH;
    if (n == "vstrip") return EnvLayout::StripV;
    if (n == "hcross" || n == "cross") return EnvLayout::CrossH;
    if (n == "vcross") return EnvLayout::CrossV;
    if (n == "multi" || n == "cubefile") return EnvLayout::Subimages;
    if (auto p = parse_env_projection(n)) {
        switch (*p) {
        case EnvProjection::LatLong: return EnvLayout::LatLong;
        case EnvProjection::Cube: return EnvLayout::Faces;
        case EnvProjection::LightProbe: return EnvLayout::LightProbe;
        case EnvProjection::MirrorBall: return EnvLayout::MirrorBall;
        case EnvProjection::Octahedral: return EnvLayout::Octahedral;
        }
    }
    return std::nullopt;
}

std::string_view to_string(EnvLayout layout) {
    for (const auto& l : kLayoutNames)
        if (l.layout == layout) return l.name;
    return "latlong";
}

std::string env_layout_names() {
    std::string s;
    for (const auto& l : kLayoutNames) {
        if (!s.empty()) s += ", ";
        s += l.name;
    }
    return s;
}

EnvProjection projection_of(EnvLayout layout) {
    switch (layout) {
    case EnvLayout::LatLong: return EnvProjection::LatLong;
    case EnvLayout::LightProbe: return EnvProjection::LightProbe;
    case EnvLayout::MirrorBall: return EnvProjection::MirrorBall;
    case EnvLayout::Octahedral: return EnvProjection::Octahedral;
    default: return EnvProjection::Cube;
    }
}

std::string_view face_suffix(int face) {
    static constexpr const char* kSuffix[6] = {"px", "nx", "py", "ny", "pz", "nz"};
    return (face >= 0 && face < 6) ? kSuffix[face] : "px";
}

Dir3 latlong_direction(double u, double v) {
    const double phi = 2 * kPi * (0.5 - u);  // longitude: u = 0.5 looks along +Z
    const double theta = kPi * (0.5 - v);    // latitude: v = 0 is +Y (up)
    const double ct = std::cos(theta);
    return {std::sin(phi) * ct, std::sin(theta), std::cos(phi) * ct};
}

void latlong_coords(Dir3 d, double* u, double* v) {
    d = normalize(d);
    const double rho = std::hypot(d.x, d.z);
    const double phi = rho > 0 ? std::atan2(d.x, d.z) : 0.0;  // in (-pi, pi]
    const double theta = std::atan2(d.y, rho);                // in [-pi/2, pi/2]
    double uu = 0.5 - phi / (2 * kPi);                        // in [0, 1)
    if (uu >= 1) uu -= 1;
    if (uu < 0) uu += 1;
    *u = uu;
    *v = 0.5 - theta / kPi;
}

const FaceAxes& face_axes(int face) {
    // sc = sc_sign * d[sc_axis], tc = tc_sign * d[tc_axis], ma = ma_sign * d[ma_axis]
    // (the REFERENCE.md table).
    static constexpr FaceAxes kAxes[6] = {
        {2, -1, 1, -1, 0, +1},  // +X: (-z, -y, x)
        {2, +1, 1, -1, 0, -1},  // -X: (+z, -y, -x)
        {0, +1, 2, +1, 1, +1},  // +Y: (+x, +z, y)
        {0, +1, 2, -1, 1, -1},  // -Y: (+x, -z, -y)
        {0, +1, 1, -1, 2, +1},  // +Z: (+x, -y, z)
        {0, -1, 1, -1, 2, -1},  // -Z: (-x, -y, -z)
    };
    return kAxes[std::clamp(face, 0, 5)];
}

CubeCoord cube_coords(Dir3 d) {
    const double ax = std::fabs(d.x), ay = std::fabs(d.y), az = std::fabs(d.z);
    int face;
    // Largest |component|; ties go to z, then y (the Vulkan rule).
    if (az >= ax && az >= ay)
        face = d.z >= 0 ? 4 : 5;
    else if (ay >= ax)
        face = d.y >= 0 ? 2 : 3;
    else
        face = d.x >= 0 ? 0 : 1;
    CubeCoord c;
    c.face = face;
    const FaceAxes& f = face_axes(face);
    const double comp[3] = {d.x, d.y, d.z};
    const double ma = std::fabs(comp[f.ma_axis]);
    if (!(ma > 0)) {  // the zero vector
        c.s = c.t = 0.5;
        return c;
    }
    c.s = (f.sc_sign * comp[f.sc_axis] / ma + 1) * 0.5;
    c.t = (f.tc_sign * comp[f.tc_axis] / ma + 1) * 0.5;
    return c;
}

bool cube_coords_on_face(Dir3 d, int face, double* s, double* t) {
    const FaceAxes& f = face_axes(face);
    const double comp[3] = {d.x, d.y, d.z};
    const double ma = f.ma_sign * comp[f.ma_axis];
    if (!(ma > 0)) return false;
    *s = (f.sc_sign * comp[f.sc_axis] / ma + 1) * 0.5;
    *t = (f.tc_sign * comp[f.tc_axis] / ma + 1) * 0.5;
    return true;
}

Dir3 cube_direction(int face, double s, double t) {
    const FaceAxes& f = face_axes(face);
    double comp[3];
    // Invert the table with |ma| = 1: the point (sc, tc) on the face plane.
    comp[f.sc_axis] = f.sc_sign * (2 * s - 1);
    comp[f.tc_axis] = f.tc_sign * (2 * t - 1);
    comp[f.ma_axis] = f.ma_sign * 1.0;
    return normalize({comp[0], comp[1], comp[2]});
}

namespace {
inline double sgn(double x) {
    return x >= 0 ? 1.0 : -1.0;
}

// Folds a point of the octahedral square's plane back into [-1,1]^2: crossing an outer
// edge continues on the mirrored side of the same edge ((1, y) and (1, -y) are the
// same direction), which is how the octahedral map tiles.
void oct_fold(double* px, double* py) {
    for (int k = 0; k < 4; ++k) {
        if (*px > 1) {
            *px = 2 - *px;
            *py = -*py;
        } else if (*px < -1) {
            *px = -2 - *px;
            *py = -*py;
        } else if (*py > 1) {
            *py = 2 - *py;
            *px = -*px;
        } else if (*py < -1) {
            *py = -2 - *py;
            *px = -*px;
        } else {
            break;
        }
    }
    *px = std::clamp(*px, -1.0, 1.0);
    *py = std::clamp(*py, -1.0, 1.0);
}
}  // namespace

Dir3 probe_direction(EnvProjection p, double u, double v, bool* valid) {
    bool ok = true;
    Dir3 d{0, 0, 1};
    if (p == EnvProjection::Octahedral) {
        double px = 2 * u - 1, py = 2 * v - 1;  // py grows downward, toward +Z
        oct_fold(&px, &py);
        const double y = 1 - std::fabs(px) - std::fabs(py);
        double x = px, z = py;
        if (y < 0) {  // lower hemisphere, folded into the corners
            x = sgn(px) * (1 - std::fabs(py));
            z = sgn(py) * (1 - std::fabs(px));
        }
        d = normalize({x, y, z});
    } else if (p == EnvProjection::LightProbe || p == EnvProjection::MirrorBall) {
        const double px = 2 * u - 1, py = 1 - 2 * v;  // x right, y up
        const double r = std::hypot(px, py);
        ok = r <= 1;
        double theta;  // angle from +Z
        if (p == EnvProjection::LightProbe)
            theta = kPi * r;  // r > 1 continues past -Z (sin < 0 flips the azimuth)
        else
            theta = 2 * std::asin(std::min(r, 1.0));
        if (r > 0) {
            const double st = std::sin(theta) / r;
            d = normalize({px * st, py * st, std::cos(theta)});
        }
    } else if (p == EnvProjection::LatLong) {
        d = latlong_direction(u, v);
    }
    if (valid) *valid = ok;
    return d;
}

void probe_coords(EnvProjection p, Dir3 d, double* u, double* v) {
    d = normalize(d);
    if (p == EnvProjection::Octahedral) {
        const double l1 = std::fabs(d.x) + std::fabs(d.y) + std::fabs(d.z);
        double px = l1 > 0 ? d.x / l1 : 0, pz = l1 > 0 ? d.z / l1 : 0;
        if (d.y < 0) {
            const double fx = sgn(px) * (1 - std::fabs(pz));
            const double fz = sgn(pz) * (1 - std::fabs(px));
            px = fx;
            pz = fz;
        }
        *u = (px + 1) * 0.5;
        *v = (pz + 1) * 0.5;
    } else if (p == EnvProjection::LightProbe || p == EnvProjection::MirrorBall) {
        const double theta = std::acos(std::clamp(d.z, -1.0, 1.0));
        const double r = p == EnvProjection::LightProbe ? theta / kPi : std::sin(theta / 2);
        const double h = std::hypot(d.x, d.y);
        const double px = h > 0 ? d.x / h * r : r, py = h > 0 ? d.y / h * r : 0;
        *u = (px + 1) * 0.5;
        *v = (1 - py) * 0.5;
    } else if (p == EnvProjection::LatLong) {
        latlong_coords(d, u, v);
    } else {
        const CubeCoord c = cube_coords(d);
        *u = c.s;
        *v = c.t;
    }
}

double param_density(EnvProjection p, double u, double v) {
    switch (p) {
    case EnvProjection::LatLong: {
        // d omega = (2 pi du)(pi dv) cos(theta)
        const double theta = kPi * (0.5 - v);
        return 2 * kPi * kPi * std::max(0.0, std::cos(theta));
    }
    case EnvProjection::Cube: {
        // Face plane at distance 1, (sc, tc) = 2 (s, t) - 1: d omega = dA / r^3.
        const double sc = 2 * u - 1, tc = 2 * v - 1;
        const double r2 = 1 + sc * sc + tc * tc;
        return 4 / (r2 * std::sqrt(r2));
    }
    case EnvProjection::Octahedral: {
        // The square maps piecewise-linearly onto the octahedron |x|+|y|+|z| = 1 (area
        // factor sqrt(3)), whose faces are at distance 1/sqrt(3): d omega = dA_p / |q|^3
        // with q the octahedron point, |q| = 1/L1(d); dA_p = 4 du dv.
        const Dir3 d = probe_direction(p, u, v, nullptr);
        const double l1 = std::fabs(d.x) + std::fabs(d.y) + std::fabs(d.z);
        return 4 * l1 * l1 * l1;
    }
    case EnvProjection::LightProbe: {
        // r = theta / pi: d omega = sin(theta) d theta d phi = pi sin(pi r) / r dA_p.
        const double px = 2 * u - 1, py = 1 - 2 * v;
        const double r = std::hypot(px, py);
        if (r > 1) return 0;
        return 4 * (r > 1e-12 ? kPi * std::sin(kPi * r) / r : kPi * kPi);
    }
    case EnvProjection::MirrorBall: {
        // r = sin(theta / 2): d omega = 4 dA_p, equal-area.
        const double px = 2 * u - 1, py = 1 - 2 * v;
        return std::hypot(px, py) > 1 ? 0 : 16.0;
    }
    }
    return 0;
}

double cube_texel_solid_angle(int n, int i, int j) {
    auto area = [](double x, double y) {
        return std::atan2(x * y, std::sqrt(x * x + y * y + 1));
    };
    const double x0 = 2.0 * i / n - 1, x1 = 2.0 * (i + 1) / n - 1;
    const double y0 = 2.0 * j / n - 1, y1 = 2.0 * (j + 1) / n - 1;
    return area(x0, y0) - area(x0, y1) - area(x1, y0) + area(x1, y1);
}

double latlong_texel_solid_angle(int w, int h, int j) {
    // Polar angle (from +Y) of the row's top and bottom edges.
    const double a_top = kPi * j / h, a_bottom = kPi * (j + 1) / h;
    return (2 * kPi / w) * (std::cos(a_top) - std::cos(a_bottom));
}

double texel_solid_angle(EnvProjection p, int w, int h, int i, int j) {
    if (p == EnvProjection::Cube) return cube_texel_solid_angle(w, i, j);
    if (p == EnvProjection::LatLong) return latlong_texel_solid_angle(w, h, j);
    // 4 x 4 midpoint quadrature of the parameter density over the texel.
    constexpr int kN = 4;
    double sum = 0;
    for (int b = 0; b < kN; ++b)
        for (int a = 0; a < kN; ++a)
            sum += param_density(p, (i + (a + 0.5) / kN) / w, (j + (b + 0.5) / kN) / h);
    return sum / (kN * kN) / (double(w) * h);
}

Status EnvImage::validate() const {
    if (projection == EnvProjection::Cube) {
        if (planes.size() != 6)
            return {ErrorCode::InvalidArgument,
                    "a cube map needs 6 faces, got " + std::to_string(planes.size())};
        const int n = planes[0].width();
        for (int f = 0; f < 6; ++f) {
            const Image& im = planes[f];
            if (im.empty() || im.width() != im.height())
                return {ErrorCode::InvalidArgument,
                        "cube face " + std::string(face_suffix(f)) + " is not square (" +
                            std::to_string(im.width()) + "x" + std::to_string(im.height()) +
                            ")"};
            if (im.width() != n || im.channels() != planes[0].channels())
                return {ErrorCode::InvalidArgument,
                        "cube faces differ in size or channels: face px is " +
                            std::to_string(n) + "x" + std::to_string(n) + ", face " +
                            std::string(face_suffix(f)) + " is " +
                            std::to_string(im.width()) + "x" + std::to_string(im.height())};
        }
        return {};
    }
    if (planes.size() != 1 || planes[0].empty())
        return {ErrorCode::InvalidArgument, std::string(to_string(projection)) +
                                                " map needs exactly one non-empty image"};
    const int w = planes[0].width(), h = planes[0].height();
    if (projection == EnvProjection::LatLong) {
        if (w != 2 * h)
            return {ErrorCode::InvalidArgument, "a lat-long map must be 2:1, got " +
                                                    std::to_string(w) + "x" +
                                                    std::to_string(h)};
    } else if (w != h) {
        return {ErrorCode::InvalidArgument,
                std::string(to_string(projection)) + " map must be square, got " +
                    std::to_string(w) + "x" + std::to_string(h)};
    }
    return {};
}

namespace {
// Cell (column, row) of each face in a packed layout, in units of the face size, and
// whether it is stored rotated by 180 degrees. Column -1: not in this layout.
struct Cell {
    int col, row;
    bool rot180;
};
bool layout_cells(EnvLayout layout, Cell cells[6], int* cols, int* rows) {
    switch (layout) {
    case EnvLayout::StripH:
        for (int f = 0; f < 6; ++f) cells[f] = {f, 0, false};
        *cols = 6;
        *rows = 1;
        return true;
    case EnvLayout::StripV:
        for (int f = 0; f < 6; ++f) cells[f] = {0, f, false};
        *cols = 1;
        *rows = 6;
        return true;
    case EnvLayout::CrossH:
        // Middle row -X +Z +X -Z, +Y above +Z, -Y below +Z.
        cells[0] = {2, 1, false};
        cells[1] = {0, 1, false};
        cells[2] = {1, 0, false};
        cells[3] = {1, 2, false};
        cells[4] = {1, 1, false};
        cells[5] = {3, 1, false};
        *cols = 4;
        *rows = 3;
        return true;
    case EnvLayout::CrossV:
        // +Y top, middle row -X +Z +X, -Y below +Z, -Z at the bottom rotated 180 degrees.
        cells[0] = {2, 1, false};
        cells[1] = {0, 1, false};
        cells[2] = {1, 0, false};
        cells[3] = {1, 2, false};
        cells[4] = {1, 1, false};
        cells[5] = {1, 3, true};
        *cols = 3;
        *rows = 4;
        return true;
    default: return false;
    }
}
}  // namespace

void packed_size(EnvLayout layout, int n, int* width, int* height) {
    Cell cells[6];
    int cols = 1, rows = 1;
    if (!layout_cells(layout, cells, &cols, &rows)) cols = rows = 1;
    *width = cols * n;
    *height = rows * n;
}

Result<Image> pack_cube(const EnvImage& cube, EnvLayout layout) {
    if (cube.projection != EnvProjection::Cube)
        return Error{ErrorCode::InvalidArgument, "pack_cube needs a cube map"};
    if (Status s = cube.validate(); !s) return s;
    Cell cells[6];
    int cols, rows;
    if (!layout_cells(layout, cells, &cols, &rows))
        return Error{ErrorCode::InvalidArgument, "layout " +
                                                     std::string(to_string(layout)) +
                                                     " is not a single-image cube layout"};
    const int n = cube.planes[0].width(), ch = cube.channels();
    auto img = Image::create(cols * n, rows * n, ch);
    if (!img) return img.error();
    ImageView dst = img->view();
    for (int f = 0; f < 6; ++f) {
        ConstImageView src = cube.planes[f].cview();
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                const int sx = cells[f].rot180 ? n - 1 - x : x;
                const int sy = cells[f].rot180 ? n - 1 - y : y;
                std::copy_n(src.pixel(sx, sy), ch,
                            dst.pixel(cells[f].col * n + x, cells[f].row * n + y));
            }
    }
    return img;
}

Result<EnvImage> unpack_cube(ConstImageView packed, EnvLayout layout) {
    Cell cells[6];
    int cols, rows;
    if (!layout_cells(layout, cells, &cols, &rows))
        return Error{ErrorCode::InvalidArgument, "layout " +
                                                     std::string(to_string(layout)) +
                                                     " is not a single-image cube layout"};
    const int w = packed.width, h = packed.height;
    if (w <= 0 || h <= 0 || w % cols != 0 || h % rows != 0 || w / cols != h / rows)
        return Error{ErrorCode::InvalidArgument,
                     std::string(to_string(layout)) + " needs " + std::to_string(cols) +
                         "N x " + std::to_string(rows) + "N pixels, got " +
                         std::to_string(w) + "x" + std::to_string(h)};
    const int n = w / cols, ch = packed.channels;
    EnvImage out;
    out.projection = EnvProjection::Cube;
    for (int f = 0; f < 6; ++f) {
        auto face = Image::create_uninitialized(n, n, ch);  // every texel copied below
        if (!face) return face.error();
        ImageView dst = face->view();
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                const int dx = cells[f].rot180 ? n - 1 - x : x;
                const int dy = cells[f].rot180 ? n - 1 - y : y;
                std::copy_n(packed.pixel(cells[f].col * n + x, cells[f].row * n + y), ch,
                            dst.pixel(dx, dy));
            }
        out.planes.push_back(std::move(face.value()));
    }
    return out;
}

std::optional<EnvLayout> detect_layout(int width, int height) {
    if (width <= 0 || height <= 0) return std::nullopt;
    if (width == 2 * height) return EnvLayout::LatLong;
    if (width == 6 * height) return EnvLayout::StripH;
    if (height == 6 * width) return EnvLayout::StripV;
    if (width % 4 == 0 && height % 3 == 0 && width / 4 == height / 3)
        return EnvLayout::CrossH;
    if (width % 3 == 0 && height % 4 == 0 && width / 3 == height / 4)
        return EnvLayout::CrossV;
    return std::nullopt;
}

Result<EnvImage> allocate_env_uninitialized(EnvProjection p, int w, int h, int channels) {
    EnvImage e;
    e.projection = p;
    for (int k = 0; k < (p == EnvProjection::Cube ? 6 : 1); ++k) {
        auto img = Image::create_uninitialized(w, h, channels);
        if (!img) return img.error();
        e.planes.push_back(std::move(img.value()));
    }
    return e;
}

std::array<double, 9> orientation_matrix(const EnvOrientation& o) {
    using M = std::array<double, 9>;
    auto mul = [](const M& a, const M& b) {
        M r{};
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j)
                for (int k = 0; k < 3; ++k) r[i * 3 + j] += a[i * 3 + k] * b[k * 3 + j];
        return r;
    };
    M up = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    if (o.up == UpAxis::Z) up = {1, 0, 0, 0, 0, 1, 0, -1, 0};  // (x, y, z) -> (x, z, -y)
    const M flip = o.flip ? M{-1, 0, 0, 0, 1, 0, 0, 0, 1} : M{1, 0, 0, 0, 1, 0, 0, 0, 1};
    // Longitude phi = atan2(x, z) grows by a: x' = x cos a + z sin a, z' = z cos a - x sin
    // a.
    const double a = o.rotate_degrees * kPi / 180.0;
    const double c = std::cos(a), s = std::sin(a);
    const M rot = {c, 0, s, 0, 1, 0, -s, 0, c};
    return mul(rot, mul(flip, up));
}

}  // namespace texkit
