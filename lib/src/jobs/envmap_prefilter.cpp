// make_prefiltered_envmap_file, the job behind `texconv --prefilter`
// (texkit/jobs/envmap_prefilter.h): read, decode to linear premultiplied light, orient,
// prefilter, write.
#include "texkit/jobs/envmap_prefilter.h"

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/util.h"
#include "texkit/core/color.h"
#include "texkit/jobs/input.h"
#include "texkit/mip/mipmap.h"

namespace texkit {

std::optional<PrefilterKind> parse_prefilter_kind(std::string_view name) {
    if (name == "radiance") return PrefilterKind::Radiance;
    if (name == "irradiance") return PrefilterKind::Irradiance;
    if (name == "sh9") return PrefilterKind::Sh9;
    return std::nullopt;
}

std::string_view to_string(PrefilterKind kind) {
    switch (kind) {
    case PrefilterKind::Radiance: return "radiance";
    case PrefilterKind::Irradiance: return "irradiance";
    default: return "sh9";
    }
}

namespace {

bool is_float_image_path(const std::string& p) {
    return detail::ends_with_ci(p, ".exr") || detail::ends_with_ci(p, ".hdr");
}

// What the output path must be for the kind; checked before any expensive work.
Status check_prefilter_output(const EnvPrefilterJob& job) {
    const bool container = container_kind_for_path(job.output).has_value();
    const std::string& out = job.output;
    if (out.empty())
        return Error{ErrorCode::InvalidArgument, "prefiltering needs an output file",
                     "output"};
    if (job.format && *job.format != ContainerFormat::RGBA16F &&
        *job.format != ContainerFormat::RGBA32F)
        return Error{ErrorCode::InvalidArgument,
                     std::string(to_string(*job.format)) +
                         ": prefiltered lighting is stored as rgba16f or rgba32f",
                     "format"};
    switch (job.kind) {
    case PrefilterKind::Radiance:
        if (!container)
            return {ErrorCode::InvalidArgument,
                    out + ": the radiance mip chain goes to a .ktx2 or .dds file"};
        break;
    case PrefilterKind::Irradiance:
        if (!container && !is_float_image_path(out))
            return {ErrorCode::InvalidArgument,
                    out +
                        ": the irradiance cube is linear HDR: write .ktx2, .dds, .exr "
                        "or .hdr"};
        break;
    case PrefilterKind::Sh9:
        if (!detail::ends_with_ci(out, ".json"))
            return {ErrorCode::InvalidArgument,
                    out + ": SH9 coefficients go to a .json file"};
        break;
    }
    if (job.kind == PrefilterKind::Irradiance && !container &&
        job.layout.value_or(EnvLayout::Faces) == EnvLayout::Faces) {
        for (int f = 0; f < 6; ++f)
            if (Status s = check_output_path(face_file_path(out, f), job.input); !s)
                return s;
        return {};
    }
    if (job.layout && (job.kind != PrefilterKind::Irradiance || container))
        return Error{ErrorCode::InvalidArgument,
                     "a layout applies to irradiance image outputs (.exr/.hdr) only",
                     "layout"};
    if (job.layout && projection_of(*job.layout) != EnvProjection::Cube)
        return Error{ErrorCode::InvalidArgument,
                     std::string(to_string(*job.layout)) + " is not a cube layout",
                     "layout"};
    return check_output_path(out, job.input);
}

// The input as linear light, straight alpha premultiplied, NaN policy applied.
Result<EnvImage> read_linear(const EnvPrefilterJob& job, EnvPrefilterResult* res,
                             int* alpha_out, const Executor& exec) {
    auto env = read_env(job.input, job.from_layout, &res->input, job.limits);
    if (!env) return env.error();
    const ImageInfo& ii = res->input.info;
    // The one input decision (texkit/jobs/input.h), as make_envmap_file takes it.
    InputOptions io;
    io.colorspace = job.colorspace;
    io.alpha_channel = ii.alpha_channel < env->channels() ? -2 : -1;
    auto decided = decide_input(ii, io);
    if (!decided) return decided.error();
    const std::string& space = decided->colorspace;
    const int C = env->channels();
    const int alpha = decided->alpha_channel;
    const int ncolor = std::min(C, color_channel_count(C, alpha));
    if (!is_data_colorspace(space) && space != "linear") {
        auto to_linear = ColorConverter::create(space, "linear");
        if (!to_linear) return to_linear.error();
        for (Image& p : env->planes) to_linear->apply(p.view(), ncolor, exec);
    }
    for (size_t k = 0; k < env->planes.size(); ++k) {
        const std::string& file =
            res->input.paths[std::min(k, res->input.paths.size() - 1)];
        auto nan = apply_nan_policy(env->planes[k].view(), job.nan, file, exec);
        if (!nan) return nan.error();
        res->nonfinite_repaired += nan.value();
    }
    if (alpha >= 0 && !decided->premultiplied)
        for (Image& p : env->planes) {
            float* d = p.data();
            for (size_t i = 0; i < p.size(); i += size_t(C))
                for (int c = 0; c < ncolor; ++c)
                    if (c != alpha) d[i + c] *= d[i + alpha];
        }
    *alpha_out = alpha;
    if (job.orientation.is_identity()) return env;
    EnvConvertOptions co;
    co.orientation = job.orientation;
    return convert_env(env.value(), EnvProjection::Cube,
                       auto_env_size(env.value(), EnvProjection::Cube), co, exec);
}

Status write_sh9_json(const std::string& path, const Sh9& sh) {
    nlohmann::json coeffs = nlohmann::json::array();
    for (const auto& c : sh.coefficients) {
        nlohmann::json rgb = nlohmann::json::array();
        // Grey maps replicate their one channel into r, g, b.
        for (int ch = 0; ch < 3; ++ch) rgb.push_back(c[size_t(sh.channels >= 3 ? ch : 0)]);
        coeffs.push_back(rgb);
    }
    const nlohmann::json j = {
        {"coefficients", coeffs},
        {"order", {"0,0", "1,-1", "1,0", "1,1", "2,-2", "2,-1", "2,0", "2,1", "2,2"}},
        {"basis",
         "orthonormal real SH of the direction (x, y, z), +Y up: 0.282095, 0.488603 y, "
         "0.488603 z, 0.488603 x, 1.092548 xy, 1.092548 yz, 0.315392 (3z^2 - 1), "
         "1.092548 xz, 0.546274 (x^2 - y^2)"},
        {"irradiance_band_factors", kShIrradianceBand}};
    AtomicFile file(path);
    {
        std::ofstream os(file.temp_path(), std::ios::binary);
        os << j.dump(2) << "\n";
        if (!os) return {ErrorCode::OutputError, path + ": write failed"};
    }
    return file.commit();
}

Status write_cube_levels(const EnvPrefilterJob& job, std::vector<EnvImage> levels,
                         int alpha, const Executor& exec, std::vector<std::string>* out) {
    if (container_kind_for_path(job.output)) {
        CubeContainerOptions co;
        co.container.format = job.format.value_or(ContainerFormat::RGBA16F);
        co.container.dds_header = job.dds_header;
        co.alpha_channel = alpha;
        co.colorspace = "linear";
        if (Status s = write_cube_container(job.output, std::move(levels), co, exec); !s)
            return s;
        *out = {job.output};
        return {};
    }
    EnvWriteOptions wo;
    wo.layout = job.layout.value_or(EnvLayout::Faces);
    wo.write.type =
        job.format == ContainerFormat::RGBA32F ? PixelType::Float : PixelType::Half;
    wo.write.alpha_channel = alpha;
    wo.write.alpha_premultiplied = true;
    wo.tags.colorspace = "linear";  // prefiltered radiance / irradiance
    auto written = write_env(job.output, levels[0], wo, exec);
    if (!written) return written.status();
    *out = std::move(written.value());
    return {};
}

}  // namespace

Result<EnvPrefilterResult> make_prefiltered_envmap_file(const EnvPrefilterJob& job,
                                                        const Executor& exec) {
    if (Status s = check_prefilter_output(job); !s) return s.error();
    EnvPrefilterResult res;
    int alpha = -1;
    auto env = read_linear(job, &res, &alpha, exec);
    if (!env) return env.error();
    if (job.kind == PrefilterKind::Sh9) {
        auto sh = project_sh9(env.value(), exec);
        if (!sh) return sh.error();
        res.sh = sh.value();
        if (Status s = write_sh9_json(job.output, res.sh); !s) return s.error();
        res.outputs = {job.output};
        return res;
    }
    std::vector<EnvImage> levels;
    if (job.kind == PrefilterKind::Irradiance) {
        auto irr = prefilter_irradiance(env.value(), job.irradiance, exec);
        if (!irr) return irr.error();
        levels.push_back(std::move(irr.value()));
    } else {
        auto rad = prefilter_radiance(env.value(), job.radiance, exec);
        if (!rad) return rad.error();
        res.roughness = rad->roughness;
        res.samples = rad->samples;
        levels = std::move(rad->levels);
    }
    res.face_size = levels[0].planes[0].width();
    if (Status s = write_cube_levels(job, std::move(levels), alpha, exec, &res.outputs); !s)
        return s.error();
    return res;
}

Status make_brdf_lut_file(const std::string& path, const BrdfLutOptions& options,
                          const Executor& exec) {
    if (!is_float_image_path(path) && !detail::ends_with_ci(path, ".tif") &&
        !detail::ends_with_ci(path, ".tiff"))
        return {ErrorCode::InvalidArgument,
                path + ": the DFG table is stored as float: write .exr, .tif or .hdr"};
    if (Status s = check_output_path(path); !s) return s;
    auto lut = brdf_lut(options, exec);
    if (!lut) return lut.status();
    // The table's values are a scale and a bias of F0, not colour: tagged data (Raw).
    TextureOutputOptions wo;
    wo.tags.colorspace = "data";
    wo.write.type = PixelType::Float;
    wo.write.channel_names = {"R", "G"};
    wo.write.attributes.emplace_back(
        "texkit:brdf_lut", options.height_correlated ? "height-correlated" : "schlick-ggx");
    Image rgb;
    if (detail::ends_with_ci(path, ".hdr")) {  // RGBE holds three channels: B = 0
        rgb = Image(lut->width(), lut->height(), 3);
        for (int y = 0; y < lut->height(); ++y)
            for (int x = 0; x < lut->width(); ++x)
                for (int c = 0; c < 2; ++c) rgb.at(x, y, c) = lut->at(x, y, c);
        wo.write.channel_names.clear();
    }
    auto w = write_texture(path, {rgb.empty() ? lut->cview() : rgb.cview()}, wo);
    return w ? Status{} : w.status();
}

}  // namespace texkit
