// make_container_file and write_cube_container: the colour, alpha and mip-chain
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
// ci->blocks, keeping the levels already there (the automatic choice's level 0), and
// when asked decodes each back and records its error in the report.
Status encode_blocks(ContainerImage* ci, const ContainerTextureOptions& o, bool normal_map,
                     const Executor& exec, MakeTextureReport* report) {
    const auto bf = container_block_format(ci->format);
    if (!bf) return {};
    for (size_t l = 0; l < ci->levels.size(); ++l) {
        const bool have = l < ci->blocks.size();
        std::vector<std::vector<uint8_t>> faces;
        for (size_t f = 0; f < ci->levels[l].size(); ++f) {
            const ConstImageView& v = ci->levels[l][f];
            std::vector<uint8_t> bytes;
            if (have)
                bytes = ci->blocks[l][f];
            else if (Status s =
                         compress::encode_level(v, *bf, o.effort, normal_map, exec, &bytes);
                     !s)
                return s;
            if (o.measure_error) {
                auto dec = compress::decode_level(bytes.data(), bytes.size(), v.width,
                                                  v.height, *bf, normal_map, exec);
                if (!dec) return dec.status();
                const compress::LevelError e =
                    compress::measure_level_error(v, dec->cview(), *bf, normal_map, exec);
                report->level_errors.push_back(
                    {e.psnr, e.max_error, e.mean_angle_deg, e.max_angle_deg});
            }
            faces.push_back(std::move(bytes));
        }
        if (have)
            ci->blocks[l] = std::move(faces);
        else
            ci->blocks.push_back(std::move(faces));
    }
    return {};
}

// The container format storing block format `bf` with the transfer `srgb` (the BC
// formats carry sRGB in the container; ASTC in the block format itself). BC4 and BC5
// have no sRGB variant: sRGB-encoded grey is stored in them untagged, as r8-srgb is in
// a legacy DDS.
std::optional<ContainerFormat> container_format_for(compress::BlockFormat bf, bool srgb) {
    std::optional<ContainerFormat> any;
    for (int k = 0; k <= int(ContainerFormat::ASTC_12x12_HDR); ++k) {
        const auto f = ContainerFormat(k);
        if (container_block_format(f) != bf) continue;
        if (compress::block_is_astc(bf) || container_is_srgb(f) == srgb) return f;
        any = f;
    }
    return any;
}

// InvalidArgument unless the automatic format's options make sense for this output.
Status check_auto_options(const ContainerTextureOptions& o, bool normal_map,
                          const std::string& output) {
    const compress::ErrorBound& b = o.bound;
    if (b.min_psnr < 0 || b.max_rmse < 0 || b.max_angle_deg < 0)
        return {ErrorCode::InvalidArgument, "the automatic format's bounds must be > 0"};
    if (b.empty())
        return {ErrorCode::InvalidArgument,
                normal_map ? "the automatic format for a normal map needs a bound: a "
                             "maximum mean angle (max_angle_deg), PSNR or RMSE"
                           : "the automatic format needs a bound: a minimum PSNR "
                             "(min_psnr) or a maximum RMSE (max_error)"};
    if (b.max_angle_deg > 0 && !normal_map)
        return {ErrorCode::InvalidArgument,
                "the automatic format's angle bound applies to normal maps only"};
    if (o.auto_family == compress::FormatFamily::ASTC &&
        container_kind_for_path(output) == ContainerKind::DDS)
        return {ErrorCode::InvalidArgument,
                output +
                    ": DDS has no ASTC format (write .ktx2 for the automatic ASTC "
                    "format)"};
    return {};
}

// The automatic format for level 0 (`faces`, stored values in the transfer of
// `fallback`): the cheapest candidate of the family meeting the bound, else
// `fallback`. A chosen block format's level-0 blocks go to *level0_blocks.
Result<ContainerFormat> pick_auto_format(const std::vector<ConstImageView>& faces,
                                         ContainerFormat fallback,
                                         const ContainerTextureOptions& o, bool normal_map,
                                         const Executor& exec,
                                         std::vector<std::vector<uint8_t>>* level0_blocks,
                                         MakeTextureReport* report) {
    const bool srgb = container_is_srgb(fallback);
    const auto cands =
        compress::auto_candidates(*o.auto_family, faces[0].channels, srgb,
                                  container_is_float(fallback) && !normal_map, normal_map);
    auto choice =
        compress::choose_block_format(faces, cands, o.bound, o.effort, normal_map, exec);
    if (!choice) return choice.error();
    for (const compress::FormatTrial& t : choice->trials) {
        const auto cf = container_format_for(t.format, srgb);
        report->format_trials.push_back(
            {cf ? std::string(to_string(*cf)) : std::string(compress::to_string(t.format)),
             compress::bits_per_texel(t.format), t.error.psnr, t.error.rmse,
             t.error.max_error, t.error.mean_angle_deg, t.meets});
    }
    if (!choice->format) return fallback;
    const auto cf = container_format_for(*choice->format, srgb);
    if (!cf) return fallback;
    *level0_blocks = std::move(choice->blocks);
    return *cf;
}

// The fallback (and transfer) of the automatic format: the uncompressed default.
ContainerFormat auto_fallback(int C, PixelType type, bool srgb, bool normal_map) {
    if (normal_map) return ContainerFormat::RGBA8;
    return default_container_format(C, type, srgb);
}

// Level values between the input and the filters: decode() to what the filters work
// on (linear light, or unit normals 2v - 1), encode() back for the container (sRGB or
// linear, or 0.5n + 0.5). Data is neither decoded nor encoded.
class ContainerColour {
public:
    ContainerColour(bool normal_map, int channels, int alpha, std::string in_cs)
        : m_normal(normal_map),
          m_C(channels),
          m_color(normal_map ? 3 : color_channel_count(channels, alpha)),
          m_in_cs(std::move(in_cs)) {}
    Status prepare(const std::string& out_cs) {
        if (m_normal || is_data_colorspace(m_in_cs)) return {};
        auto a = ColorConverter::create(m_in_cs, "linear");
        if (!a) return a.error();
        auto b = ColorConverter::create("linear", out_cs);
        if (!b) return b.error();
        m_to_linear = std::move(a.value());
        m_from_linear = std::move(b.value());
        return {};
    }
    void decode(ImageView img, const Executor& exec) const {
        if (m_normal)
            map_normals(img, 2.f, -1.f);
        else if (!is_data_colorspace(m_in_cs))
            m_to_linear.apply(img, m_color, exec);
    }
    void encode(ImageView img, const Executor& exec) const {
        if (m_normal)
            map_normals(img, 0.5f, 0.5f);
        else if (!is_data_colorspace(m_in_cs))
            m_from_linear.apply(img, m_color, exec);
    }

private:
    void map_normals(ImageView img, float scale, float offset) const {
        for (int y = 0; y < img.height; ++y) {
            float* r = img.row(y);
            for (int x = 0; x < img.width; ++x)
                for (int c = 0; c < 3; ++c) {
                    float& v = r[size_t(x) * size_t(m_C) + size_t(c)];
                    v = scale * v + offset;
                }
        }
    }
    bool m_normal;
    int m_C, m_color;
    std::string m_in_cs;
    ColorConverter m_to_linear, m_from_linear;
};

// The container format before the automatic choice (its fallback), checked against the
// input's channels.
Result<ContainerFormat> initial_container_format(int C, PixelType type,
                                                 const std::string& in_cs,
                                                 const MakeTextureOptions& o,
                                                 const ContainerTextureOptions& container,
                                                 const std::string& input,
                                                 const std::string& output) {
    // Automatic format: every candidate has the transfer of the fallback (uncompressed)
    // format, which stands in until level 0 is encoded and the choice made.
    const ContainerFormat format =
        container.auto_family ? auto_fallback(C, type, in_cs == "srgb", o.mip.normal_map)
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
    return format;
}

// The report's fields known before any pixel is filtered.
MakeTextureReport start_container_report(const InputDecision& in, ContainerFormat format,
                                         const std::string& out_cs, const ImageInfo& info,
                                         const std::string& input) {
    MakeTextureReport report;
    report.input_colorspace = in.colorspace;
    report.output_colorspace = out_cs;
    report.type = pixel_type_of(format);
    report.container_format = std::string(to_string(format));
    report.alpha_channel = in.alpha_channel;
    report.output_premultiplied = in.premultiplied;
    if (info.subimages > 1)
        report.warnings.push_back(input + " has " + std::to_string(info.subimages) +
                                  " subimages; only the first is used");
    return report;
}

// Block-encodes (or packs) the chain and writes the container.
Status write_chain_container(const std::string& output, const Image& level0,
                             const std::vector<Image>& chain, ContainerFormat format,
                             std::vector<std::vector<uint8_t>> level0_blocks,
                             bool premultiplied, const ContainerTextureOptions& container,
                             bool normal_map, const Executor& exec,
                             MakeTextureReport& report) {
    ContainerImage ci;
    ci.format = format;
    ci.alpha_premultiplied = premultiplied;
    ci.levels.push_back({level0.cview()});
    for (const Image& l : chain) ci.levels.push_back({l.cview()});
    for (const auto& l : ci.levels) report.levels.push_back({l[0].width, l[0].height});
    ci.effort = container.effort;
    ci.exec = &exec;
    ci.zstd_level = container.zstd_level;
    if (!level0_blocks.empty()) ci.blocks.push_back(std::move(level0_blocks));
    if (Status s = encode_blocks(&ci, container, normal_map, exec, &report); !s)
        return Error{s.code(), output + ": " + s.message(), s.option()};
    return write_container(output, ci, container.dds_header);
}

}  // namespace

Result<MakeTextureReport> make_container_file(const std::string& input,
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
    const InputDecision& in = decided.value();
    const PixelType type = o.type == PixelType::Auto ? info.type : o.type;
    if (container.auto_family)
        if (Status s = check_auto_options(container, o.mip.normal_map, output); !s)
            return Error{s.code(), s.message()};
    auto initial =
        initial_container_format(C, type, in.colorspace, o, container, input, output);
    if (!initial) return initial.error();
    ContainerFormat format = initial.value();
    const std::string out_cs = stored_colorspace(format, in.colorspace);
    MakeTextureReport report = start_container_report(in, format, out_cs, info, input);

    auto nan = apply_nan_policy(level0.view(), o.nan, input, exec);
    if (!nan) return nan.error();
    report.nonfinite_repaired = nan.value();
    if (nan.value())
        report.warnings.push_back(nonfinite_repaired_warning(nan.value(), o.nan));

    ContainerColour colour(o.mip.normal_map, C, in.alpha_channel, in.colorspace);
    if (Status s = colour.prepare(out_cs); !s) return s;
    colour.decode(level0.view(), exec);
    MipmapOptions mo = o.mip;
    mo.alpha_channel = in.alpha_channel;
    mo.premultiply = !in.premultiplied;  // straight input: filter colour * alpha
    auto chain = build_mip_chain(level0.cview(), mo, exec);
    if (!chain) return chain.error();
    colour.encode(level0.view(), exec);
    for (Image& l : chain.value()) colour.encode(l.view(), exec);

    std::vector<std::vector<uint8_t>> level0_blocks;
    if (container.auto_family) {
        auto chosen = pick_auto_format({level0.cview()}, format, container,
                                       o.mip.normal_map, exec, &level0_blocks, &report);
        if (!chosen)
            return Error{chosen.error().code, output + ": " + chosen.error().message,
                         chosen.error().option};
        format = chosen.value();
        report.container_format = std::string(to_string(format));
        report.type = pixel_type_of(format);
    }
    if (Status s = write_chain_container(output, level0, chain.value(), format,
                                         std::move(level0_blocks), in.premultiplied,
                                         container, o.mip.normal_map, exec, report);
        !s)
        return s;
    report.outputs.push_back(output);
    report.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    return report;
}

Status write_cube_container(const std::string& path, const EnvImage& cube,
                            const CubeContainerOptions& o, const Executor& exec,
                            MakeTextureReport* report) {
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
    return write_cube_container(path, std::move(levels), o, exec, report);
}

Status write_cube_container(const std::string& path, std::vector<EnvImage> levels,
                            const CubeContainerOptions& o, const Executor& exec,
                            MakeTextureReport* report) {
    if (levels.empty() || levels[0].projection != EnvProjection::Cube)
        return {ErrorCode::InvalidArgument,
                path + ": KTX2/DDS output holds cube maps only"};
    for (const EnvImage& e : levels)
        if (Status s = e.validate(); !s) return s;
    const int C = levels[0].channels();
    if (o.container.auto_family)
        if (Status s = check_auto_options(o.container, false, path); !s) return s;
    // Automatic format: the fallback's transfer until level 0 is encoded (as above).
    ContainerFormat format =
        o.container.auto_family
            ? auto_fallback(C, o.input_type, o.colorspace == "srgb", false)
        : o.container.format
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
    MakeTextureReport local;
    MakeTextureReport* r = report ? report : &local;
    if (o.container.auto_family) {
        std::vector<std::vector<uint8_t>> level0_blocks;
        auto chosen = pick_auto_format(ci.levels[0], format, o.container, false, exec,
                                       &level0_blocks, r);
        if (!chosen) return {chosen.error().code, path + ": " + chosen.error().message};
        ci.format = format = chosen.value();
        if (!level0_blocks.empty()) ci.blocks.push_back(std::move(level0_blocks));
    }
    r->container_format = std::string(to_string(format));
    if (Status s = encode_blocks(&ci, o.container, false, exec, r); !s)
        return {s.code(), path + ": " + s.message()};
    return write_container(path, ci, o.container.dds_header);
}

}  // namespace texkit
