// Environment maps: conventions, solid angles, layouts, filtering invariants.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <random>

#include "texkit/envmap/envmap.h"

using namespace texkit;

namespace {
constexpr double kPi = 3.14159265358979323846;

using Fn = std::function<double(Dir3)>;

// A smooth function of direction (low-order spherical harmonics plus a tilt).
double smooth(Dir3 d) {
    return 0.5 + 0.3 * d.x + 0.2 * d.y * d.y - 0.25 * d.z * d.y + 0.1 * d.z;
}

// One plane of projection p filled with f at texel centres (1 channel, or 3 with
// the channels f, 2f, 1 - f).
EnvImage make_env(EnvProjection p, int size, const Fn& f, int channels = 1) {
    EnvImage e;
    e.projection = p;
    int w, h;
    env_plane_size(p, size, &w, &h);
    const int planes = p == EnvProjection::Cube ? 6 : 1;
    for (int k = 0; k < planes; ++k) {
        Image img(w, h, channels);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const double u = (x + 0.5) / w, v = (y + 0.5) / h;
                Dir3 d;
                bool valid = true;
                if (p == EnvProjection::Cube)
                    d = cube_direction(k, u, v);
                else if (p == EnvProjection::LatLong)
                    d = latlong_direction(u, v);
                else
                    d = probe_direction(p, u, v, &valid);
                const double val = valid ? f(d) : 0.0;
                img.at(x, y, 0) = float(val);
                if (channels >= 3) {
                    img.at(x, y, 1) = float(2 * val);
                    img.at(x, y, 2) = float(1 - val);
                }
            }
        e.planes.push_back(std::move(img));
    }
    return e;
}

Dir3 texel_dir(EnvProjection p, int w, int h, int plane, int x, int y, bool* valid) {
    const double u = (x + 0.5) / w, v = (y + 0.5) / h;
    *valid = true;
    if (p == EnvProjection::Cube) return cube_direction(plane, u, v);
    if (p == EnvProjection::LatLong) return latlong_direction(u, v);
    return probe_direction(p, u, v, valid);
}

double angle(Dir3 a, Dir3 b) {
    a = normalize(a);
    b = normalize(b);
    const double c = a.x * b.x + a.y * b.y + a.z * b.z;
    const Dir3 x{a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
    return std::atan2(std::sqrt(x.x * x.x + x.y * x.y + x.z * x.z), c);
}

const EnvProjection kAll[] = {EnvProjection::LatLong, EnvProjection::Cube,
                              EnvProjection::LightProbe, EnvProjection::MirrorBall,
                              EnvProjection::Octahedral};

void expect_dir(Dir3 d, double x, double y, double z) {
    EXPECT_NEAR(d.x, x, 1e-12);
    EXPECT_NEAR(d.y, y, 1e-12);
    EXPECT_NEAR(d.z, z, 1e-12);
}
}  // namespace

TEST(EnvConventions, LatLongAxes) {
    expect_dir(latlong_direction(0.5, 0.5), 0, 0, 1);   // centre looks along +Z
    expect_dir(latlong_direction(0.25, 0.5), 1, 0, 0);  // u = 0.25 -> +X
    expect_dir(latlong_direction(0.75, 0.5), -1, 0, 0);
    expect_dir(latlong_direction(0.0, 0.5), 0, 0, -1);  // the seam looks along -Z
    expect_dir(latlong_direction(0.3, 0.0), 0, 1, 0);   // top row: +Y
    expect_dir(latlong_direction(0.3, 1.0), 0, -1, 0);
    // The texel-centred inverse.
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> U(0.001, 0.999);
    for (int i = 0; i < 200; ++i) {
        const double u = U(rng), v = U(rng);
        double u2, v2;
        latlong_coords(latlong_direction(u, v), &u2, &v2);
        EXPECT_NEAR(u, u2, 1e-9);
        EXPECT_NEAR(v, v2, 1e-9);
    }
}

TEST(EnvConventions, CubeTableAndTieRule) {
    // Face centres.
    const Dir3 axes[6] = {{1, 0, 0},  {-1, 0, 0}, {0, 1, 0},
                          {0, -1, 0}, {0, 0, 1},  {0, 0, -1}};
    for (int f = 0; f < 6; ++f) {
        const CubeCoord c = cube_coords(axes[f]);
        EXPECT_EQ(c.face, f);
        EXPECT_DOUBLE_EQ(c.s, 0.5);
        EXPECT_DOUBLE_EQ(c.t, 0.5);
    }
    // +X: (sc, tc) = (-z, -y): d = (1, 0.5, -0.5) -> s = 0.75, t = 0.25.
    CubeCoord c = cube_coords({1, 0.5, -0.5});
    EXPECT_EQ(c.face, 0);
    EXPECT_DOUBLE_EQ(c.s, 0.75);
    EXPECT_DOUBLE_EQ(c.t, 0.25);
    // -Y: (sc, tc) = (x, -z): d = (0.5, -1, 0.5) -> s = 0.75, t = 0.25.
    c = cube_coords({0.5, -1, 0.5});
    EXPECT_EQ(c.face, 3);
    EXPECT_DOUBLE_EQ(c.s, 0.75);
    EXPECT_DOUBLE_EQ(c.t, 0.25);
    // +Y: (x, z): top of the face (t = 0) looks toward -Z.
    c = cube_coords({0, 1, -0.9});
    EXPECT_EQ(c.face, 2);
    EXPECT_NEAR(c.t, 0.05, 1e-12);
    // -Z: (-x, -y): s grows toward -X.
    c = cube_coords({-0.5, 0, -1});
    EXPECT_EQ(c.face, 5);
    EXPECT_DOUBLE_EQ(c.s, 0.75);
    // Ties: z over y over x (Vulkan).
    EXPECT_EQ(cube_coords({1, 1, 1}).face, 4);
    EXPECT_EQ(cube_coords({1, -1, -1}).face, 5);
    EXPECT_EQ(cube_coords({1, 1, 0}).face, 2);
    EXPECT_EQ(cube_coords({-1, -1, 0.5}).face, 3);
    // Inverse.
    std::mt19937 rng(2);
    std::normal_distribution<double> N;
    for (int i = 0; i < 500; ++i) {
        const Dir3 d = normalize({N(rng), N(rng), N(rng)});
        const CubeCoord cc = cube_coords(d);
        EXPECT_LT(angle(cube_direction(cc.face, cc.s, cc.t), d), 1e-12);
        EXPECT_GE(cc.s, 0);
        EXPECT_LE(cc.s, 1);
    }
}

TEST(EnvConventions, ProbeAndOctahedralAxes) {
    // Light probe (maketx --lightprobe): centre +Z, right +X, up +Y, rim -Z.
    bool valid;
    expect_dir(probe_direction(EnvProjection::LightProbe, 0.5, 0.5, &valid), 0, 0, 1);
    expect_dir(probe_direction(EnvProjection::LightProbe, 0.75, 0.5, &valid), 1, 0, 0);
    expect_dir(probe_direction(EnvProjection::LightProbe, 0.5, 0.25, &valid), 0, 1, 0);
    expect_dir(probe_direction(EnvProjection::LightProbe, 1.0, 0.5, &valid), 0, 0, -1);
    probe_direction(EnvProjection::LightProbe, 0.95, 0.95, &valid);
    EXPECT_FALSE(valid);
    // Mirror ball: r = sin(theta/2): +X at r = sin(45 deg).
    const double r = std::sin(kPi / 4);
    expect_dir(probe_direction(EnvProjection::MirrorBall, (1 + r) / 2, 0.5, &valid), 1, 0,
               0);
    // Octahedral: centre +Y, right +X, down +Z, corners -Y.
    expect_dir(probe_direction(EnvProjection::Octahedral, 0.5, 0.5, &valid), 0, 1, 0);
    expect_dir(probe_direction(EnvProjection::Octahedral, 1.0, 0.5, &valid), 1, 0, 0);
    expect_dir(probe_direction(EnvProjection::Octahedral, 0.5, 1.0, &valid), 0, 0, 1);
    expect_dir(probe_direction(EnvProjection::Octahedral, 0.0, 0.0, &valid), 0, -1, 0);
    std::mt19937 rng(3);
    std::normal_distribution<double> N;
    for (EnvProjection p :
         {EnvProjection::LightProbe, EnvProjection::MirrorBall, EnvProjection::Octahedral})
        for (int i = 0; i < 300; ++i) {
            const Dir3 d = normalize({N(rng), N(rng), N(rng)});
            double u, v;
            probe_coords(p, d, &u, &v);
            EXPECT_LT(angle(probe_direction(p, u, v, &valid), d), 1e-7) << to_string(p);
        }
}

TEST(EnvSolidAngle, SumsToFourPi) {
    for (int n : {1, 2, 3, 7, 64}) {
        double sum = 0;
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) sum += cube_texel_solid_angle(n, i, j);
        EXPECT_NEAR(6 * sum, 4 * kPi, 1e-12) << n;
    }
    // 1x1 face: a sixth of the sphere exactly.
    EXPECT_NEAR(cube_texel_solid_angle(1, 0, 0), 4 * kPi / 6, 1e-14);
    for (int w : {2, 8, 64, 1000}) {
        double sum = 0;
        for (int j = 0; j < w / 2; ++j) sum += w * latlong_texel_solid_angle(w, w / 2, j);
        EXPECT_NEAR(sum, 4 * kPi, 1e-11) << w;
    }
    // Numerically integrated projections.
    for (EnvProjection p : {EnvProjection::Octahedral, EnvProjection::LightProbe,
                            EnvProjection::MirrorBall}) {
        const EnvMapStats st = env_map_stats(p, 128, 128);
        EXPECT_NEAR(st.total_solid_angle, 4 * kPi, 4 * kPi * 5e-3) << to_string(p);
    }
    const EnvMapStats cube = env_map_stats(EnvProjection::Cube, 256, 256);
    EXPECT_NEAR(cube.total_solid_angle, 4 * kPi, 1e-9);
    EXPECT_EQ(cube.texels, size_t(6 * 256 * 256));
    // Cube distortion tends to 3 sqrt(3) (corner vs centre).
    EXPECT_NEAR(cube.distortion, 3 * std::sqrt(3.0), 0.05);
}

TEST(EnvLayout, DetectAndParse) {
    EXPECT_EQ(detect_layout(512, 256), EnvLayout::LatLong);
    EXPECT_EQ(detect_layout(600, 100), EnvLayout::StripH);
    EXPECT_EQ(detect_layout(100, 600), EnvLayout::StripV);
    EXPECT_EQ(detect_layout(400, 300), EnvLayout::CrossH);
    EXPECT_EQ(detect_layout(300, 400), EnvLayout::CrossV);
    EXPECT_FALSE(detect_layout(256, 256));  // square: probe or octahedral, ambiguous
    EXPECT_FALSE(detect_layout(500, 300));
    EXPECT_FALSE(detect_layout(401, 301));
    for (EnvLayout l :
         {EnvLayout::LatLong, EnvLayout::Faces, EnvLayout::StripH, EnvLayout::StripV,
          EnvLayout::CrossH, EnvLayout::CrossV, EnvLayout::Subimages, EnvLayout::LightProbe,
          EnvLayout::MirrorBall, EnvLayout::Octahedral})
        EXPECT_EQ(parse_env_layout(to_string(l)), l);
    EXPECT_FALSE(parse_env_layout("diagonal"));
    EXPECT_EQ(parse_env_projection("equirect"), EnvProjection::LatLong);
}

TEST(EnvLayout, PackUnpackRoundTripAndErrors) {
    const EnvImage cube = make_env(EnvProjection::Cube, 5, smooth, 3);
    for (EnvLayout l :
         {EnvLayout::StripH, EnvLayout::StripV, EnvLayout::CrossH, EnvLayout::CrossV}) {
        auto packed = pack_cube(cube, l);
        ASSERT_TRUE(packed.ok());
        int w, h;
        packed_size(l, 5, &w, &h);
        EXPECT_EQ(packed->width(), w);
        EXPECT_EQ(packed->height(), h);
        EXPECT_EQ(detect_layout(w, h), l);
        auto back = unpack_cube(packed->cview(), l);
        ASSERT_TRUE(back.ok());
        for (int f = 0; f < 6; ++f)
            for (size_t i = 0; i < cube.planes[f].size(); ++i)
                ASSERT_EQ(back->planes[f].data()[i], cube.planes[f].data()[i]);
    }
    Image bad(401, 300, 3);
    auto r = unpack_cube(bad.cview(), EnvLayout::CrossH);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("4N x 3N"), std::string::npos);
    EXPECT_FALSE(pack_cube(cube, EnvLayout::Faces).ok());
    // Validation.
    EnvImage ll;
    ll.projection = EnvProjection::LatLong;
    ll.planes.emplace_back(100, 60, 3);
    EXPECT_FALSE(ll.validate().ok());
    EnvImage mixed = make_env(EnvProjection::Cube, 4, smooth);
    mixed.planes[3] = Image(5, 5, 1);
    const Status s = mixed.validate();
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.message().find("ny"), std::string::npos);
}

// In a cross, every pair of neighbouring pixels that both belong to faces shows
// neighbouring directions: the faces are continuous across every shared edge.
TEST(EnvLayout, CrossesAreContinuousAcrossSharedEdges) {
    const int n = 16;
    EnvImage cube;
    cube.projection = EnvProjection::Cube;
    for (int f = 0; f < 6; ++f) {
        Image img(n, n, 4);
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                const Dir3 d = cube_direction(f, (x + 0.5) / n, (y + 0.5) / n);
                img.at(x, y, 0) = float(d.x);
                img.at(x, y, 1) = float(d.y);
                img.at(x, y, 2) = float(d.z);
                img.at(x, y, 3) = 1;  // marks a face pixel
            }
        cube.planes.push_back(std::move(img));
    }
    const double max_step = 2.0 / n * 1.01;  // the largest texel spacing (face centre)
    for (EnvLayout l : {EnvLayout::CrossH, EnvLayout::CrossV, EnvLayout::StripH}) {
        auto packed = pack_cube(cube, l);
        ASSERT_TRUE(packed.ok());
        const Image& p = packed.value();
        int seams = 0;
        for (int y = 0; y < p.height(); ++y)
            for (int x = 0; x < p.width(); ++x) {
                for (int k = 0; k < 2; ++k) {
                    const int x2 = x + (k == 0), y2 = y + (k == 1);
                    if (x2 >= p.width() || y2 >= p.height()) continue;
                    if (p.at(x, y, 3) == 0 || p.at(x2, y2, 3) == 0) continue;
                    const bool across = (x / n != x2 / n) || (y / n != y2 / n);
                    const Dir3 a{p.at(x, y, 0), p.at(x, y, 1), p.at(x, y, 2)};
                    const Dir3 b{p.at(x2, y2, 0), p.at(x2, y2, 1), p.at(x2, y2, 2)};
                    if (l == EnvLayout::StripH) {
                        // A strip has no promise across cells: only inside faces.
                        if (!across) {
                            EXPECT_LT(angle(a, b), max_step);
                        }
                        continue;
                    }
                    EXPECT_LT(angle(a, b), max_step) << to_string(l) << " at " << x << ","
                                                     << y << " -> " << x2 << "," << y2;
                    seams += across;
                }
            }
        if (l != EnvLayout::StripH) {
            EXPECT_EQ(seams, 5 * n) << to_string(l);  // 5 shared edges
        }
    }
}

TEST(EnvOrientation, Matrix) {
    auto m = orientation_matrix({UpAxis::Y, false, 90});
    auto apply = [&](Dir3 d) {
        return Dir3{m[0] * d.x + m[1] * d.y + m[2] * d.z,
                    m[3] * d.x + m[4] * d.y + m[5] * d.z,
                    m[6] * d.x + m[7] * d.y + m[8] * d.z};
    };
    expect_dir(apply({1, 0, 0}), 0, 0, -1);  // +X turns toward -Z
    expect_dir(apply({0, 0, 1}), 1, 0, 0);   // longitude grows by 90 degrees
    m = orientation_matrix({UpAxis::Z, false, 0});
    expect_dir(apply({0, 0, 1}), 0, 1, 0);  // the input's +Z becomes up
    expect_dir(apply({0, 1, 0}), 0, 0, -1);
    m = orientation_matrix({UpAxis::Y, true, 0});
    expect_dir(apply({1, 0, 0}), -1, 0, 0);
}

// The white furnace: a constant environment stays constant through every conversion.
TEST(EnvConvert, ConstantStaysConstantEverywhere) {
    Executor exec(2);
    const Fn one = [](Dir3) { return 1.0; };
    for (EnvProjection from : kAll)
        for (EnvProjection to : kAll) {
            const int in_size = from == EnvProjection::LatLong ? 64 : 32;
            const EnvImage in = make_env(from, in_size, one, 3);
            // Downsizing, upsizing and odd sizes.
            for (int size : {8, 7, 50}) {
                if (to == EnvProjection::LatLong && size % 2) continue;
                EnvConvertOptions opt;
                opt.orientation.rotate_degrees = 17;
                auto out = convert_env(in, to, size, opt, exec);
                ASSERT_TRUE(out.ok()) << out.error().message;
                float worst = 0;
                for (size_t k = 0; k < out->planes.size(); ++k) {
                    const Image& im = out->planes[k];
                    for (int y = 0; y < im.height(); ++y)
                        for (int x = 0; x < im.width(); ++x) {
                            bool valid;
                            texel_dir(to, im.width(), im.height(), int(k), x, y, &valid);
                            if (!valid) continue;
                            // Light-probe inputs: 1 inside the disc, 0 outside: weights 0.
                            worst = std::max(worst, std::fabs(im.at(x, y, 0) - 1.f));
                            worst = std::max(worst, std::fabs(im.at(x, y, 2) - 0.f));
                        }
                }
                EXPECT_LT(worst, 1e-5)
                    << to_string(from) << " -> " << to_string(to) << " " << size;
            }
        }
}

namespace {
// Max and RMS error of env against f at texel centres, split into groups by `group`.
struct Err {
    double max = 0, sum2 = 0;
    size_t n = 0;
    void add(double e) {
        max = std::max(max, std::fabs(e));
        sum2 += e * e;
        ++n;
    }
    double rms() const { return n ? std::sqrt(sum2 / n) : 0; }
};
}  // namespace

TEST(EnvConvert, RoundTripOfSmoothFunction) {
    Executor exec(2);
    const EnvImage ll = make_env(EnvProjection::LatLong, 256, smooth);
    EnvConvertOptions opt;
    auto cube = convert_env(ll, EnvProjection::Cube, 64, opt, exec);
    ASSERT_TRUE(cube.ok());
    // The cube against the analytic function: edge texels vs interior.
    Err edge, interior;
    for (int f = 0; f < 6; ++f)
        for (int y = 0; y < 64; ++y)
            for (int x = 0; x < 64; ++x) {
                const double e = cube->planes[f].at(x, y, 0) -
                                 smooth(cube_direction(f, (x + 0.5) / 64, (y + 0.5) / 64));
                (x == 0 || y == 0 || x == 63 || y == 63 ? edge : interior).add(e);
            }
    EXPECT_LT(interior.max, 2e-3);
    EXPECT_LT(edge.max, 2e-3);  // no seam: edges as good as the interior
    EXPECT_LT(edge.rms(), 2 * interior.rms() + 1e-4);
    auto back = convert_env(cube.value(), EnvProjection::LatLong, 256, opt, exec);
    ASSERT_TRUE(back.ok());
    Err polar, equator, all;
    for (int y = 0; y < 128; ++y)
        for (int x = 0; x < 256; ++x) {
            const double e = back->planes[0].at(x, y, 0) - ll.planes[0].at(x, y, 0);
            all.add(e);
            if (y < 4 || y >= 124) polar.add(e);
            if (y >= 60 && y < 68) equator.add(e);
        }
    EXPECT_LT(all.max, 4e-3);
    EXPECT_LT(all.rms(), 1e-3);
    EXPECT_LT(polar.max, 4e-3);  // no pinching at the poles
    EXPECT_LT(equator.max, 4e-3);
    // The seam column u = 0/1 as good as the rest.
    Err seam;
    for (int y = 0; y < 128; ++y)
        for (int x : {0, 255})
            seam.add(back->planes[0].at(x, y, 0) - ll.planes[0].at(x, y, 0));
    EXPECT_LT(seam.max, 4e-3);
}

TEST(EnvConvert, SolidAngleWeightedMeanIsPreserved) {
    Executor exec(2);
    const EnvImage ll = make_env(EnvProjection::LatLong, 128, smooth);
    auto mean_of = [](const EnvImage& e) {
        double s = 0, w = 0;
        for (size_t k = 0; k < e.planes.size(); ++k) {
            const Image& im = e.planes[k];
            for (int y = 0; y < im.height(); ++y)
                for (int x = 0; x < im.width(); ++x) {
                    const double o =
                        texel_solid_angle(e.projection, im.width(), im.height(), x, y);
                    s += o * im.at(x, y, 0);
                    w += o;
                }
        }
        return s / w;
    };
    const double m0 = mean_of(ll);
    // Analytic mean of smooth(): 0.5 + 0.2/3.
    EXPECT_NEAR(m0, 0.5 + 0.2 / 3, 1e-4);
    auto cube = convert_env(ll, EnvProjection::Cube, 24, {}, exec);
    ASSERT_TRUE(cube.ok());
    EXPECT_NEAR(mean_of(cube.value()), m0, 1e-4);
    auto back = convert_env(cube.value(), EnvProjection::LatLong, 128, {}, exec);
    ASSERT_TRUE(back.ok());
    EXPECT_NEAR(mean_of(back.value()), m0, 2e-4);
}

// A point light's energy (integral of radiance over solid angle) is preserved.
TEST(EnvConvert, PointLightEnergy) {
    Executor exec(2);
    auto energy = [](const EnvImage& e) {
        double s = 0;
        for (size_t k = 0; k < e.planes.size(); ++k) {
            const Image& im = e.planes[k];
            for (int y = 0; y < im.height(); ++y)
                for (int x = 0; x < im.width(); ++x)
                    s += texel_solid_angle(e.projection, im.width(), im.height(), x, y) *
                         im.at(x, y, 0);
        }
        return s;
    };
    // Lights at the equator, at 60 degrees and in the row next to the pole.
    for (int row : {32, 10, 1}) {
        EnvImage ll = make_env(EnvProjection::LatLong, 128, [](Dir3) { return 0.0; });
        ll.planes[0].at(37, row, 0) = 1000.f;
        const double e0 = energy(ll);
        for (int n : {16, 48}) {
            auto cube = convert_env(ll, EnvProjection::Cube, n, {}, exec);
            ASSERT_TRUE(cube.ok());
            // One texel is the hardest case: within 5% (measured worst 4%, at the pole).
            EXPECT_NEAR(energy(cube.value()) / e0, 1.0, 0.05)
                << "row " << row << " face " << n;
        }
    }
    // A light in a cube face corner texel, converted to a lat-long.
    EnvImage cube = make_env(EnvProjection::Cube, 32, [](Dir3) { return 0.0; });
    cube.planes[1].at(0, 0, 0) = 1000.f;
    cube.planes[4].at(20, 9, 0) = 1000.f;
    const double e0 = energy(cube);
    for (int w : {64, 256}) {
        auto ll = convert_env(cube, EnvProjection::LatLong, w, {}, exec);
        ASSERT_TRUE(ll.ok());
        EXPECT_NEAR(energy(ll.value()) / e0, 1.0, 0.05) << w;
    }
    // A small light (a Gaussian of 2 degrees): within 0.5%, anywhere.
    for (const Dir3 c :
         {Dir3{0.3, 0.2, 0.9}, Dir3{0.05, 0.99, 0.1}, Dir3{-0.7, -0.7, 0.1}}) {
        const Dir3 t = normalize(c);
        const Fn blob = [&](Dir3 d) {
            const double a = angle(d, t);
            return 100 * std::exp(-a * a / (2 * 0.035 * 0.035));
        };
        const EnvImage ll = make_env(EnvProjection::LatLong, 256, blob);
        const double e1 = energy(ll);
        for (int n : {16, 40, 90}) {
            auto cube = convert_env(ll, EnvProjection::Cube, n, {}, exec);
            ASSERT_TRUE(cube.ok());
            EXPECT_NEAR(energy(cube.value()) / e1, 1.0, 0.005) << n;
            auto back = convert_env(cube.value(), EnvProjection::LatLong, 200, {}, exec);
            ASSERT_TRUE(back.ok());
            // Magnifying a cube into the finer lat-long interpolates bilinearly, which
            // is not exactly energy-preserving for a light a few texels wide: measured
            // worst 2.2% (16^2 faces), 0.5% (40^2).
            EXPECT_NEAR(energy(back.value()) / e1, 1.0, 0.03) << n;
        }
    }
}

// A bright spot placed in a known direction lands where the conventions say.
TEST(EnvConvert, SpotLandsOnTheRightTexel) {
    Executor exec(2);
    const Dir3 targets[] = {{1, 0.3, -0.2},  {-1, -0.2, 0.4}, {0.1, 1, 0.3},
                            {-0.3, -1, 0.2}, {0.35, -0.1, 1}, {0.2, 0.45, -1}};
    for (const Dir3& t0 : targets) {
        const Dir3 t = normalize(t0);
        const Fn spot = [&](Dir3 d) {
            return std::exp(-angle(d, t) * angle(d, t) / (2 * 0.03 * 0.03));
        };
        const EnvImage ll = make_env(EnvProjection::LatLong, 512, spot);
        auto cube = convert_env(ll, EnvProjection::Cube, 64, {}, exec);
        ASSERT_TRUE(cube.ok());
        int bf = -1, bx = 0, by = 0;
        float best = -1;
        for (int f = 0; f < 6; ++f)
            for (int y = 0; y < 64; ++y)
                for (int x = 0; x < 64; ++x)
                    if (cube->planes[f].at(x, y, 0) > best) {
                        best = cube->planes[f].at(x, y, 0);
                        bf = f;
                        bx = x;
                        by = y;
                    }
        const CubeCoord c = cube_coords(t);
        EXPECT_EQ(bf, c.face);
        EXPECT_NEAR(bx, c.s * 64 - 0.5, 1.0);
        EXPECT_NEAR(by, c.t * 64 - 0.5, 1.0);
        // And with a rotation of 90 degrees the spot moves by 90 degrees of longitude.
        EnvConvertOptions rot;
        rot.orientation.rotate_degrees = 90;
        auto ll2 = convert_env(ll, EnvProjection::LatLong, 512, rot, exec);
        ASSERT_TRUE(ll2.ok());
        int mx = 0, my = 0;
        best = -1;
        for (int y = 0; y < 256; ++y)
            for (int x = 0; x < 512; ++x)
                if (ll2->planes[0].at(x, y, 0) > best) {
                    best = ll2->planes[0].at(x, y, 0);
                    mx = x;
                    my = y;
                }
        const Dir3 expect{t.x * 0 + t.z * 1, t.y, -t.x};  // x' = z, z' = -x at 90 degrees
        EXPECT_LT(angle(latlong_direction((mx + 0.5) / 512, (my + 0.5) / 256), expect),
                  0.02);
    }
}

// Sampling the cube at d and the lat-long at d agree.
TEST(EnvSampler, CubeAndLatLongAgree) {
    Executor exec(2);
    const EnvImage ll = make_env(EnvProjection::LatLong, 512, smooth);
    const EnvImage cube = make_env(EnvProjection::Cube, 128, smooth);
    auto sl = EnvSampler::create(ll, exec);
    auto sc = EnvSampler::create(cube, exec);
    ASSERT_TRUE(sl.ok());
    ASSERT_TRUE(sc.ok());
    std::mt19937 rng(5);
    std::normal_distribution<double> N;
    double worst = 0, worst_cone = 0;
    for (int i = 0; i < 2000; ++i) {
        Dir3 d = normalize({N(rng), N(rng), N(rng)});
        if (i < 6) d = normalize({i == 0 ? 1e-9 : 0.0, i % 2 ? 1.0 : -1.0, 0});  // poles
        float a, b;
        sl->sample_point(d, &a);
        sc->sample_point(d, &b);
        worst = std::max(worst, double(std::fabs(a - b)));
        EXPECT_NEAR(a, smooth(d), 1e-3);
        sl->sample_cone(d, 0.05, &a);
        sc->sample_cone(d, 0.05, &b);
        worst_cone = std::max(worst_cone, double(std::fabs(a - b)));
    }
    EXPECT_LT(worst, 2e-3);
    // Cones over a lat-long pole need more than max_aniso^2 probes and blur a little.
    EXPECT_LT(worst_cone, 8e-3);
}

TEST(EnvCubeMips, SeamAwareLevels) {
    Executor exec(2);
    const EnvImage cube = make_env(EnvProjection::Cube, 32, smooth, 3);
    auto chain = build_cube_mip_chain(cube, exec);
    ASSERT_TRUE(chain.ok());
    ASSERT_EQ(chain->size(), 5u);  // 16, 8, 4, 2, 1
    for (size_t l = 0; l < chain->size(); ++l) {
        const int n = 16 >> l;
        ASSERT_EQ((*chain)[l].planes[0].width(), n);
        // Each level against the function at its texel centres; smooth() varies slowly,
        // so even 4x4 faces stay close, edge texels included.
        if (n >= 4) {
            Err e;
            for (int f = 0; f < 6; ++f)
                for (int y = 0; y < n; ++y)
                    for (int x = 0; x < n; ++x)
                        e.add((*chain)[l].planes[f].at(x, y, 0) -
                              smooth(cube_direction(f, (x + 0.5) / n, (y + 0.5) / n)));
            EXPECT_LT(e.max, 0.03) << n;
        }
    }
    // 1x1 faces hold the solid-angle mean of their face of the sphere; the six
    // weighted by 4pi/6 each give the sphere's mean.
    double m = 0;
    for (int f = 0; f < 6; ++f) m += chain->back().planes[f].at(0, 0, 0) / 6;
    EXPECT_NEAR(m, 0.5 + 0.2 / 3, 1e-3);
}

TEST(EnvReport, AutoSizeAndFill) {
    Executor exec(1);
    const EnvImage ll = make_env(EnvProjection::LatLong, 512, smooth);
    const int n = auto_env_size(ll, EnvProjection::Cube);
    EXPECT_EQ(n, int(std::lround(std::sqrt(512.0 * 256 / 6))));
    const EnvImage cube = make_env(EnvProjection::Cube, 64, smooth);
    EXPECT_EQ(auto_env_size(cube, EnvProjection::LatLong), 222);  // w * w/2 = 6 * 64^2
    const auto rep = env_conversion_report(ll, EnvProjection::Cube, 32, {}, exec);
    EXPECT_EQ(rep.output.texels, size_t(6 * 32 * 32));
    // A 32^2 cube is far coarser than a 512 lat-long: every texel can be filled.
    EXPECT_EQ(rep.output_texels_fillable, rep.output.texels);
    const auto big = env_conversion_report(ll, EnvProjection::Cube, 512, {}, exec);
    EXPECT_LT(big.fillable_fraction, 0.2);
    EXPECT_GT(rep.input.distortion, 50);  // lat-long polar rows vs the equator
}

TEST(EnvConvert, BadArguments) {
    Executor exec(1);
    const EnvImage ll = make_env(EnvProjection::LatLong, 16, smooth);
    EXPECT_FALSE(convert_env(ll, EnvProjection::LatLong, 15, {}, exec).ok());
    EXPECT_FALSE(convert_env(ll, EnvProjection::Cube, 0, {}, exec).ok());
    EnvImage empty;
    EXPECT_FALSE(convert_env(empty, EnvProjection::Cube, 4, {}, exec).ok());
}

// A lat-long image made with Blender's own mapping (intern/cycles
// direction_to_equirectangular: u = -atan2(y, x) / (2 pi) + 0.5, v = atan2(z, hypot(x,
// y)) / pi + 0.5, v = 0 at the bottom row; Blender is Z-up) is texkit's lat-long rotated
// by 90 degrees: `--rotate 90` alone, not `--up z` (docs/envmap.md).
TEST(EnvOrientation, BlenderLatLongNeedsRotateOnly) {
    const int W = 256, H = 128;
    const Fn f = [](Dir3 d) { return 0.5 + 0.3 * d.x + 0.15 * d.y - 0.2 * d.z * d.x; };
    EnvImage blender;
    blender.projection = EnvProjection::LatLong;
    Image img(W, H, 1);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const double u = (x + 0.5) / W, v = 1 - (y + 0.5) / H;
            const double phi = (0.5 - u) * 2 * kPi, elev = (v - 0.5) * kPi;
            const Dir3 b = {std::cos(elev) * std::cos(phi), std::cos(elev) * std::sin(phi),
                            std::sin(elev)};
            img.at(x, y, 0) = float(f({b.x, b.z, -b.y}));  // Blender (x, y, z) -> Y-up
        }
    blender.planes.push_back(std::move(img));
    auto worst_error = [&](EnvOrientation o) {
        EnvConvertOptions opt;
        opt.orientation = o;
        auto cube = convert_env(blender, EnvProjection::Cube, 32, opt, Executor(2));
        EXPECT_TRUE(cube);
        double worst = 0;
        for (int face = 0; face < 6; ++face)
            for (int j = 0; j < 32; ++j)
                for (int i = 0; i < 32; ++i) {
                    const Dir3 d = cube_direction(face, (i + 0.5) / 32, (j + 0.5) / 32);
                    worst =
                        std::max(worst, std::fabs(cube->planes[face].at(i, j, 0) - f(d)));
                }
        return worst;
    };
    EXPECT_LT(worst_error({UpAxis::Y, false, 90}), 5e-3);
    EXPECT_GT(worst_error({UpAxis::Z, false, 90}), 0.1);  // the old doc example
}

TEST(EnvConventions, CubeCoordsOnFaceInvertCubeDirection) {
    // Inside a face, projecting cube_direction(f, s, t) back onto f gives (s, t); beyond
    // the face (seam borders) the plane extension still inverts; directions pointing away
    // from the face's axis are refused.
    for (int f = 0; f < 6; ++f) {
        for (double s : {-0.25, 0.0, 0.3, 0.5, 1.0, 1.2}) {
            for (double t : {-0.1, 0.25, 0.9, 1.1}) {
                double s2 = -1, t2 = -1;
                ASSERT_TRUE(cube_coords_on_face(cube_direction(f, s, t), f, &s2, &t2));
                EXPECT_NEAR(s2, s, 1e-12) << f;
                EXPECT_NEAR(t2, t, 1e-12) << f;
            }
        }
        const Dir3 centre = cube_direction(f, 0.5, 0.5);
        double s, t;
        EXPECT_FALSE(cube_coords_on_face({-centre.x, -centre.y, -centre.z}, f, &s, &t))
            << f;
    }
}

TEST(EnvSampler, TexelSolidAngleMatchesTheLayoutFormulas) {
    Executor exec(1);
    const EnvImage cube = make_env(EnvProjection::Cube, 16, smooth);
    const EnvImage ll = make_env(EnvProjection::LatLong, 64, smooth);
    auto sc = EnvSampler::create(cube, exec);
    auto sl = EnvSampler::create(ll, exec);
    ASSERT_TRUE(sc.ok());
    ASSERT_TRUE(sl.ok());
    // At texel centres the sampler's answer is the layout's exact texel solid angle.
    for (int f = 0; f < 6; ++f)
        for (int j : {0, 5, 15})
            for (int i : {0, 7, 15}) {
                const Dir3 d = cube_direction(f, (i + 0.5) / 16, (j + 0.5) / 16);
                EXPECT_NEAR(sc->texel_solid_angle_at(d), cube_texel_solid_angle(16, i, j),
                            1e-12)
                    << f << " " << i << " " << j;
            }
    for (int j : {0, 7, 16, 31}) {
        const Dir3 d = latlong_direction((13 + 0.5) / 64, (j + 0.5) / 32);
        EXPECT_NEAR(sl->texel_solid_angle_at(d), latlong_texel_solid_angle(64, 32, j),
                    1e-12)
            << j;
    }
}

// The conversion's error against the analytic function at the output texel centres, on
// the map of bench/envmap_truth.cpp (smooth terms and a Gaussian lobe of 6 degrees),
// both directions at 1:1 angular resolution (lat-long 512 <-> faces of 128) and
// downsizing (lat-long 512 -> faces of 64). Pinned at ~1.5x the values measured when
// the direct conversion was written (docs/envmap.md, Performance): a change of filter
// that blurs or shifts texels shows here.
TEST(EnvConvert, AnalyticErrorIsPinned) {
    Executor exec(2);
    const Dir3 c = normalize({0.3, 0.5, 0.8});
    const Fn lobe = [&](Dir3 d) {
        const double a = angle(d, c), s = 6 * kPi / 180;
        return 0.5 + 0.3 * d.x + 0.2 * d.y * d.y - 0.25 * d.z * d.y +
               std::exp(-a * a / (2 * s * s));
    };
    auto error_of = [&](const EnvImage& e) {
        Err err;
        for (size_t k = 0; k < e.planes.size(); ++k) {
            const Image& im = e.planes[k];
            for (int y = 0; y < im.height(); ++y)
                for (int x = 0; x < im.width(); ++x) {
                    bool valid;
                    const Dir3 d = texel_dir(e.projection, im.width(), im.height(), int(k),
                                             x, y, &valid);
                    err.add(im.at(x, y, 0) - lobe(d));
                }
        }
        return err;
    };
    const EnvImage ll = make_env(EnvProjection::LatLong, 512, lobe);
    const EnvImage cube = make_env(EnvProjection::Cube, 128, lobe);
    auto to_cube = convert_env(ll, EnvProjection::Cube, 128, {}, exec);
    auto to_small = convert_env(ll, EnvProjection::Cube, 64, {}, exec);
    auto to_ll = convert_env(cube, EnvProjection::LatLong, 512, {}, exec);
    ASSERT_TRUE(to_cube.ok() && to_small.ok() && to_ll.ok());
    const Err a = error_of(to_cube.value()), b = error_of(to_small.value()),
              l = error_of(to_ll.value());
    std::printf("lat-long 512 -> cube 128: max %.3g rms %.3g\n", a.max, a.rms());
    std::printf("lat-long 512 -> cube 64:  max %.3g rms %.3g\n", b.max, b.rms());
    std::printf("cube 128 -> lat-long 512: max %.3g rms %.3g\n", l.max, l.rms());
    // Measured (direct path; the EnvSampler path on the same maps in brackets):
    // 3.06e-3 / 1.11e-4 (3.12e-3 / 1.15e-4), 6.18e-3 / 2.22e-4 (6.24e-3 / 2.28e-4),
    // 3.01e-3 / 1.00e-4 (3.19e-3 / 1.03e-4). At this size the error is the lobe's
    // curvature under the texel footprint and the input's own sampling.
    EXPECT_LT(a.max, 4.5e-3);
    EXPECT_LT(a.rms(), 1.7e-4);
    EXPECT_LT(b.max, 9e-3);
    EXPECT_LT(b.rms(), 3.3e-4);
    EXPECT_LT(l.max, 4.5e-3);
    EXPECT_LT(l.rms(), 1.5e-4);
}

// The direct lat-long <-> cube conversions give the same bits for any thread count
// (each output texel is computed on its own), with and without a rotation or mirror.
TEST(EnvConvert, DirectPathIsIndependentOfThreadCount) {
    const EnvImage ll = make_env(EnvProjection::LatLong, 96, smooth, 3);
    const EnvImage cube = make_env(EnvProjection::Cube, 24, smooth, 3);
    EnvConvertOptions turned;
    turned.orientation.rotate_degrees = 33;
    turned.orientation.flip = true;
    for (const EnvConvertOptions& o : {EnvConvertOptions{}, turned}) {
        auto a1 = convert_env(ll, EnvProjection::Cube, 20, o, Executor(1));
        auto a2 = convert_env(ll, EnvProjection::Cube, 20, o, Executor(2));
        auto b1 = convert_env(cube, EnvProjection::LatLong, 90, o, Executor(1));
        auto b2 = convert_env(cube, EnvProjection::LatLong, 90, o, Executor(2));
        ASSERT_TRUE(a1.ok() && a2.ok() && b1.ok() && b2.ok());
        for (int f = 0; f < 6; ++f)
            EXPECT_EQ(0, std::memcmp(a1->planes[f].data(), a2->planes[f].data(),
                                     a1->planes[f].size() * sizeof(float)));
        EXPECT_EQ(0, std::memcmp(b1->planes[0].data(), b2->planes[0].data(),
                                 b1->planes[0].size() * sizeof(float)));
    }
}

// The direct path and the EnvSampler path are the same filter: on a smooth map they
// agree closely for every orientation the direct path takes (rotation, mirror):
// measured 2.6e-4 (lat-long -> cube) and 1.3e-3 (cube -> lat-long) at most.
TEST(EnvConvert, DirectPathMatchesSamplerPath) {
    Executor exec(2);
    const EnvImage ll = make_env(EnvProjection::LatLong, 128, smooth);
    const EnvImage cube = make_env(EnvProjection::Cube, 32, smooth);
    auto sll = EnvSampler::create(ll, exec);
    auto scube = EnvSampler::create(cube, exec);
    ASSERT_TRUE(sll.ok() && scube.ok());
    EnvConvertOptions o;
    o.orientation.rotate_degrees = 33;
    o.orientation.flip = true;
    auto worst = [](const EnvImage& a, const EnvImage& b) {
        float w = 0;
        for (size_t k = 0; k < a.planes.size(); ++k)
            for (size_t i = 0; i < a.planes[k].size(); ++i)
                w = std::max(w, std::fabs(a.planes[k].data()[i] - b.planes[k].data()[i]));
        return w;
    };
    auto d1 = convert_env(ll, EnvProjection::Cube, 24, o, exec);
    auto s1 = convert_env(sll.value(), EnvProjection::Cube, 24, o, exec);
    auto d2 = convert_env(cube, EnvProjection::LatLong, 128, o, exec);
    auto s2 = convert_env(scube.value(), EnvProjection::LatLong, 128, o, exec);
    ASSERT_TRUE(d1.ok() && s1.ok() && d2.ok() && s2.ok());
    EXPECT_LT(worst(d1.value(), s1.value()), 2e-3);
    EXPECT_LT(worst(d2.value(), s2.value()), 2e-3);
    std::printf("direct vs sampler: lat-long -> cube %.2g, cube -> lat-long %.2g\n",
                worst(d1.value(), s1.value()), worst(d2.value(), s2.value()));
}
