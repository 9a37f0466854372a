// The least texture a scene needs (tools/texbench/engine/scene_plan.h): level histogram, anisotropy
// percentiles, and the cheapest method meeting the tolerance, measured by rendering.
#include "engine/scene_plan.h"

#include <algorithm>
#include <cmath>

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

}  // namespace

Result<ScenePlan> plan_scene(const Scene& scene, const ScenePlanOptions& options,
                             const Executor& exec) {
    if (!(options.tolerance >= 0) || !(options.max_aniso >= 1))
        return Error{ErrorCode::InvalidArgument, "plan: tolerance >= 0, max_aniso >= 1"};
    auto img = load_scene_texture(scene);
    if (!img) return img.status();
    const int W = img->width(), H = img->height();
    auto pixels = trace_scene(scene, exec);
    if (!pixels) return pixels.status();
    SamplerTexture tex = SamplerTexture::from_image(std::move(img.value()));
    MipmapOptions mo;
    mo.wrap_s = scene.texture.wrap_s;
    mo.wrap_t = scene.texture.wrap_t;

    std::vector<SampleMethod> methods = options.methods;
    if (methods.empty())
        for (SampleMethod m : all_sample_methods())
            if (m != SampleMethod::Supersample) methods.push_back(m);
    for (SampleMethod m : methods) {
        Status st = tex.prepare(m, mo, exec);
        if (!st) return st;
    }
    if (!tex.has(TextureStructure::MipChain)) {
        Status st = tex.prepare(SampleMethod::Trilinear, mo, exec);
        if (!st) return st;
    }

    ScenePlan plan;
    plan.texture_width = W;
    plan.texture_height = H;
    plan.mip_levels = tex.mip_levels();
    const MethodSelector sel(options.tolerance, options.max_aniso);
    std::vector<double> ratios;
    plan.level_histogram.assign(size_t(plan.mip_levels), 0);
    double min_D = 1e300, max_D = -1e300, min_aniso_D = 1e300;
    for (const ScenePixel& p : pixels.value()) {
        if (!p.hit) continue;
        ++plan.hit_pixels;
        const Axes a = axes_of(p.fp, W, H);
        const double D = a.major > 0 ? std::log2(a.major) : -100;
        min_D = std::min(min_D, D);
        max_D = std::max(max_D, D);
        if (D <= 0) ++plan.magnified_pixels;
        const int bin = std::clamp(D < 1 ? 0 : int(std::floor(D)), 0, plan.mip_levels - 1);
        ++plan.level_histogram[size_t(bin)];
        min_aniso_D =
            std::min(min_aniso_D, finest_D(SampleMethod::Ewa, a, options.max_aniso, sel));
        ratios.push_back(a.minor > 0 ? std::min(1e6, a.major / a.minor) : 1e6);
    }
    if (plan.hit_pixels == 0)
        return Error{ErrorCode::InvalidArgument,
                     "plan: no pixel of the scene hits its object"};
    plan.min_D = min_D;
    plan.max_D = max_D;
    plan.trilinear_finest_level = finest_level_of(min_D);
    plan.aniso_finest_level = finest_level_of(min_aniso_D);
    plan.aniso_p50 = percentile(ratios, 0.5);
    plan.aniso_p90 = percentile(ratios, 0.9);
    plan.aniso_p99 = percentile(ratios, 0.99);
    plan.aniso_p999 = percentile(ratios, 0.999);
    plan.aniso_max = *std::max_element(ratios.begin(), ratios.end());
    plan.recommended_max_aniso = 1;
    while (plan.recommended_max_aniso < plan.aniso_p99 &&
           plan.recommended_max_aniso < 1 << 20)
        plan.recommended_max_aniso *= 2;

    // The reference.
    Result<Image> ref = Error{ErrorCode::Internal, "no reference"};
    if (has_analytic_reference(scene)) {
        ref = analytic_reference(scene, pixels.value(), exec);
        plan.reference = "analytic";
    } else {
        ref = supersampled_reference(scene, &tex, options.reference_spp, exec);
        plan.reference = "supersampled " + std::to_string(options.reference_spp) + " spp";
    }
    if (!ref) return ref.status();
    if (options.progress && !options.progress(0.1f))
        return Error{ErrorCode::Cancelled, "plan cancelled"};

    size_t done = 0;
    for (SampleMethod m : methods) {
        SampleOptions so;
        so.method = m;
        so.wrap_s = scene.texture.wrap_s;
        so.wrap_t = scene.texture.wrap_t;
        so.max_aniso = options.max_aniso;
        so.tolerance = options.tolerance;
        RenderStats stats;
        auto out = render_scene(scene, pixels.value(), tex, so, exec, &stats);
        if (!out) return out.status();
        MethodMeasurement mm;
        mm.method = m;
        const ConstImageView o = out->cview(), r = ref->cview();
        const int C = std::min({3, o.channels, r.channels});
        double sq = 0, mx = 0, model_sq = 0;
        uint64_t n = 0, model_n = 0;
        bool modelled = true;
        double fD = 1e300;
        for (int y = 0; y < scene.height; ++y)
            for (int x = 0; x < scene.width; ++x) {
                const ScenePixel& p =
                    pixels.value()[size_t(y) * size_t(scene.width) + size_t(x)];
                if (!p.hit) continue;
                for (int c = 0; c < C; ++c) {
                    const double d = double(o.at(x, y, c)) - double(r.at(x, y, c));
                    sq += d * d;
                    mx = std::max(mx, std::fabs(d));
                    ++n;
                }
                const Axes a = axes_of(p.fp, W, H);
                fD = std::min(fD, finest_D(m, a, options.max_aniso, sel));
                if (modelled) {
                    double e;
                    if (m == SampleMethod::Auto)
                        e = sel.choose(a.major, a.minor).error;
                    else
                        e = model_error(m, a.major, a.minor, 0, options.max_aniso);
                    if (e < 0)
                        modelled = false;
                    else
                        model_sq += e * e, ++model_n;
                }
            }
        mm.rms_error = n ? std::sqrt(sq / double(n)) : 0;
        mm.max_error = mx;
        mm.model_rms_error =
            modelled && model_n ? std::sqrt(model_sq / double(model_n)) : -1;
        mm.texels_per_pixel = double(stats.texels_read) / double(plan.hit_pixels);
        mm.ns_per_pixel = stats.seconds * 1e9 / double(plan.hit_pixels);
        mm.finest_level = finest_level_of(fD);
        mm.meets_tolerance = mm.rms_error <= options.tolerance;
        plan.methods.push_back(mm);
        ++done;
        if (options.progress &&
            !options.progress(0.1f + 0.9f * float(done) / float(methods.size())))
            return Error{ErrorCode::Cancelled, "plan cancelled"};
    }

    // Cheapest (texels read, then time) that meets the tolerance; else the most accurate.
    const MethodMeasurement* best = nullptr;
    for (const auto& mm : plan.methods) {
        if (!mm.meets_tolerance) continue;
        if (!best || mm.texels_per_pixel < best->texels_per_pixel ||
            (mm.texels_per_pixel == best->texels_per_pixel &&
             mm.ns_per_pixel < best->ns_per_pixel))
            best = &mm;
    }
    plan.tolerance_met = best != nullptr;
    if (!best)
        for (const auto& mm : plan.methods)
            if (!best || mm.rms_error < best->rms_error) best = &mm;
    if (best) {
        plan.recommended_method = best->method;
        plan.recommended_width = std::max(1, W >> best->finest_level);
        plan.recommended_height = std::max(1, H >> best->finest_level);
    }
    return plan;
}

}  // namespace texkit
