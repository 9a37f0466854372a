// texbench plan SCENE: the least texture a scene needs for a tolerance
// (texkit::plan_scene): recommended size, --max-aniso for rip-maps, cheapest method.
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "common/cli.h"
#include "common/scripting.h"
#include "common/subcommand.h"
#include "engine/scene.h"
#include "engine/scene_plan.h"

namespace {

struct PlanArgs {
    std::string scene;
    float tolerance = 0.01f, max_aniso = 16;
    int reference_spp = 256;
    std::string methods;  // comma-separated, empty: all but supersample
    int width = 0, height = 0;
    bool json = false, quiet = false;
    int threads = 0;
};

// --methods a,b,c into the plan's method list.
texkit::Status parse_method_list(const std::string& list,
                                 std::vector<texkit::SampleMethod>* out) {
    for (size_t b = 0; !list.empty() && b <= list.size();) {
        const size_t e = std::min(list.find(',', b), list.size());
        const std::string name = list.substr(b, e - b);
        auto m = texkit::parse_sample_method(name);
        if (!m)
            return {texkit::ErrorCode::InvalidArgument, "unknown method '" + name + "'"};
        out->push_back(*m);
        b = e + 1;
    }
    return {};
}

nlohmann::json plan_to_json(const PlanArgs& a, const texkit::ScenePlan& p) {
    nlohmann::json ms = nlohmann::json::array();
    for (const auto& m : p.methods) {
        nlohmann::json j = {{"method", std::string(texkit::to_string(m.method))},
                            {"rms_error", m.rms_error},
                            {"max_error", m.max_error},
                            {"texels_per_pixel", m.texels_per_pixel},
                            {"ns_per_pixel", m.ns_per_pixel},
                            {"finest_level", m.finest_level},
                            {"meets_tolerance", m.meets_tolerance}};
        j["model_rms_error"] =
            m.model_rms_error < 0 ? nlohmann::json() : nlohmann::json(m.model_rms_error);
        ms.push_back(std::move(j));
    }
    nlohmann::json j = {
        {"status", "ok"},
        {"scene", a.scene},
        {"tolerance", a.tolerance},
        {"texture", {p.texture_width, p.texture_height}},
        {"mip_levels", p.mip_levels},
        {"hit_pixels", p.hit_pixels},
        {"reference", p.reference},
        {"level_histogram", p.level_histogram},
        {"magnified_pixels", p.magnified_pixels},
        {"min_D", p.min_D},
        {"max_D", p.max_D},
        {"trilinear_finest_level", p.trilinear_finest_level},
        {"aniso_finest_level", p.aniso_finest_level},
        {"anisotropy",
         {{"p50", p.aniso_p50},
          {"p90", p.aniso_p90},
          {"p99", p.aniso_p99},
          {"p99.9", p.aniso_p999},
          {"max", p.aniso_max}}},
        {"recommended_max_aniso", p.recommended_max_aniso},
        {"tolerance_met", p.tolerance_met},
        {"recommended_method", std::string(texkit::to_string(p.recommended_method))},
        {"recommended_size", {p.recommended_width, p.recommended_height}},
        {"upsized", p.upsized},
        {"recommended_method_max_aniso", p.recommended_method_max_aniso},
        {"floor_rms_error", p.floor_rms_error},
        {"magnified_error_share", p.magnified_error_share},
        {"verdict", p.verdict},
        {"methods", ms}};
    nlohmann::json trials = nlohmann::json::array();
    for (const auto& t : p.size_trials)
        trials.push_back({{"size", {t.width, t.height}},
                          {"best_method", std::string(texkit::to_string(t.best.method))},
                          {"rms_error", t.best.rms_error},
                          {"texels_per_pixel", t.best.texels_per_pixel},
                          {"meets_tolerance", t.meets_tolerance}});
    j["size_trials"] = trials;
    return j;
}

void print_plan(const PlanArgs& a, const texkit::ScenePlan& p) {
    std::printf("scene %s: %llu hit pixels, texture %dx%d (%d mip levels), reference %s\n",
                a.scene.c_str(), (unsigned long long)p.hit_pixels, p.texture_width,
                p.texture_height, p.mip_levels, p.reference.c_str());
    std::printf(
        "level of detail D = log2(major axis in texels): min %.3f, max %.3f; "
        "%llu pixels magnified\n",
        p.min_D, p.max_D, (unsigned long long)p.magnified_pixels);
    std::printf("pixels per level (trilinear's floor(D), level 0 includes D < 1):");
    for (size_t l = 0; l < p.level_histogram.size(); ++l)
        std::printf(" %zu:%llu", l, (unsigned long long)p.level_histogram[l]);
    std::printf("\nfinest level read: trilinear %d, aniso/ewa (max-aniso %g) %d\n",
                p.trilinear_finest_level, double(a.max_aniso), p.aniso_finest_level);
    std::printf(
        "anisotropy: p50 %.3g, p90 %.3g, p99 %.3g, p99.9 %.3g, max %.3g -> "
        "texgen ripmap --max-aniso %d (covers 99%% of pixels)\n",
        p.aniso_p50, p.aniso_p90, p.aniso_p99, p.aniso_p999, p.aniso_max,
        p.recommended_max_aniso);
    std::printf("%-12s %10s %10s %10s %10s %10s %6s %s\n", "method", "rms", "max", "model",
                "texels/px", "ns/px", "level", "meets");
    for (const auto& m : p.methods) {
        char model[32] = "-";
        if (m.model_rms_error >= 0)
            std::snprintf(model, sizeof model, "%.4g", m.model_rms_error);
        std::printf("%-12s %10.4g %10.4g %10s %10.1f %10.1f %6d %s\n",
                    std::string(texkit::to_string(m.method)).c_str(), m.rms_error,
                    m.max_error, model, m.texels_per_pixel, m.ns_per_pixel, m.finest_level,
                    m.meets_tolerance ? "yes" : "no");
    }
    for (const auto& t : p.size_trials)
        std::printf("texture %dx%d%s%s: best %s, rms %.4g, %.1f texels/px%s\n", t.width,
                    t.height, t.max_aniso > 0 ? ", max-aniso " : "",
                    t.max_aniso > 0 ? std::to_string(int(t.max_aniso)).c_str() : "",
                    std::string(texkit::to_string(t.best.method)).c_str(), t.best.rms_error,
                    t.best.texels_per_pixel,
                    t.meets_tolerance ? " (meets the tolerance)" : "");
    std::printf("%s: %s\n", p.tolerance_met ? "answer" : "no answer meets the tolerance",
                p.verdict.c_str());
}

int run_plan(const PlanArgs& a) {
    const std::string prog = "texbench plan";
    auto scene = texkit::load_scene(a.scene);
    if (!scene) return texkit_cli::report_error(prog, scene.status());
    if (a.width > 0) scene->width = a.width;
    if (a.height > 0) scene->height = a.height;
    texkit::ScenePlanOptions po;
    po.tolerance = a.tolerance;
    po.max_aniso = a.max_aniso;
    po.reference_spp = a.reference_spp;
    if (texkit::Status s = parse_method_list(a.methods, &po.methods); !s)
        return texkit_cli::report_error(prog, s);
    texkit_cli::ProgressBar bar("plan", !a.quiet && !a.json);
    po.progress = bar.callback();
    texkit::Executor exec(a.threads);
    auto r = texkit::plan_scene(scene.value(), po, exec);
    bar.finish();
    if (!r) return texkit_cli::report_error(prog, r.status());
    if (a.json)
        std::cout << plan_to_json(a, r.value()).dump(2) << "\n";
    else
        print_plan(a, r.value());
    return texkit_cli::kExitOk;
}

std::function<int()> setup_plan(CLI::App& sub) {
    auto a = std::make_shared<PlanArgs>();
    sub.add_option("scene", a->scene, "Scene JSON (samples/scenes/*.json)")->required();
    sub.add_option("--tolerance", a->tolerance,
                   "RMS error accepted against the reference (value units; also auto's)")
        ->check(CLI::Range(0.0, 1e6));
    sub.add_option("--max-aniso", a->max_aniso, "Aniso probe limit / EWA eccentricity")
        ->check(CLI::Range(1.0, 1e6));
    sub.add_option("--reference-spp", a->reference_spp,
                   "Sub-rays per pixel of the supersampled reference (scenes without an "
                   "analytic one)")
        ->check(CLI::Range(1, 65536));
    sub.add_option("--methods", a->methods,
                   "Comma-separated methods to compare (default: all but supersample)");
    sub.add_option("--width", a->width, "Override the scene's output width")
        ->check(CLI::Range(1, 16384));
    sub.add_option("--height", a->height, "Override the scene's output height")
        ->check(CLI::Range(1, 16384));
    texkit_cli::add_json_flag(sub, &a->json);  // errors too: one JSON object
    sub.add_flag("-q,--quiet", a->quiet, "No progress bar");
    texkit_cli::add_threads_option(sub, &a->threads);
    return [a] { return run_plan(*a); };
}

const bool registered = texkit_cli::register_subcommand(
    {"plan",
     "The least texture a scene needs: mip level, anisotropy, cheapest method",
     setup_plan,
     30,
     {"texbench plan samples/scenes/plane.json",
      "texbench plan samples/scenes/plane.json --tolerance 0.02 --json"}});

}  // namespace
