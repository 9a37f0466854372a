// Fuzzes texsample's query lines (tools/common/sample_query.h) and what they feed: every
// line that parses is sampled with every method on a small 5x3 texture (odd sizes, all
// structures prepared), so extreme, NaN and infinite positions and derivatives reach
// the samplers. Invariant checked: a finite texture gives finite samples for any query
// (docs/sampling.md: non-finite derivatives have a finite, documented result).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

#include "common/sample_query.h"
#include "texkit/sample/sampler.h"

namespace {

struct Fixture {
    texkit::SamplerTexture tex;
    std::vector<texkit::Sampler> samplers;
    Fixture() {
        texkit::Image img(5, 3, 2);
        for (size_t i = 0; i < img.size(); ++i) img.data()[i] = float((i * 7) % 11) / 10.f;
        tex = texkit::SamplerTexture::from_image(std::move(img));
        texkit::Executor exec(1);
        for (auto m : texkit::all_sample_methods()) {
            if (!tex.prepare(m, {}, exec)) continue;
            texkit::SampleOptions so;
            so.method = m;
            so.supersample = 2;
            if (auto s = texkit::Sampler::create(tex, so))
                samplers.push_back(std::move(*s));
        }
    }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static Fixture fx;
    std::string_view text(reinterpret_cast<const char*>(data), size);
    float out[2];
    int lines = 0;
    while (!text.empty() && lines++ < 64) {
        const size_t nl = text.find('\n');
        const std::string_view line = text.substr(0, nl);
        text = nl == std::string_view::npos ? std::string_view() : text.substr(nl + 1);
        texkit::SampleQuery q;
        if (texkit::parse_query_line(line, &q) != texkit::QueryLine::Query) continue;
        for (const auto& s : fx.samplers) {
            s.sample(q.u, q.v, q.fp, out);
            if (std::isfinite(q.u) && std::isfinite(q.v) &&
                (!std::isfinite(out[0]) || !std::isfinite(out[1])))
                __builtin_trap();  // finite texture, finite position: finite result
        }
    }
    std::vector<double> n;
    (void)texkit::parse_number_list(
        std::string_view(reinterpret_cast<const char*>(data), size), 4, &n);
    return 0;
}
