// The least texture a scene needs (tools/texbench/engine/scene_plan.h): level histogram,
// anisotropy percentiles, and the cheapest method meeting the tolerance, measured by
// rendering.
#include "engine/scene_plan.h"

#include <algorithm>
#include <cmath>

#include "texkit/core/filter.h"
#include "texkit/sample/method_select.h"

namespace texkit {

namespace {

struct Axes {
    double major, minor;
};

// The sampler's axes in level-0 texels with its sanitisation (NaN -> 0, clamp 1e12).
Axes axes_of(const Footprint& fp, int W, int H) {
    auto s = [](double d) { return std::isnan(d) ? 0.0 : std::clamp(d, -1e12, 1e12); };
    const double ax = s(fp.dudx * W), ay = s(fp.dvdx * H), bx = s(fp.dudy * W),
                 by = s(fp.dvdy * H);
    double la = std::hypot(ax, ay), lb = std::hypot(bx, by);
    if (la < lb) std::swap(la, lb);
    return {la, lb};
}

// The continuous level a method reads at its finest for one footprint.
double finest_D(SampleMethod m, const Axes& a, float max_aniso, const MethodSelector& sel) {
    const double ma = std::max(1.f, max_aniso);
    auto lg = [](double x) { return x > 0 ? std::log2(x) : -100.0; };
    switch (m) {
    case SampleMethod::MipNearest: return std::floor(lg(a.major) + 0.5);
    case SampleMethod::Trilinear: return lg(a.major);
    case SampleMethod::Aniso: {
        const double r = a.minor > 0 ? a.major / a.minor : ma;
        const double p = std::max(1.0, std::min(std::ceil(r), std::floor(ma)));
        return lg(a.major / p);
    }
    case SampleMethod::Ewa: return lg(std::max(a.minor, a.major / ma));
    case SampleMethod::Auto: {
        const MethodChoice c = sel.choose(a.major, a.minor);
        switch (c.method) {
        case SampleMethod::Trilinear: return lg(a.major);
        case SampleMethod::Aniso: return lg(a.major / std::max(1, c.probes));
        case SampleMethod::Ewa: return lg(std::max(a.minor, a.major / ma));
        default: return -100;  // bilinear / bicubic at level 0
        }
    }
    default: return -100;  // level-0 structures (and rip-map / SAT at full resolution)
    }
}

int finest_level_of(double min_D) {
    return min_D >= 1 ? int(std::floor(min_D)) : 0;
}

double percentile(std::vector<double>& v, double q) {
    if (v.empty()) return 1;
    const size_t k = std::min(v.size() - 1, size_t(q * double(v.size() - 1) + 0.5));
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
    return v[k];
}

Status cancelled_if(const ScenePlanOptions& o, float f) {
    if (o.progress && !o.progress(f)) return {ErrorCode::Cancelled, "plan cancelled"};
    return {};
}

// The texture with every structure `methods` read (and always the mip chain).
Result<SamplerTexture> plan_texture(Image level0, const Scene& scene,
                                    const std::vector<SampleMethod>& methods,
                                    const Executor& exec) {
    SamplerTexture tex = SamplerTexture::from_image(std::move(level0));
    MipmapOptions mo;
    mo.wrap_s = scene.texture.wrap_s;
    mo.wrap_t = scene.texture.wrap_t;
    for (SampleMethod m : methods)
        if (Status st = tex.prepare(m, mo, exec); !st) return st;
    if (Status st = tex.prepare(SampleMethod::Trilinear, mo, exec); !st) return st;
    return tex;
}

// The footprint statistics: level histogram, D range, anisotropy percentiles.
Status footprint_stats(const std::vector<ScenePixel>& pixels, const ScenePlanOptions& o,
                       const MethodSelector& sel, ScenePlan* plan) {
    const int W = plan->texture_width, H = plan->texture_height;
    std::vector<double> ratios;
    plan->level_histogram.assign(size_t(plan->mip_levels), 0);
    double min_D = 1e300, max_D = -1e300, min_aniso_D = 1e300;
    for (const ScenePixel& p : pixels) {
        if (!p.hit) continue;
        ++plan->hit_pixels;
        const Axes a = axes_of(p.fp, W, H);
        const double D = a.major > 0 ? std::log2(a.major) : -100;
        min_D = std::min(min_D, D);
        max_D = std::max(max_D, D);
        if (D <= 0) ++plan->magnified_pixels;
        const int bin = std::clamp(D < 1 ? 0 : int(std::floor(D)), 0, plan->mip_levels - 1);
        ++plan->level_histogram[size_t(bin)];
        min_aniso_D =
            std::min(min_aniso_D, finest_D(SampleMethod::Ewa, a, o.max_aniso, sel));
        ratios.push_back(a.minor > 0 ? std::min(1e6, a.major / a.minor) : 1e6);
    }
    if (plan->hit_pixels == 0)
        return {ErrorCode::InvalidArgument, "plan: no pixel of the scene hits its object"};
    plan->min_D = min_D;
    plan->max_D = max_D;
    plan->trilinear_finest_level = finest_level_of(min_D);
    plan->aniso_finest_level = finest_level_of(min_aniso_D);
    plan->aniso_p50 = percentile(ratios, 0.5);
    plan->aniso_p90 = percentile(ratios, 0.9);
    plan->aniso_p99 = percentile(ratios, 0.99);
    plan->aniso_p999 = percentile(ratios, 0.999);
    plan->aniso_max = *std::max_element(ratios.begin(), ratios.end());
    plan->recommended_max_aniso = 1;
    while (plan->recommended_max_aniso < plan->aniso_p99 &&
           plan->recommended_max_aniso < 1 << 20)
        plan->recommended_max_aniso *= 2;
    return {};
}

Result<Image> plan_reference(const Scene& scene, const std::vector<ScenePixel>& pixels,
                             const SamplerTexture& tex, const ScenePlanOptions& o,
                             const Executor& exec, std::string* name) {
    if (has_analytic_reference(scene)) {
        *name = "analytic";
        return analytic_reference(scene, pixels, exec);
    }
    *name = "supersampled " + std::to_string(o.reference_spp) + " spp";
    return supersampled_reference(scene, &tex, o.reference_spp, exec);
}

// One method rendered and compared with the reference over the hit pixels; also the
// squared error's share from magnified pixels (D <= 0), in *mag_share.
Result<MethodMeasurement> measure_method(const Scene& scene,
                                         const std::vector<ScenePixel>& pixels,
                                         const SamplerTexture& tex, const Image& ref,
                                         SampleMethod m, const ScenePlanOptions& o,
                                         const MethodSelector& sel, const Executor& exec,
                                         double* mag_share) {
    SampleOptions so;
    so.method = m;
    so.wrap_s = scene.texture.wrap_s;
    so.wrap_t = scene.texture.wrap_t;
    so.max_aniso = o.max_aniso;
    so.tolerance = o.tolerance;
    RenderStats stats;
    auto out = render_scene(scene, pixels, tex, so, exec, &stats);
    if (!out) return out.status();
    const int W = tex.width(), H = tex.height();
    MethodMeasurement mm;
    mm.method = m;
    const ConstImageView im = out->cview(), r = ref.cview();
    const int C = std::min({3, im.channels, r.channels});
    double sq = 0, sq_mag = 0, mx = 0, model_sq = 0, fD = 1e300;
    uint64_t n = 0, model_n = 0, hits = 0;
    bool modelled = true;
    for (int y = 0; y < scene.height; ++y)
        for (int x = 0; x < scene.width; ++x) {
            const ScenePixel& p = pixels[size_t(y) * size_t(scene.width) + size_t(x)];
            if (!p.hit) continue;
            ++hits;
            const Axes a = axes_of(p.fp, W, H);
            double psq = 0;
            for (int c = 0; c < C; ++c) {
                const double d = double(im.at(x, y, c)) - double(r.at(x, y, c));
                psq += d * d;
                mx = std::max(mx, std::fabs(d));
                ++n;
            }
            sq += psq;
            if (!(a.major > 1)) sq_mag += psq;
            fD = std::min(fD, finest_D(m, a, o.max_aniso, sel));
            if (!modelled) continue;
            const double e = m == SampleMethod::Auto
                                 ? sel.choose(a.major, a.minor).error
                                 : model_error(m, a.major, a.minor, 0, o.max_aniso);
            if (e < 0)
                modelled = false;
            else
                model_sq += e * e, ++model_n;
        }
    mm.rms_error = n ? std::sqrt(sq / double(n)) : 0;
    mm.max_error = mx;
    mm.model_rms_error = modelled && model_n ? std::sqrt(model_sq / double(model_n)) : -1;
    mm.texels_per_pixel = double(stats.texels_read) / double(std::max<uint64_t>(1, hits));
    mm.ns_per_pixel = stats.seconds * 1e9 / double(std::max<uint64_t>(1, hits));
    mm.finest_level = finest_level_of(fD);
    mm.meets_tolerance = mm.rms_error <= o.tolerance;
    if (mag_share) *mag_share = sq > 0 ? sq_mag / sq : 0;
    return mm;
}

// Cheapest (texels read, then time) that meets the tolerance; else the most accurate.
const MethodMeasurement* pick(const std::vector<MethodMeasurement>& ms, bool* met) {
    const MethodMeasurement* best = nullptr;
    for (const auto& mm : ms) {
        if (!mm.meets_tolerance) continue;
        if (!best || mm.texels_per_pixel < best->texels_per_pixel ||
            (mm.texels_per_pixel == best->texels_per_pixel &&
             mm.ns_per_pixel < best->ns_per_pixel))
            best = &mm;
    }
    *met = best != nullptr;
    if (!best)
        for (const auto& mm : ms)
            if (!best || mm.rms_error < best->rms_error) best = &mm;
    return best;
}

// The level-0 image of the texture enlarged k times: the checkerboard rasterised at k
// times its resolution (the continuous pattern is unchanged), an image file resampled
// with Lanczos-3 (it holds no more detail, but the magnified reconstruction changes).
Result<Image> larger_texture(const Scene& scene, const Image& level0, int k,
                             const Executor& exec) {
    if (scene.texture.checkerboard) {
        Scene big = scene;
        big.texture.resolution = scene.texture.resolution * k;
        return load_scene_texture(big);
    }
    auto out = Image::create(level0.width() * k, level0.height() * k, level0.channels());
    if (!out) return out.status();
    resample(level0.cview(), out->view(), FilterKind::Lanczos3, scene.texture.wrap_s,
             scene.texture.wrap_t, exec);
    return out;
}

// Magnification misses the tolerance: render the methods at 2x, 4x ... the texture
// (up to options.max_upscale and 8192 texels a side) until one meets it.
Status try_larger_sizes(const Scene& scene, const std::vector<ScenePixel>& pixels,
                        const Image& level0, const Image& ref,
                        const std::vector<SampleMethod>& methods, const ScenePlanOptions& o,
                        const Executor& exec, ScenePlan* plan) {
    std::vector<SampleMethod> mip_methods;  // the larger sizes need only the mip chain
    for (SampleMethod m : methods)
        if (structure_for(m) == TextureStructure::MipChain ||
            structure_for(m) == TextureStructure::Level0)
            mip_methods.push_back(m);
    for (int k = 2; k <= o.max_upscale; k *= 2) {
        if (std::max(level0.width(), level0.height()) * k > 8192) break;
        auto big = larger_texture(scene, level0, k, exec);
        if (!big) return big.status();
        const int W = big->width(), H = big->height();
        auto tex = plan_texture(std::move(big.value()), scene, {}, exec);
        if (!tex) return tex.status();
        const MethodSelector sel(o.tolerance, o.max_aniso);
        SizeTrial trial;
        trial.width = W;
        trial.height = H;
        for (SampleMethod m : mip_methods) {
            auto mm =
                measure_method(scene, pixels, tex.value(), ref, m, o, sel, exec, nullptr);
            if (!mm) return mm.status();
            trial.methods.push_back(mm.value());
        }
        const MethodMeasurement* best = pick(trial.methods, &trial.meets_tolerance);
        trial.best = *best;
        plan->size_trials.push_back(trial);
        if (Status c = cancelled_if(o, 0.95f); !c) return c;
        if (trial.meets_tolerance) break;
    }
    return {};
}

// The error is in minified pixels whose anisotropy passes max_aniso: render aniso and
// auto with 2x and 4x the probe limit (up to 64) at the scene's size.
Status try_higher_aniso(const Scene& scene, const std::vector<ScenePixel>& pixels,
                        const SamplerTexture& tex, const Image& ref,
                        const ScenePlanOptions& o, const Executor& exec, ScenePlan* plan) {
    for (float ma = 2 * o.max_aniso; ma <= 64 && ma <= 4 * o.max_aniso; ma *= 2) {
        ScenePlanOptions oa = o;
        oa.max_aniso = ma;
        const MethodSelector sel(o.tolerance, ma);
        SizeTrial trial;
        trial.width = tex.width();
        trial.height = tex.height();
        trial.max_aniso = ma;
        for (SampleMethod m : {SampleMethod::Aniso, SampleMethod::Auto}) {
            auto mm = measure_method(scene, pixels, tex, ref, m, oa, sel, exec, nullptr);
            if (!mm) return mm.status();
            trial.methods.push_back(mm.value());
        }
        trial.best = *pick(trial.methods, &trial.meets_tolerance);
        plan->size_trials.push_back(trial);
        if (trial.meets_tolerance) break;
    }
    return {};
}

// The recommendation and its one-sentence verdict from the measurements and trials.
void conclude(const ScenePlanOptions& o, double mag_share, ScenePlan* plan) {
    const int W = plan->texture_width, H = plan->texture_height;
    const MethodMeasurement* best = pick(plan->methods, &plan->tolerance_met);
    plan->recommended_method = best->method;
    plan->recommended_width = std::max(1, W >> best->finest_level);
    plan->recommended_height = std::max(1, H >> best->finest_level);
    plan->floor_rms_error = best->rms_error;
    plan->recommended_method_max_aniso = o.max_aniso;
    plan->magnified_error_share = mag_share;
    char buf[512];
    if (plan->tolerance_met) {
        std::snprintf(buf, sizeof buf, "use %s with the texture at %dx%d (rms %.4g <= %g)",
                      std::string(to_string(best->method)).c_str(), plan->recommended_width,
                      plan->recommended_height, best->rms_error, double(o.tolerance));
        plan->verdict = buf;
        return;
    }
    for (const SizeTrial& t : plan->size_trials) {
        plan->floor_rms_error = std::min(plan->floor_rms_error, t.best.rms_error);
        if (!t.meets_tolerance) continue;
        plan->tolerance_met = true;
        plan->recommended_method = t.best.method;
        plan->recommended_width = t.width;
        plan->recommended_height = t.height;
        if (t.max_aniso > 0) {
            plan->recommended_method_max_aniso = t.max_aniso;
            std::snprintf(buf, sizeof buf,
                          "the footprints are more anisotropic than max-aniso %g allows: "
                          "use %s with max-aniso %g and the texture at %dx%d (rms %.4g "
                          "<= %g, verified by rendering)",
                          double(o.max_aniso),
                          std::string(to_string(t.best.method)).c_str(),
                          double(t.max_aniso), t.width, t.height, t.best.rms_error,
                          double(o.tolerance));
            plan->verdict = buf;
            return;
        }
        plan->upsized = true;
        std::snprintf(buf, sizeof buf,
                      "the texture is magnified (%.0f%% of the squared error at %dx%d): "
                      "ship it at %dx%d and use %s (rms %.4g <= %g, verified by "
                      "rendering at that size)",
                      100 * mag_share, W, H, t.width, t.height,
                      std::string(to_string(t.best.method)).c_str(), t.best.rms_error,
                      double(o.tolerance));
        plan->verdict = buf;
        return;
    }
    const char* why =
        mag_share >= 0.5
            ? "most of the error is in magnified pixels, and larger textures up to the "
              "size limit did not bring it under the tolerance"
            : "most of the error is in minified pixels: the sampling filters' own limit "
              "against the reference's pixel filter (a larger texture does not help)";
    std::snprintf(buf, sizeof buf,
                  "no method and size meets %g: the floor is rms %.4g (%s); most "
                  "accurate: %s at %dx%d",
                  double(o.tolerance), plan->floor_rms_error, why,
                  std::string(to_string(best->method)).c_str(), plan->recommended_width,
                  plan->recommended_height);
    plan->verdict = buf;
}

}  // namespace

Result<ScenePlan> plan_scene(const Scene& scene, const ScenePlanOptions& options,
                             const Executor& exec) {
    if (!(options.tolerance >= 0) || !(options.max_aniso >= 1) || options.max_upscale < 1)
        return Error{ErrorCode::InvalidArgument,
                     "plan: tolerance >= 0, max_aniso >= 1, max_upscale >= 1"};
    auto img = load_scene_texture(scene);
    if (!img) return img.status();
    const Image level0 = Image::copy_of(img->cview());
    auto pixels = trace_scene(scene, exec);
    if (!pixels) return pixels.status();
    std::vector<SampleMethod> methods = options.methods;
    if (methods.empty())
        for (SampleMethod m : all_sample_methods())
            if (m != SampleMethod::Supersample) methods.push_back(m);
    auto tex = plan_texture(std::move(img.value()), scene, methods, exec);
    if (!tex) return tex.status();

    ScenePlan plan;
    plan.texture_width = tex->width();
    plan.texture_height = tex->height();
    plan.mip_levels = tex->mip_levels();
    const MethodSelector sel(options.tolerance, options.max_aniso);
    if (Status s = footprint_stats(pixels.value(), options, sel, &plan); !s) return s;
    auto ref =
        plan_reference(scene, pixels.value(), tex.value(), options, exec, &plan.reference);
    if (!ref) return ref.status();
    if (Status c = cancelled_if(options, 0.1f); !c) return c;

    std::vector<double> mag_shares;
    for (SampleMethod m : methods) {
        double share = 0;
        auto mm = measure_method(scene, pixels.value(), tex.value(), ref.value(), m,
                                 options, sel, exec, &share);
        if (!mm) return mm.status();
        plan.methods.push_back(mm.value());
        mag_shares.push_back(share);
        if (Status c = cancelled_if(
                options, 0.1f + 0.8f * float(plan.methods.size()) / float(methods.size()));
            !c)
            return c;
    }
    bool met = false;
    const MethodMeasurement* best = pick(plan.methods, &met);
    const double share = mag_shares[size_t(best - plan.methods.data())];
    if (!met && plan.magnified_pixels > 0 && share >= 0.5)
        if (Status s = try_larger_sizes(scene, pixels.value(), level0, ref.value(), methods,
                                        options, exec, &plan);
            !s)
            return s;
    const bool sized = !plan.size_trials.empty() && plan.size_trials.back().meets_tolerance;
    if (!met && !sized && plan.aniso_p99 > options.max_aniso)
        if (Status s = try_higher_aniso(scene, pixels.value(), tex.value(), ref.value(),
                                        options, exec, &plan);
            !s)
            return s;
    conclude(options, share, &plan);
    return plan;
}

}  // namespace texkit
