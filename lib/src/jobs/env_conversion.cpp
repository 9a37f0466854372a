// make_envmap_file, the job behind texconv (texkit/jobs/envmap_io.h): read through the
// one input decision (texkit/jobs/input.h), convert, write with the one set of tags.
#include <algorithm>

#include "texkit/core/color.h"
#include "texkit/jobs/envmap_io.h"
#include "texkit/jobs/input.h"

namespace texkit {

namespace {
// Straight alpha -> premultiplied (and back), colour channels only.
void premultiply(EnvImage& env, int alpha, int color_channels, bool inverse) {
    for (Image& p : env.planes) {
        float* d = p.data();
        const int C = p.channels();
        for (size_t i = 0; i < p.size(); i += size_t(C)) {
            const float a = d[i + alpha];
            for (int c = 0; c < color_channels; ++c) {
                if (c == alpha) continue;
                if (inverse)
                    d[i + c] = a > 0 ? d[i + c] / a : 0.f;
                else
                    d[i + c] *= a;
            }
        }
    }
}
}  // namespace

Result<EnvJobResult> make_envmap_file(const EnvConvertJob& job, const Executor& exec) {
    EnvJobResult res;
    res.layout =
        job.layout
            ? *job.layout
            : (job.to == EnvProjection::Cube
                   ? EnvLayout::Faces
                   : parse_env_layout(to_string(job.to)).value_or(EnvLayout::LatLong));
    if (projection_of(res.layout) != job.to)
        return Error{ErrorCode::InvalidArgument,
                     "the " + std::string(to_string(res.layout)) +
                         " layout does not hold a " + std::string(to_string(job.to)) +
                         " map",
                     "layout"};
    if (job.mipmap && res.layout != EnvLayout::Faces)
        return Error{ErrorCode::InvalidArgument,
                     "a mip-mapped output needs a cube map in the faces layout", "mipmap"};
    // Check the outputs before the expensive work.
    const bool container = !job.dry_run && container_kind_for_path(job.output);
    if (container && job.to != EnvProjection::Cube)
        return Error{ErrorCode::InvalidArgument,
                     job.output + ": KTX2/DDS output holds cube maps only", "to"};
    if (container) {
        if (Status s = check_output_path(job.output, job.input); !s) return s;
    } else if (!job.dry_run) {
        if (res.layout == EnvLayout::Faces) {
            for (int f = 0; f < 6; ++f)
                if (Status s = check_output_path(face_file_path(job.output, f), job.input);
                    !s)
                    return s;
        } else if (Status s = check_output_path(job.output, job.input); !s) {
            return s;
        }
    }
    auto env = read_env(job.input, job.from_layout, &res.input, job.limits);
    if (!env) return env.error();
    const ImageInfo& ii = res.input.info;

    // Colour: decode to linear light; alpha straight -> premultiplied. The output is
    // re-encoded to the input's space, except in formats that hold linear light only
    // (OpenEXR, HDR), which get linear values.
    InputOptions io;
    io.colorspace = job.colorspace;
    io.alpha_channel = ii.alpha_channel < env->channels() ? -2 : -1;
    auto decided = decide_input(ii, io);
    if (!decided) return decided.error();
    const std::string space = decided->colorspace;
    const std::string out_space = !job.dry_run && !container &&
                                          is_linear_format(job.output) &&
                                          !is_data_colorspace(space)
                                      ? "linear"
                                      : space;
    const int C = env->channels();
    const int alpha = decided->alpha_channel;
    const int ncolor = std::min(C, color_channel_count(C, alpha));
    const bool convert_color = !is_data_colorspace(space) && space != "linear";
    const bool encode_color = !is_data_colorspace(out_space) && out_space != "linear";
    ColorConverter to_linear, from_linear;
    if (convert_color) {
        auto a = ColorConverter::create(space, "linear");
        if (!a) return a.error();
        to_linear = std::move(a.value());
        for (Image& p : env->planes) to_linear.apply(p.view(), ncolor, exec);
    }
    if (encode_color) {
        auto b = ColorConverter::create("linear", out_space);
        if (!b) return b.error();
        from_linear = std::move(b.value());
    }
    for (size_t k = 0; k < env->planes.size(); ++k) {
        const std::string& file = res.input.paths[std::min(k, res.input.paths.size() - 1)];
        auto nan = apply_nan_policy(env->planes[k].view(), job.nan, file, exec);
        if (!nan) return nan.error();
        res.nonfinite_repaired += nan.value();
    }
    const bool straight = alpha >= 0 && !ii.alpha_premultiplied;
    if (straight) premultiply(env.value(), alpha, C, false);

    res.size = job.size > 0 ? job.size : auto_env_size(env.value(), job.to);
    if (job.size <= 0 && job.size_pow2) {
        int p = 1;  // the nearest power of two (ties up): 296 -> 256, 384 -> 512
        while (p * 2 <= res.size) p *= 2;
        res.size = res.size - p < 2 * p - res.size ? p : 2 * p;
    }
    if (job.to == EnvProjection::LatLong && res.size % 2) ++res.size;
    if (job.report || job.dry_run)
        res.report =
            env_conversion_report(env.value(), job.to, res.size, job.convert, exec);
    if (job.dry_run) return res;

    auto out = convert_env(env.value(), job.to, res.size, job.convert, exec);
    if (!out) return out.error();
    env = EnvImage{};  // the input is not needed again: free it before the writers run
    if (container) {   // linear, premultiplied faces: encoded by the container writer
        CubeContainerOptions co;
        co.container = job.container;
        co.alpha_channel = alpha;
        co.colorspace = space;
        co.input_type = job.type == PixelType::Auto ? ii.type : job.type;
        co.mipmap = job.mipmap;
        // Without mip levels the faces are handed over (encoded in place, no copy).
        MakeTextureReport cr;
        std::vector<EnvImage> level0;
        if (!job.mipmap) level0.push_back(std::move(out.value()));
        Status s = job.mipmap
                       ? write_cube_container(job.output, out.value(), co, exec, &cr)
                       : write_cube_container(job.output, std::move(level0), co, exec, &cr);
        if (!s) return s;
        res.container_format = cr.container_format;
        res.format_trials = std::move(cr.format_trials);
        res.layout = EnvLayout::Faces;
        res.outputs = {job.output};
        return res;
    }
    if (straight) premultiply(out.value(), alpha, C, true);
    if (encode_color)
        for (Image& p : out->planes) from_linear.apply(p.view(), ncolor, exec);

    EnvWriteOptions wo;
    wo.layout = res.layout;
    wo.mipmap = job.mipmap;
    // --type auto keeps the input's type, as texgen mipmap does: float stays float;
    // 8/16-bit input becomes half in OpenEXR (which holds no 8/16-bit integers).
    wo.write.type = job.type;
    if (job.type == PixelType::Auto && is_linear_format(job.output))
        wo.write.type = ii.is_float ? ii.type : PixelType::Half;
    wo.write.compression = job.compression;
    wo.write.channel_names = ii.channel_names;
    wo.write.alpha_channel = alpha;
    wo.write.alpha_premultiplied = ii.alpha_premultiplied;
    wo.tags.colorspace = out_space;
    auto written = write_env(job.output, out.value(), wo, exec);
    if (!written) return written.error();
    res.outputs = std::move(written.value());
    // What an 8/16-bit output clipped (HDR in, PNG out): the type the file stores.
    if (auto stored = ImageReader::open(res.outputs[0]);
        stored && is_integer_pixel_type(stored.value()->info().type)) {
        size_t clipped = 0;
        for (const Image& p : out->planes) clipped += count_clipped(p.cview(), exec);
        if (clipped)
            res.warnings.push_back(clipped_warning(clipped, stored.value()->info().type));
    }
    return res;
}

}  // namespace texkit
