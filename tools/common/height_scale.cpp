#include "common/height_scale.h"

#include "texkit/normal/normalmap.h"

namespace texkit_cli {

void add_height_scale_options(CLI::App& sub, HeightScaleFlags* flags) {
    sub.add_option("--height-scale", flags->height_scale,
                   "Height in texels per stored unit: h = value * S (default 1)");
    sub.add_option("--height-range", flags->height_range,
                   "World height of a stored value of 1 (with --texel-size: S = H / T)");
    sub.add_option("--texel-size", flags->texel_size,
                   "World size of one texel (same unit as --height-range)");
}

texkit::Result<HeightScale> resolve_height_scale(const HeightScaleFlags& flags,
                                                 const CLI::App& sub) {
    auto bad = [](const char* what) {
        return texkit::Error{texkit::ErrorCode::InvalidArgument, what};
    };
    const bool has_scale = sub.count("--height-scale") > 0;
    const bool has_range = sub.count("--height-range") > 0;
    const bool has_texel = sub.count("--texel-size") > 0;
    if (has_range != has_texel) return bad("--height-range and --texel-size go together");
    if (has_range && has_scale)
        return bad(
            "give either --height-scale or --height-range with --texel-size, not both");
    HeightScale h;
    h.given = has_scale || has_range;
    if (has_range) {
        if (!(flags.height_range > 0) || !(flags.texel_size > 0))
            return bad("--height-range and --texel-size must be > 0");
        h.scale = texkit::height_scale_from_range(flags.height_range, flags.texel_size);
    } else {
        h.scale = flags.height_scale;
    }
    return h;
}

}  // namespace texkit_cli
