// make_container_texture and write_cube_container: the colour, alpha and mip-chain
// pipeline in front of the KTX2/DDS writers (texkit/io/containers.h).
#include <chrono>

#include "texkit/core/color.h"
#include "texkit/io/containers.h"
#include "texkit/jobs/input.h"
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
    if (f == ContainerFormat::RGBA32F) return PixelType::Float;
    if (container_is_float(f)) return PixelType::Half;  // rgba16f, bc6h*, astc-*-hdr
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

// The format hook for block formats: encodes every level of `ci` (one face) into
// ci->blocks and, when asked, decodes each back and records its error in the report.
Status encode_blocks(ContainerImage* ci, const ContainerTextureOptions& o, bool normal_map,
                     const Executor& exec, MakeTextureReport* report) {
    const auto bf = container_block_format(ci->format);
    if (!bf) return {};
    for (const auto& level : ci->levels) {
        std::vector<std::vector<uint8_t>> faces;
        for (const ConstImageView& v : level) {
            std::vector<uint8_t> bytes;
            if (Status s = compress::encode_level(v, *bf, o.effort, exec, &bytes); !s)
                return s;
            if (o.measure_error) {
                auto dec = compress::decode_level(bytes.data(), bytes.size(), v.width,
                                                  v.height, *bf, exec);
                if (!dec) return dec.status();
                const compress::LevelError e =
                    compress::measure_level_error(v, dec->cview(), *bf, normal_map, exec);
                report->level_errors.push_back(
                    {e.psnr, e.max_error, e.mean_angle_deg, e.max_angle_deg});
            }
            faces.push_back(std::move(bytes));
        }
        ci->blocks.push_back(std::move(faces));
    }
    return {};
}

// The --format auto candidates, cheapest first (containers.h).
std::vector<ContainerFormat> auto_candidates(int C, bool srgb, bool normal_map) {
    using F = ContainerFormat;
    const bool bc7 = compress::block_format_available(compress::BlockFormat::BC7);
    std::vector<F> c;
    if (normal_map) return {F::BC5, F::RGBA8};
    if (C == 1) return {F::BC4, srgb ? F::R8_SRGB : F::R8};
    if (C == 2)
        return srgb ? std::vector<F>{F::BC3_SRGB, F::RGBA8_SRGB}
                    : std::vector<F>{F::BC5, F::RG8};
    if (C == 4) c.push_back(srgb ? F::BC1A_SRGB : F::BC1A);
    if (C == 3) c.push_back(srgb ? F::BC1_SRGB : F::BC1);
    if (C == 4) c.push_back(srgb ? F::BC3_SRGB : F::BC3);
    if (bc7) c.push_back(srgb ? F::BC7_SRGB : F::BC7);
    c.push_back(srgb ? F::RGBA8_SRGB : F::RGBA8);
    return c;
}

// The first candidate whose level 0 (stored values) meets the bound; the last (an
// uncompressed format) when none does.
Result<ContainerFormat> choose_auto_format(ConstImageView level0, bool srgb,
                                           const ContainerTextureOptions& o,
                                           bool normal_map, const Executor& exec) {
    const std::vector<ContainerFormat> cands =
        auto_candidates(level0.channels, srgb, normal_map);
    for (size_t k = 0; k + 1 < cands.size(); ++k) {
        const compress::BlockFormat bf = *container_block_format(cands[k]);
        std::vector<uint8_t> bytes;
        if (Status s = compress::encode_level(level0, bf, o.effort, exec, &bytes); !s)
            return s;
        auto dec = compress::decode_level(bytes.data(), bytes.size(), level0.width,
                                          level0.height, bf, exec);
        if (!dec) return dec.error();
        const compress::LevelError e =
            compress::measure_level_error(level0, dec->cview(), bf, normal_map, exec);
        if (normal_map ? e.mean_angle_deg <= o.max_angle_deg : e.psnr >= o.min_psnr)
            return cands[k];
    }
    return cands.back();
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

    InputOptions io;
    io.colorspace = o.colorspace;
    io.alpha_channel = o.alpha_channel;
    io.normal_map = o.mip.normal_map;
    auto decided = decide_input(info, io);
    if (!decided) return decided.error();
    const int alpha = decided->alpha_channel;
    const bool in_premult = decided->premultiplied;
    const std::string in_cs = decided->colorspace;
    const PixelType type = o.type == PixelType::Auto ? info.type : o.type;
    if (container.auto_format &&
        (o.mip.normal_map ? !(container.max_angle_deg > 0) : !(container.min_psnr > 0)))
        return Error{ErrorCode::InvalidArgument,
                     o.mip.normal_map
                         ? "the automatic format for a normal map needs a maximum angle "
                           "(max_angle_deg)"
                         : "the automatic format needs a minimum PSNR (min_psnr)"};
    // --format auto: every candidate has the transfer of the last (uncompressed) one,
    // which stands in until level 0 is encoded and the choice made.
    ContainerFormat format =
        container.auto_format ? auto_candidates(C, in_cs == "srgb", o.mip.normal_map).back()
        : container.format    ? *container.format
                              : default_container_format(C, type, in_cs == "srgb");
    if (Status s = check_container_channels(C, format); !s)
        return Error{s.code(), output + ": " + input + ": " + s.message(), s.option()};
    if (format == ContainerFormat::BC5 && C == 3 && !o.mip.normal_map)
        return Error{ErrorCode::InvalidArgument,
                     output + ": bc5 stores 2 channels; " + input +
                         " has 3 (a normal map's x and y are stored when it is read as a "
                         "normal map)",
                     "normal_map"};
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

    auto nan = apply_nan_policy(level0.view(), o.nan, input, exec);
    if (!nan) return nan.error();
    report.nonfinite_repaired = nan.value();
    if (nan.value())
        report.warnings.push_back(nonfinite_repaired_warning(nan.value(), o.nan));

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
    if (container.auto_format) {
        auto chosen = choose_auto_format(level0.cview(), in_cs == "srgb", container,
                                         o.mip.normal_map, exec);
        if (!chosen)
            return Error{chosen.error().code, output + ": " + chosen.error().message,
                         chosen.error().option};
        format = chosen.value();
        report.container_format = std::string(to_string(format));
        report.type = pixel_type_of(format);
    }

    ContainerImage ci;
    ci.format = format;
    ci.alpha_premultiplied = in_premult;
    ci.levels.push_back({level0.cview()});
    for (const Image& l : chain.value()) ci.levels.push_back({l.cview()});
    for (const auto& l : ci.levels) report.levels.push_back({l[0].width, l[0].height});
    ci.effort = container.effort;
    ci.exec = &exec;
    ci.zstd_level = container.zstd_level;
    if (Status s = encode_blocks(&ci, container, o.mip.normal_map, exec, &report); !s)
        return Error{s.code(), output + ": " + s.message(), s.option()};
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
                path + ": KTX2/DDS output holds cube maps only"};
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
                path + ": KTX2/DDS output holds cube maps only"};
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
    ci.effort = o.container.effort;
    ci.exec = &exec;
    ci.zstd_level = o.container.zstd_level;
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
