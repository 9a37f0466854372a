// Fuzzes scene parsing (texkit::parse_scene, tools/texbench/engine/scene.h,
// docs/methods.md) and what a parsed scene drives in texbench: the exact ray differentials
// (trace_scene), rendering with a pyramid method and EWA, and the analytic reference. A
// scene that parses is shrunk to at most 8x8 output pixels and a 64-texel checkerboard so
// that each input stays fast; image-file textures are not opened (parse_scene only resolves
// the path). Invariants checked: the analytic reference of a hit pixel lies between the two
// checker colours, and rendering a finite texture gives finite pixels, whatever the
// camera (grazing, degenerate, inside the sphere, at a pole).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "engine/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    auto parsed = texkit::parse_scene(text, "/nonexistent-fuzz-base");
    if (!parsed) return 0;
    texkit::Scene scene = parsed.value();
    scene.width = std::min(scene.width, 8);
    scene.height = std::min(scene.height, 8);
    if (!scene.texture.checkerboard) return 0;
    scene.texture.resolution =
        std::max(scene.texture.checks, std::min(scene.texture.resolution, 64));
    if (scene.texture.resolution % scene.texture.checks)
        scene.texture.resolution = scene.texture.checks;
    if (scene.texture.resolution > 256) return 0;  // many checks: too slow to fuzz
    texkit::Executor exec(1);
    auto pixels = texkit::trace_scene(scene, exec);
    if (!pixels) return 0;
    auto img = texkit::load_scene_texture(scene);
    if (!img) return 0;
    bool finite_texture = true;
    for (size_t i = 0; i < img->size(); ++i)
        finite_texture &= std::isfinite(img->data()[i]);
    auto tex = texkit::SamplerTexture::from_image(std::move(img.value()));
    for (auto m : {texkit::SampleMethod::Trilinear, texkit::SampleMethod::Ewa}) {
        if (!tex.prepare(m, {}, exec)) continue;
        texkit::SampleOptions so;
        so.method = m;
        so.wrap_s = scene.texture.wrap_s;
        so.wrap_t = scene.texture.wrap_t;
        auto out = texkit::render_scene(scene, *pixels, tex, so, exec, nullptr);
        if (!out || !finite_texture) continue;
        for (size_t i = 0; i < out->size(); ++i)
            if (!std::isfinite(out->data()[i])) __builtin_trap();
    }
    if (texkit::has_analytic_reference(scene)) {
        auto ref = texkit::analytic_reference(scene, *pixels, exec);
        if (ref) {
            const auto& a = scene.texture.color_a;
            const auto& b = scene.texture.color_b;
            for (int y = 0; y < scene.height; ++y)
                for (int x = 0; x < scene.width; ++x) {
                    if (!(*pixels)[size_t(y) * scene.width + x].hit) continue;
                    for (int c = 0; c < 3; ++c) {
                        const float v = ref->cview().at(x, y, c);
                        const float lo = std::min(a[c], b[c]), hi = std::max(a[c], b[c]);
                        const float eps = 1e-4f * (1 + std::abs(lo) + std::abs(hi));
                        if (!(v >= lo - eps && v <= hi + eps)) __builtin_trap();
                    }
                }
        }
    }
    return 0;
}
