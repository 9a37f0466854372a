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
// The output layout (job.layout, or the target projection's own), checked against
// the projection and the mip-map request.
Result<EnvLayout> output_layout(const EnvConvertJob& job) {
    const EnvLayout layout =
        job.layout
            ? *job.layout
            : (job.to == EnvProjection::Cube
                   ? EnvLayout::Faces
                   : parse_env_layout(to_string(job.to)).value_or(EnvLayout::LatLong));
    if (projection_of(layout) != job.to)
        return Error{ErrorCode::InvalidArgument,
                     "the " + std::string(to_string(layout)) + " layout does not hold a " +
                         std::string(to_string(job.to)) + " map",
                     "layout"};
    if (job.mipmap && layout != EnvLayout::Faces)
        return Error{ErrorCode::InvalidArgument,
                     "a mip-mapped output needs a cube map in the faces layout", "mipmap"};
    return layout;
}

// Every output path the job will write (one per face in the faces layout), checked
// before the expensive work.
Status check_env_outputs(const EnvConvertJob& job, EnvLayout layout, bool container) {
    if (container && job.to != EnvProjection::Cube)
        return Error{ErrorCode::InvalidArgument,
                     job.output + ": KTX2/DDS output holds cube maps only", "to"};
    if (job.dry_run) return {};
    if (container || layout != EnvLayout::Faces)
        return check_output_path(job.output, job.input);
    for (int f = 0; f < 6; ++f)
        if (Status s = check_output_path(face_file_path(job.output, f), job.input); !s)
            return s;
    return {};
}

// Colour of the job: the input decoded to linear light, the output re-encoded to the
// input's space, except in formats that hold linear light only (OpenEXR, HDR), which
// get linear values.
struct EnvColour {
    std::string space, out_space;
    int alpha = -1, ncolor = 0;
    bool convert = false, encode = false;
    ColorConverter to_linear, from_linear;
};

Result<EnvColour> env_colour(const EnvConvertJob& job, const ImageInfo& ii, int C,
                             bool container) {
    InputOptions io;
    io.colorspace = job.colorspace;
    io.alpha_channel = ii.alpha_channel < C ? -2 : -1;
    auto decided = decide_input(ii, io);
    if (!decided) return decided.error();
    EnvColour c;
    c.space = decided->colorspace;
    c.out_space = !job.dry_run && !container && is_linear_format(job.output) &&
                          !is_data_colorspace(c.space)
                      ? "linear"
                      : c.space;
    c.alpha = decided->alpha_channel;
    c.ncolor = std::min(C, color_channel_count(C, c.alpha));
    c.convert = !is_data_colorspace(c.space) && c.space != "linear";
    c.encode = !is_data_colorspace(c.out_space) && c.out_space != "linear";
    if (c.convert) {
        auto a = ColorConverter::create(c.space, "linear");
        if (!a) return a.error();
        c.to_linear = std::move(a.value());
    }
    if (c.encode) {
        auto b = ColorConverter::create("linear", c.out_space);
        if (!b) return b.error();
        c.from_linear = std::move(b.value());
    }
    return c;
}

// The output's face size (or lat-long height): the job's, else the automatic one,
// rounded to a power of two when asked; a lat-long width of 2 * size stays even.
int output_size(const EnvConvertJob& job, const EnvImage& env) {
    int size = job.size > 0 ? job.size : auto_env_size(env, job.to);
    if (job.size <= 0 && job.size_pow2) {
        int p = 1;  // the nearest power of two (ties up): 296 -> 256, 384 -> 512
        while (p * 2 <= size) p *= 2;
        size = size - p < 2 * p - size ? p : 2 * p;
    }
    if (job.to == EnvProjection::LatLong && size % 2) ++size;
    return size;
}

// Linear, premultiplied faces into a KTX2/DDS container (encoded by its writer).
Status write_env_container(const EnvConvertJob& job, EnvImage out, const EnvColour& c,
                           const ImageInfo& ii, const Executor& exec, EnvJobResult& res) {
    CubeContainerOptions co;
    co.container = job.container;
    co.alpha_channel = c.alpha;
    co.colorspace = c.space;
    co.input_type = job.type == PixelType::Auto ? ii.type : job.type;
    co.mipmap = job.mipmap;
    // Without mip levels the faces are handed over (encoded in place, no copy).
    MakeTextureReport cr;
    std::vector<EnvImage> level0;
    if (!job.mipmap) level0.push_back(std::move(out));
    Status s = job.mipmap
                   ? write_cube_container(job.output, out, co, exec, &cr)
                   : write_cube_container(job.output, std::move(level0), co, exec, &cr);
    if (!s) return s;
    res.container_format = cr.container_format;
    res.format_trials = std::move(cr.format_trials);
    res.layout = EnvLayout::Faces;
    res.outputs = {job.output};
    return {};
}

// Encoded planes (straight alpha, the output's space) into image files, with a warning
// of what an 8/16-bit output clipped (HDR in, PNG out: the type the file stores).
Status write_env_files(const EnvConvertJob& job, const EnvImage& out, const EnvColour& c,
                       const ImageInfo& ii, const Executor& exec, EnvJobResult& res) {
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
    wo.write.alpha_channel = c.alpha;
    wo.write.alpha_premultiplied = ii.alpha_premultiplied;
    wo.tags.colorspace = c.out_space;
    auto written = write_env(job.output, out, wo, exec);
    if (!written) return written.error();
    res.outputs = std::move(written.value());
    if (auto stored = ImageReader::open(res.outputs[0]);
        stored && is_integer_pixel_type(stored.value()->info().type)) {
        size_t clipped = 0;
        for (const Image& p : out.planes) clipped += count_clipped(p.cview(), exec);
        if (clipped)
            res.warnings.push_back(clipped_warning(clipped, stored.value()->info().type));
    }
    return {};
}

}  // namespace

Result<EnvJobResult> make_envmap_file(const EnvConvertJob& job, const Executor& exec) {
    EnvJobResult res;
    auto layout = output_layout(job);
    if (!layout) return layout.error();
    res.layout = layout.value();
    const bool container = !job.dry_run && container_kind_for_path(job.output);
    if (Status s = check_env_outputs(job, res.layout, container); !s) return s;
    auto env = read_env(job.input, job.from_layout, &res.input, job.limits);
    if (!env) return env.error();
    const ImageInfo& ii = res.input.info;
    const int C = env->channels();
    auto colour = env_colour(job, ii, C, container);
    if (!colour) return colour.error();
    const EnvColour& c = colour.value();
    if (c.convert)
        for (Image& p : env->planes) c.to_linear.apply(p.view(), c.ncolor, exec);
    for (size_t k = 0; k < env->planes.size(); ++k) {
        const std::string& file = res.input.paths[std::min(k, res.input.paths.size() - 1)];
        auto nan = apply_nan_policy(env->planes[k].view(), job.nan, file, exec);
        if (!nan) return nan.error();
        res.nonfinite_repaired += nan.value();
    }
    const bool straight = c.alpha >= 0 && !ii.alpha_premultiplied;
    if (straight) premultiply(env.value(), c.alpha, C, false);

    res.size = output_size(job, env.value());
    if (job.report || job.dry_run)
        res.report =
            env_conversion_report(env.value(), job.to, res.size, job.convert, exec);
    if (job.dry_run) return res;

    auto out = convert_env(env.value(), job.to, res.size, job.convert, exec);
    if (!out) return out.error();
    env = EnvImage{};  // the input is not needed again: free it before the writers run
    if (container) {
        if (Status s = write_env_container(job, std::move(out.value()), c, ii, exec, res);
            !s)
            return s;
        return res;
    }
    if (straight) premultiply(out.value(), c.alpha, C, true);
    if (c.encode)
        for (Image& p : out->planes) c.from_linear.apply(p.view(), c.ncolor, exec);
    if (Status s = write_env_files(job, out.value(), c, ii, exec, res); !s) return s;
    return res;
}

}  // namespace texkit
