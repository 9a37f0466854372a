// envmap_truth: the analytic environment of bench/compare_envmap.sh, and the error of a
// converted map against it at every output texel centre (docs/envmap.md, Performance).
//
//   envmap_truth latlong W OUT.exr OUT.dds W x W/2 lat-long of env_fn: a float RGB
//                                         OpenEXR (texconv) and an rgba32f DDS (cmft;
//                                         u mirrored, cmft's convention)
//   envmap_truth cube N OUT.exr OUT.dds   six N^2 faces of env_fn: a strip-h float
//                                         OpenEXR (for texconv) and an rgba32f DDS
//                                         cube map (for cmft), the same values
//   envmap_truth error FILE [--mirror-u]  max and RMS error of FILE against env_fn:
//                                         channel 2 (B) holds env_fn. FILE: faces
//                                         NAME_{px..nz}.exr, a lat-long .exr, or an
//                                         rgba32f DDS (2D lat-long or cube map)
//   envmap_truth radiance-error SOURCE CUBE.dds R0,R1,... [--mirror-u]
//                                         relative RMS error of each level of a radiance
//                                         cube (rgba32f DDS mip chain) against brute-force
//                                         GGX quadrature of SOURCE at roughness R_l
// --mirror-u reads a lat-long whose u axis runs the other way (cmft's convention,
// ../shared/REFERENCE.md). The DDS reader is written here (OIIO 2.4 reads no float
// DDS) and knows only the uncompressed rgba32f files both tools write (DX10 header
// or FourCC 116).
// Exit codes: 0 ok, 1 bad input, 2 usage.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "texkit/core/exec.h"
#include "texkit/envmap/envmap.h"
#include "texkit/envmap/prefilter_reference.h"
#include "texkit/io/io.h"

using namespace texkit;

namespace {

// Smooth terms plus a Gaussian lobe of 6 degrees (standard deviation) around c: the
// lobe has curvature ~1/sigma^2 = 91, so a filter's blur and an interpolation's error
// both show there.
double env_fn(Dir3 d) {
    static const Dir3 c = normalize({0.3, 0.5, 0.8});
    const double sigma = 6.0 * 3.14159265358979323846 / 180;
    const double cosang = std::clamp(d.x * c.x + d.y * c.y + d.z * c.z, -1.0, 1.0);
    const double a = std::acos(cosang);
    return 0.5 + 0.3 * d.x + 0.2 * d.y * d.y - 0.25 * d.z * d.y +
           std::exp(-a * a / (2 * sigma * sigma));
}

// mirror_u: the lat-long's u runs the other way (cmft's convention), so that cmft sees
// the same environment as texconv.
void fill(ImageView img, int face, bool mirror_u = false) {
    Executor exec(0);
    exec.parallel_for(0, size_t(img.height), 16, [&](size_t y0, size_t y1) {
        for (int y = int(y0); y < int(y1); ++y)
            for (int x = 0; x < img.width; ++x) {
                const double u =
                    mirror_u ? 1 - (x + 0.5) / img.width : (x + 0.5) / img.width;
                const double v = (y + 0.5) / img.height;
                const Dir3 d =
                    face < 0 ? latlong_direction(u, v) : cube_direction(face, u, v);
                const double f = env_fn(d);
                float* p = img.pixel(x, y);
                for (int c = 0; c < img.channels; ++c)
                    p[c] = c == 3 ? 1.f : float(f * (c + 1) / 3);
            }
    });
}

// An uncompressed rgba32f DDS with the DX10 header: faces (1 or 6) of w x h, level 0.
bool write_dds(const std::string& path, const std::vector<Image>& faces) {
    const uint32_t w = uint32_t(faces[0].width()), h = uint32_t(faces[0].height());
    uint32_t hdr[32] = {};
    hdr[0] = 0x20534444;  // "DDS "
    hdr[1] = 124;
    hdr[2] = 0x1 | 0x2 | 0x4 | 0x1000 | 0x8;  // caps height width pixelformat pitch
    hdr[3] = h;
    hdr[4] = w;
    hdr[5] = w * 16;
    hdr[7] = 1;
    hdr[19] = 32;
    hdr[20] = 0x4;         // DDPF_FOURCC
    hdr[21] = 0x30315844;  // "DX10"
    hdr[27] = 0x1000 | (faces.size() == 6 ? 0x8 : 0);
    hdr[28] = faces.size() == 6 ? 0xFE00 : 0;                        // all six cube faces
    uint32_t dx10[5] = {2, 3, faces.size() == 6 ? 0x4u : 0u, 1, 0};  // R32G32B32A32_FLOAT
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(hdr), sizeof hdr);
    out.write(reinterpret_cast<const char*>(dx10), sizeof dx10);
    for (const Image& f : faces)
        out.write(reinterpret_cast<const char*>(f.data()), std::streamsize(f.size() * 4));
    return bool(out);
}

// Every mip level of an rgba32f DDS (FourCC 116, what cmft writes, or DX10 format 2):
// levels[l] holds the faces (1 or 6) of level l. DDS stores each face's whole chain in
// turn.
bool read_dds_levels(const std::string& path, std::vector<EnvImage>* levels) {
    std::ifstream in(path, std::ios::binary);
    uint32_t hdr[32], dx10[5] = {};
    bool ok = in.read(reinterpret_cast<char*>(hdr), sizeof hdr) && hdr[0] == 0x20534444;
    if (ok && hdr[21] == 0x30315844)
        ok = in.read(reinterpret_cast<char*>(dx10), sizeof dx10) && dx10[0] == 2;
    else
        ok = ok && hdr[21] == 116;
    if (!ok) {
        std::fprintf(stderr, "%s: not an rgba32f DDS\n", path.c_str());
        return false;
    }
    const int h = int(hdr[3]), w = int(hdr[4]);
    const bool cube = (dx10[2] & 0x4) != 0 || (hdr[28] & 0x200) != 0;
    const int count = std::max(1, int(hdr[7]));
    levels->clear();
    levels->resize(size_t(count));
    for (auto& e : *levels)
        e.projection = cube ? EnvProjection::Cube : EnvProjection::LatLong;
    for (int f = 0; f < (cube ? 6 : 1); ++f)
        for (int l = 0; l < count; ++l) {
            Image img(std::max(1, w >> l), std::max(1, h >> l), 4);
            in.read(reinterpret_cast<char*>(img.data()), std::streamsize(img.size() * 4));
            (*levels)[size_t(l)].planes.push_back(std::move(img));
        }
    return bool(in);
}

bool read_dds(const std::string& path, EnvImage* env) {
    std::vector<EnvImage> levels;
    if (!read_dds_levels(path, &levels)) return false;
    *env = std::move(levels[0]);
    return true;
}

bool read_any(const std::string& path, EnvImage* env) {
    if (path.size() > 4 && path.substr(path.size() - 4) == ".dds")
        return read_dds(path, env);
    const std::string stem = path.substr(0, path.size() - 4);
    auto ll = read_image(path);
    if (ll) {
        env->projection = EnvProjection::LatLong;
        env->planes.push_back(std::move(ll.value()));
        return true;
    }
    env->projection = EnvProjection::Cube;
    for (int f = 0; f < 6; ++f) {
        auto img = read_image(stem + "_" + std::string(face_suffix(f)) + ".exr");
        if (!img) {
            std::fprintf(stderr, "%s\n", img.error().message.c_str());
            return false;
        }
        env->planes.push_back(std::move(img.value()));
    }
    return true;
}

int error(const std::string& path, bool mirror_u) {
    EnvImage env;
    if (!read_any(path, &env)) return 1;
    double mx = 0, s2 = 0;
    size_t n = 0;
    for (size_t k = 0; k < env.planes.size(); ++k) {
        const Image& im = env.planes[k];
        if (im.channels() < 3) return 1;
        for (int y = 0; y < im.height(); ++y)
            for (int x = 0; x < im.width(); ++x) {
                double u = (x + 0.5) / im.width();
                const double v = (y + 0.5) / im.height();
                if (mirror_u) u = 1 - u;
                const Dir3 d = env.projection == EnvProjection::Cube
                                   ? cube_direction(int(k), u, v)
                                   : latlong_direction(u, v);
                const double e = im.at(x, y, 2) - env_fn(d);
                mx = std::max(mx, std::fabs(e));
                s2 += e * e;
                ++n;
            }
    }
    std::printf("max %.2e rms %.2e\n", mx, std::sqrt(s2 / double(n)));
    return 0;
}

// The relative RMS error (sqrt(sum (got - want)^2 / sum want^2) over RGB) of every level
// of a radiance cube DDS against radiance_reference of SOURCE (a lat-long file; with
// mirror_u its u axis is reversed, as cmft sees a lat-long) at GGX roughness[l], at 200
// texel centres per level (a fixed seed). Levels of roughness 0 are skipped.
int radiance_error(const std::string& source, const std::string& dds,
                   const std::vector<double>& roughness, bool mirror_u) {
    auto src = read_image(source);
    if (!src) {
        std::fprintf(stderr, "%s\n", src.error().message.c_str());
        return 1;
    }
    EnvImage env;
    env.projection = EnvProjection::LatLong;
    Image img = std::move(src.value());
    if (mirror_u)
        for (int y = 0; y < img.height(); ++y)
            for (int x = 0; x < img.width() / 2; ++x)
                for (int c = 0; c < img.channels(); ++c)
                    std::swap(img.at(x, y, c), img.at(img.width() - 1 - x, y, c));
    env.planes.push_back(std::move(img));
    Executor exec(0);
    auto sampler = EnvSampler::create(env, exec);
    std::vector<EnvImage> levels;
    if (!sampler || !read_dds_levels(dds, &levels)) return 1;
    const int C = env.channels();
    const EnvFunction L = [&](Dir3 d, double* out) {
        float v[16];
        sampler->sample_point(d, v);
        for (int c = 0; c < C; ++c) out[c] = v[c];
    };
    std::mt19937 rng(7);
    double total = 0;
    int counted = 0;
    for (size_t l = 0; l < levels.size() && l < roughness.size(); ++l) {
        if (roughness[l] <= 0) continue;
        const int n = levels[l].planes[0].width();
        double se = 0, ss = 0;
        for (int k = 0; k < 200; ++k) {
            const int f = int(rng() % 6), x = int(rng() % unsigned(n)),
                      y = int(rng() % unsigned(n));
            double want[16];
            radiance_reference(L, C, cube_direction(f, (x + 0.5) / n, (y + 0.5) / n),
                               roughness[l] * roughness[l], want);
            for (int c = 0; c < 3; ++c) {
                const double got = levels[l].planes[size_t(f)].at(x, y, c);
                se += (got - want[c]) * (got - want[c]);
                ss += want[c] * want[c];
            }
        }
        const double e = std::sqrt(se / ss);
        std::printf("%sr %.3f: %.2e", counted ? ", " : "", roughness[l], e);
        total += e * e;
        ++counted;
    }
    std::printf("; RMS over levels %.2e\n", counted ? std::sqrt(total / counted) : 0.0);
    return 0;
}

std::vector<double> parse_list(const char* text) {
    std::vector<double> v;
    for (const char* p = text; *p;) {
        char* end = nullptr;
        v.push_back(std::strtod(p, &end));
        if (end == p) break;
        p = *end == ',' ? end + 1 : end;
    }
    return v;
}

}  // namespace

int main(int argc, char** argv) {
    const std::string mode = argc > 1 ? argv[1] : "";
    if (mode == "latlong" && argc == 5) {
        const int w = std::atoi(argv[2]);
        Image img(w, w / 2, 3);
        fill(img.view(), -1);
        WriteOptions o;
        o.type = PixelType::Float;
        o.compression = "none";
        Status s = write_image(argv[3], img.cview(), o);
        if (!s) std::fprintf(stderr, "%s\n", s.message().c_str());
        std::vector<Image> rgba;
        rgba.emplace_back(w, w / 2, 4);
        fill(rgba.back().view(), -1, true);
        return s && write_dds(argv[4], rgba) ? 0 : 1;
    }
    if (mode == "cube" && argc == 5) {
        const int n = std::atoi(argv[2]);
        EnvImage cube;
        cube.projection = EnvProjection::Cube;
        std::vector<Image> rgba;
        for (int f = 0; f < 6; ++f) {
            cube.planes.emplace_back(n, n, 3);
            fill(cube.planes.back().view(), f);
            rgba.emplace_back(n, n, 4);
            fill(rgba.back().view(), f);
        }
        auto strip = pack_cube(cube, EnvLayout::StripH);
        if (!strip) return 1;
        WriteOptions o;
        o.type = PixelType::Float;
        o.compression = "none";
        Status s = write_image(argv[3], strip->cview(), o);
        if (!s) std::fprintf(stderr, "%s\n", s.message().c_str());
        return s && write_dds(argv[4], rgba) ? 0 : 1;
    }
    if (mode == "radiance-error" && (argc == 5 || argc == 6))
        return radiance_error(argv[2], argv[3], parse_list(argv[4]),
                              argc == 6 && std::strcmp(argv[5], "--mirror-u") == 0);
    if (mode == "error" && (argc == 3 || argc == 4))
        return error(argv[2], argc == 4 && std::strcmp(argv[3], "--mirror-u") == 0);
    std::fprintf(stderr,
                 "usage: envmap_truth latlong W OUT.exr OUT.dds | cube N OUT.exr OUT.dds | "
                 "error FILE [--mirror-u] | radiance-error SOURCE CUBE.dds R0,R1,... "
                 "[--mirror-u]\n");
    return 2;
}
