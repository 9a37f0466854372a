// make_container_texture and write_cube_container: the colour, alpha and mip-chain
// pipeline in front of the KTX2/DDS writers (texkit/io/containers.h).
#include <chrono>

#include "texkit/core/color.h"
#include "texkit/io/containers.h"
#include "texkit/mip/mipmap.h"

namespace texkit {
namespace {

// The transfer function a container format stores: "srgb" for rgba8-srgb, "linear"
// for the others; data stays data (stored unconverted).
std::string stored_colorspace(ContainerFormat f, const std::string& input_space) {
    if (is_data_colorspace(input_space)) return input_space;
    return container_is_srgb(f) ? "srgb" : "linear";
}

PixelType pixel_type_of(ContainerFormat f) {
    if (f == ContainerFormat::RGBA16F) return PixelType::Half;
    if (f == ContainerFormat::RGBA32F) return PixelType::Float;
    return PixelType::UInt8;
}

// Straight colour from premultiplied colour, in place (alpha 0 -> colour 0).
void unpremultiply(ImageView img, int alpha, int color, const Executor& exec) {
    exec.parallel_for(0, size_t(img.height), Executor::row_grain(size_t(img.width)),
                      [&](size_t y0, size_t y1) {
                          for (size_t y = y0; y < y1; ++y) {
                              float* r = img.row(int(y));
                              for (int x = 0; x < img.width; ++x) {
                                  float* p = r + size_t(x) * size_t(img.channels);
                                  const float a = p[alpha];
                                  for (int c = 0; c < color; ++c)
                                      p[c] = a > 0.f ? p[c] / a : 0.f;
                              }
                          }
                      });
}

}  // namespace

Result<MakeTextureReport> make_container_texture(const std::string& input,
                                                 const std::string& output,
                                                 const MakeTextureOptions& o,
                                                 const ContainerTextureOptions& container,
                                                 const Executor& exec) {
    const auto t_start = std::chrono::steady_clock::now();
    if (!container_kind_for_path(output))
        return Error{ErrorCode::InvalidArgument,
                     output + ": not a .ktx2 or .dds file name"};
    if (Status s = check_output_path(output, input); !s) return s;
    ImageInfo info;
    auto read = read_image(input, &info, o.limits);
    if (!read) return read.error();
    Image level0 = std::move(read.value());
    const int C = level0.channels();

    if (o.alpha_channel >= C)
        return Error{ErrorCode::InvalidArgument,
                     "alpha channel " + std::to_string(o.alpha_channel) + " but " + input +
                         " has " + std::to_string(C) + " channels"};
    const int alpha = o.alpha_channel == -2 ? info.alpha_channel : o.alpha_channel;
    const bool in_premult = alpha >= 0 && info.alpha_premultiplied;
    if (o.mip.normal_map && C < 3)
        return Error{ErrorCode::UnsupportedInput,
                     input + ": --normal-map needs 3 or more channels, the file has " +
                         std::to_string(C)};
    const std::string in_cs = o.mip.normal_map       ? "data"
                              : o.colorspace.empty() ? default_colorspace(info)
                                                     : canonical_colorspace(o.colorspace);
    const PixelType type = o.type == PixelType::Auto ? info.type : o.type;
    const ContainerFormat format = container.format
                                       ? *container.format
                                       : default_container_format(C, type, in_cs == "srgb");
    if (Status s = check_container_channels(C, format); !s)
        return Error{s.code(), output + ": " + input + ": " + s.message()};
    const std::string out_cs = stored_colorspace(format, in_cs);

    MakeTextureReport report;
    report.input_colorspace = in_cs;
    report.output_colorspace = out_cs;
    report.type = pixel_type_of(format);
    report.container_format = std::string(to_string(format));
    report.alpha_channel = alpha;
    report.output_premultiplied = in_premult;
    if (info.subimages > 1)
        report.warnings.push_back(input + " has " + std::to_string(info.subimages) +
                                  " subimages; only the first is used");

    // NaN / Inf policy.
    const NonFiniteStats nf = find_nonfinite(level0.cview(), exec);
    if (nf.count && o.nan == NanPolicy::Refuse)
        return Error{ErrorCode::NonFiniteData,
                     input + ": " + std::to_string(nf.count) +
                         " non-finite values (NaN/Inf), the first at x=" +
                         std::to_string(nf.first_x) + " y=" + std::to_string(nf.first_y) +
                         " channel " + std::to_string(nf.first_channel) +
                         "; use --nan black or --nan neighbors to repair them"};
    if (nf.count) {
        repair_nonfinite(level0.view(), o.nan, exec);
        report.nonfinite_repaired = nf.count;
        report.warnings.push_back("repaired " + std::to_string(nf.count) +
                                  " non-finite values");
    }

    // Decode to what the filters work on: linear light, or unit normals (2v - 1).
    const int color = o.mip.normal_map ? 3 : color_channel_count(C, alpha);
    ColorConverter to_linear, from_linear;
    if (o.mip.normal_map) {
        float* d = level0.data();
        for (size_t i = 0; i < level0.size(); i += size_t(C))
            for (int c = 0; c < 3; ++c) d[i + size_t(c)] = 2.f * d[i + size_t(c)] - 1.f;
    } else if (!is_data_colorspace(in_cs)) {
        auto a = ColorConverter::create(in_cs, "linear");
        if (!a) return a.error();
        auto b = ColorConverter::create("linear", out_cs);
        if (!b) return b.error();
        to_linear = std::move(a.value());
        from_linear = std::move(b.value());
        to_linear.apply(level0.view(), color, exec);
    }

    MipmapOptions mo = o.mip;
    mo.alpha_channel = alpha;
    mo.premultiply = !in_premult;  // straight input: filter colour * alpha
    auto chain = build_mip_chain(level0.cview(), mo, exec);
    if (!chain) return chain.error();

    // Encode every level for the container: sRGB/linear, or 0.5n + 0.5.
    auto encode = [&](ImageView img) {
        if (o.mip.normal_map) {
            for (int y = 0; y < img.height; ++y) {
                float* r = img.row(y);
                for (int x = 0; x < img.width; ++x)
                    for (int c = 0; c < 3; ++c) {
                        float& v = r[size_t(x) * size_t(C) + size_t(c)];
                        v = 0.5f * v + 0.5f;
                    }
            }
        } else if (!is_data_colorspace(in_cs)) {
            from_linear.apply(img, color, exec);
        }
    };
    encode(level0.view());
    for (Image& l : chain.value()) encode(l.view());

    ContainerImage ci;
    ci.format = format;
    ci.alpha_premultiplied = in_premult;
    ci.levels.push_back({level0.cview()});
    for (const Image& l : chain.value()) ci.levels.push_back({l.cview()});
    for (const auto& l : ci.levels) report.levels.push_back({l[0].width, l[0].height});
    if (Status s = write_container(output, ci, container.dds_header); !s) return s;
    report.outputs.push_back(output);
    report.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    return report;
}

Status write_cube_container(const std::string& path, const EnvImage& cube,
                            const CubeContainerOptions& o, const Executor& exec) {
    if (cube.projection != EnvProjection::Cube)
        return {ErrorCode::InvalidArgument,
                path + ": KTX2/DDS output holds cube maps only (use --to cube)"};
    if (Status s = cube.validate(); !s) return s;
    // levels[l].planes[f]: level 0 is a copy of the input (it is encoded in place).
    std::vector<EnvImage> levels(1);
    levels[0].projection = EnvProjection::Cube;
    for (const Image& p : cube.planes)
        levels[0].planes.push_back(Image::copy_of(p.cview()));
    if (o.mipmap) {
        auto chain = build_cube_mip_chain(cube, exec);
        if (!chain) return chain.status();
        for (EnvImage& e : chain.value()) levels.push_back(std::move(e));
    }
    return write_cube_container(path, std::move(levels), o, exec);
}

Status write_cube_container(const std::string& path, std::vector<EnvImage> levels,
                            const CubeContainerOptions& o, const Executor& exec) {
    if (levels.empty() || levels[0].projection != EnvProjection::Cube)
        return {ErrorCode::InvalidArgument,
                path + ": KTX2/DDS output holds cube maps only (use --to cube)"};
    for (const EnvImage& e : levels)
        if (Status s = e.validate(); !s) return s;
    const int C = levels[0].channels();
    const ContainerFormat format =
        o.container.format
            ? *o.container.format
            : default_container_format(C, o.input_type, o.colorspace == "srgb");
    if (Status s = check_container_channels(C, format); !s)
        return {s.code(), path + ": the cube map's " + s.message()};
    const bool data = is_data_colorspace(o.colorspace);
    ColorConverter from_linear;
    if (!data) {
        auto b = ColorConverter::create("linear", stored_colorspace(format, o.colorspace));
        if (!b) return b.status();
        from_linear = std::move(b.value());
    }
    const int color = color_channel_count(C, o.alpha_channel);
    ContainerImage ci;
    ci.format = format;
    ci.cube = true;
    for (EnvImage& e : levels) {
        std::vector<ConstImageView> faces;
        for (Image& p : e.planes) {
            if (o.alpha_channel >= 0) unpremultiply(p.view(), o.alpha_channel, color, exec);
            if (!data) from_linear.apply(p.view(), color, exec);
            faces.push_back(p.cview());
        }
        ci.levels.push_back(std::move(faces));
    }
    return write_container(path, ci, o.container.dds_header);
}

}  // namespace texkit
