// The jobs of texkit/jobs/texture_files.h: loading any file for sampling, and the file
// to file engines of `texgen ripmap` and `texgen sat`. They read through the one input
// path (texkit/jobs/input.h); the rip-map and SAT writers stay in io/texture_files.cpp.
#include "texkit/jobs/texture_files.h"

#include <chrono>

#include "texkit/core/color.h"
#include "texkit/jobs/input.h"

namespace texkit {

Result<SamplerTexture> load_sampler_texture(const std::string& path,
                                            const TextureLoadOptions& options,
                                            TextureFileKind* kind_out,
                                            ImageInfo* info_out) {
    auto kind = probe_texture_file(path, options.limits);
    if (!kind) return kind.status();
    if (kind_out) *kind_out = *kind;
    if (*kind == TextureFileKind::Sat) {
        auto t = read_sat_exr(path, options.limits);
        if (!t) return t.status();
        if (info_out) {
            info_out->path = path;
            info_out->width = t->width();
            info_out->height = t->height();
            info_out->channels = t->channels();
        }
        return SamplerTexture::from_sat(std::move(t.value()));
    }
    if (*kind == TextureFileKind::Ripmap) {
        auto r = read_ripmap_exr(path, options.limits);
        if (!r) return r.status();
        if (info_out) {
            info_out->path = path;
            info_out->width = r->width();
            info_out->height = r->height();
            info_out->channels = r->channels();
        }
        return SamplerTexture::from_ripmap(std::move(r.value()));
    }
    ImageInfo info;
    auto l0 = read_image(path, &info, options.limits, 0, 0);
    if (!l0) return l0.status();
    if (info_out) *info_out = info;
    const std::string space =
        options.colorspace.empty() ? default_colorspace(info) : options.colorspace;
    auto conv = ColorConverter::create(space, "linear");
    if (!conv) return conv.status();
    const int alpha =
        options.alpha_channel == -2 ? info.alpha_channel : options.alpha_channel;
    const int cc = color_channel_count(info.channels, alpha);
    Executor exec(1);
    std::vector<Image> levels;
    levels.push_back(std::move(l0.value()));
    if (*kind == TextureFileKind::MipMapped) {
        const int n = mip_level_count(info.width, info.height);
        bool ok = info.miplevels == n;
        for (int l = 1; ok && l < n; ++l) {
            auto img = read_image(path, nullptr, options.limits, 0, l);
            const LevelSize s = mip_level_size(info.width, info.height, l);
            if (!img || img->width() != s.width || img->height() != s.height) {
                ok = false;
                break;
            }
            levels.push_back(std::move(img.value()));
        }
        if (!ok) levels.resize(1);  // not the floor rule: rebuild from level 0
    }
    for (size_t l = 0; l < levels.size(); ++l) {
        auto nan = apply_nan_policy(levels[l].view(), options.nan, path, exec, int(l));
        if (!nan) return nan.status();
    }
    if (!conv->is_identity())
        for (Image& l : levels) conv->apply(l.view(), cc, exec);
    if (levels.size() > 1) return SamplerTexture::from_mip_chain(std::move(levels));
    return SamplerTexture::from_image(std::move(levels[0]));
}

namespace {

// Both outputs are linear (or data) and premultiplied (texture_files.h).
template <class Options>
InputOptions input_options(const Options& o, bool normal_map) {
    InputOptions io;
    io.colorspace = o.colorspace;
    io.alpha_channel = o.alpha_channel;
    io.nan = o.nan;
    io.limits = o.limits;
    io.normal_map = normal_map;
    return io;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

Result<MakeRipmapReport> make_ripmap_file(const std::string& input,
                                          const std::string& output,
                                          const MakeRipmapOptions& options,
                                          const Executor& exec) {
    const auto t0 = std::chrono::steady_clock::now();
    if (Status s = check_output_path(output, input); !s) return s;
    if (options.write.type != PixelType::Half && options.write.type != PixelType::Float &&
        options.write.type != PixelType::Auto)
        return Error{ErrorCode::InvalidArgument,
                     "rip-maps are OpenEXR files: the output type must be half or float",
                     "type"};
    const bool normal = options.rip.mip.normal_map;
    auto p = prepare_input(input, input_options(options, normal), exec);
    if (!p) return p.status();
    RipmapOptions ro = options.rip;
    ro.mip.alpha_channel = p->decision.alpha_channel;
    ro.mip.premultiply = false;  // already premultiplied: keep it so in the file
    auto rip = Ripmap::build(p->image.cview(), ro, exec);
    if (!rip) return rip.status();
    p->image = Image();
    if (normal && rip->channels() >= 3) {
        // Re-encode 0.5 n + 0.5 in every kept level (levels are unit vectors now).
        for (int j = 0; j < rip->levels_y(); ++j)
            for (int i = 0; i < rip->levels_x(); ++i) {
                if (!rip->has_level(i, j)) continue;
                const ImageView l = rip->mutable_level(i, j);
                float* d = l.data;
                for (size_t k = 0; k < l.pixel_count(); ++k)
                    for (int c = 0; c < 3; ++c)
                        d[k * size_t(l.channels) + size_t(c)] =
                            d[k * size_t(l.channels) + size_t(c)] * 0.5f + 0.5f;
            }
    }
    RipmapWriteOptions wo = options.write;
    if (wo.type == PixelType::Auto) wo.type = PixelType::Half;
    OutputTags tags;
    tags.colorspace = is_data_colorspace(p->decision.colorspace) ? "data" : "linear";
    tags.filter = std::string(to_string(ro.mip.filter));
    tags.wrapmodes = std::string(to_oiio_name(ro.mip.wrap_s)) + "," +
                     std::string(to_oiio_name(ro.mip.wrap_t));
    tags.normal_map = normal;
    for (auto& a : output_attributes(tags)) wo.attributes.push_back(std::move(a));
    wo.threads = exec.threads();
    if (Status s = write_ripmap_exr(output, rip.value(), wo); !s) return s;
    MakeRipmapReport r;
    r.width = rip->width();
    r.height = rip->height();
    r.channels = rip->channels();
    r.levels_x = rip->levels_x();
    r.levels_y = rip->levels_y();
    for (int j = 0; j < r.levels_y; ++j)
        for (int i = 0; i < r.levels_x; ++i) r.levels_kept += rip->has_level(i, j);
    r.texels = rip->texel_count();
    r.input_colorspace = p->decision.colorspace;
    r.alpha_channel = p->decision.alpha_channel;
    r.nonfinite_repaired = p->nonfinite_repaired;
    r.seconds = seconds_since(t0);
    return r;
}

Result<MakeSatReport> make_sat_file(const std::string& input, const std::string& output,
                                    const MakeSatOptions& options, const Executor& exec) {
    const auto t0 = std::chrono::steady_clock::now();
    if (Status s = check_output_path(output, input); !s) return s;
    auto p = prepare_input(input, input_options(options, false), exec);
    if (!p) return p.status();
    auto sat = SummedAreaTable::build(p->image.cview(), exec);
    if (!sat)
        return Error{sat.error().code, input + ": " + sat.error().message,
                     sat.error().option};
    p->image = Image();
    SatWriteOptions wo = options.write;
    OutputTags tags;
    tags.colorspace = is_data_colorspace(p->decision.colorspace) ? "data" : "linear";
    for (auto& a : output_attributes(tags)) wo.attributes.push_back(std::move(a));
    wo.threads = exec.threads();
    if (Status s = write_sat_exr(output, sat.value(), wo); !s) return s;
    MakeSatReport r;
    r.width = sat->width();
    r.height = sat->height();
    r.channels = sat->channels();
    r.input_colorspace = p->decision.colorspace;
    r.alpha_channel = p->decision.alpha_channel;
    r.nonfinite_repaired = p->nonfinite_repaired;
    r.offsets = sat->offsets();
    r.scales = sat->scales();
    r.seconds = seconds_since(t0);
    return r;
}

}  // namespace texkit
