// Fuzzes the texkit-specific texture readers: read_sat_exr and read_ripmap_exr (through
// the OpenEXR API, docs/sat-format.md, docs/sampling.md), probe_texture_file and
// load_sampler_texture (which dispatches on the header), with arbitrary .exr bytes.
// A loaded table is queried once over its whole area and once over a box taken from
// the input, so bad attribute values (offsets, scales, level counts) reach the maths.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "fuzz_util.h"
#include "texkit/jobs/texture_files.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string path = texkit_fuzz::write_scratch("in.exr", data, size);
    texkit::ReadLimits limits;
    limits.max_pixels = 1 << 18;  // 512 x 512: bombs are refused, decoding stays fast
    limits.max_bytes = 16 << 20;
    limits.max_channels = 16;
    // A box from the last bytes (any values: the readers must range-check).
    int box[4] = {0, 0, 1, 1};
    for (size_t i = 0; i < 4 && i < size; ++i) box[i] = int(int8_t(data[size - 1 - i]));

    if (auto sat = texkit::read_sat_exr(path, limits)) {
        std::vector<double> v(size_t(sat->channels()));
        (void)sat->box_average(0, 0, sat->width(), sat->height(), v.data());
        (void)sat->box_average(box[0], box[1], box[2], box[3], v.data());
    }
    if (auto rip = texkit::read_ripmap_exr(path, limits)) {
        std::vector<double> v(size_t(rip->channels()));
        (void)rip->box_average(0, 0, rip->width(), rip->height(), v.data());
        (void)rip->box_average(box[0], box[1], box[2], box[3], v.data());
    }
    (void)texkit::probe_texture_file(path);
    texkit::TextureLoadOptions lo;
    lo.limits = limits;
    (void)texkit::load_sampler_texture(path, lo);
    return 0;
}
