// make_noise_file (texkit/jobs/noise_file.h).
#include "texkit/jobs/noise_file.h"

#include <chrono>
#include <sstream>

#include "core/util.h"
#include "texkit/io/texture_output.h"

namespace texkit {
namespace {

bool holds_subimages(const std::string& path) {
    return detail::ends_with_ci(path, ".exr") || detail::ends_with_ci(path, ".tif") ||
           detail::ends_with_ci(path, ".tiff");
}

// The field's parameters, one line: the "texkit:noise" value.
std::string describe_field(const NoiseFileOptions& o, const NoisePlan& plan) {
    std::ostringstream d;
    d << "type=" << to_string(o.noise.type) << " frequency=" << o.noise.frequency
      << " octaves=" << plan.octaves.size() << " lacunarity=" << o.noise.lacunarity
      << " gain=" << o.noise.gain << " seed=" << o.noise.seed
      << " tileable=" << (o.noise.tileable ? 1 : 0)
      << (o.output.raw ? " raw" : " remapped");
    return d.str();
}

// Depth slices are subimages, not levels, with the tags write_texture would set.
Status write_volume(const std::string& output, const std::vector<Image>& slices,
                    WriteOptions w, int depth) {
    w.int_attributes.push_back({"texkit:volume_depth", depth});
    OutputTags tags;
    tags.colorspace = "data";
    const auto attrs = output_attributes(tags);
    w.attributes.insert(w.attributes.begin(), attrs.begin(), attrs.end());
    std::vector<ConstImageView> views;
    for (const auto& img : slices) views.push_back(img.cview());
    return write_subimages(output, views, w);
}

}  // namespace

Result<NoiseFileReport> make_noise_file(const std::string& output,
                                        const NoiseFileOptions& o, const Executor& exec) {
    auto plan = plan_noise(o.noise);
    if (!plan) return plan.error();
    if (o.noise.depth > 1 && !holds_subimages(output)) {
        Error e{
            ErrorCode::InvalidArgument,
            "a volume needs an .exr or .tif output (one subimage per slice): " + output};
        e.option = "depth";
        return e;
    }
    if (Status s = check_output_path(output); !s) return s;

    NoiseFileReport report;
    report.plan = plan.value();
    const auto t0 = std::chrono::steady_clock::now();
    auto images = render_noise(report.plan, o.z_texel, o.output, exec);
    if (!images) return images.error();
    report.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    WriteOptions w;
    w.type = o.type;
    w.compression = o.compression;
    if (images.value()[0].channels() == 1) w.channel_names = {"Y"};
    const std::string field = describe_field(o, report.plan);
    w.attributes.push_back({"texkit:noise", field});
    w.attributes.push_back({"ImageDescription", "texgen noise " + field});
    report.type = o.type;
    if (o.noise.depth > 1) {
        if (Status s = write_volume(output, images.value(), w, o.noise.depth); !s) return s;
        return report;
    }
    TextureOutputOptions to;
    to.tags.colorspace = "data";
    to.write = w;
    auto written = write_texture(output, {images.value()[0].cview()}, to);
    if (!written) return written.status();
    report.type = written->type;
    return report;
}

}  // namespace texkit
