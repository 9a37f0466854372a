// Fuzzes texkit's image loading path (texkit::ImageReader / read_image over
// OpenImageIO) with arbitrary file bytes: PNG, JPEG, TIFF, OpenEXR, Radiance HDR,
// PNM, TGA, BMP and whatever else OIIO sniffs. The extension is chosen from the magic
// number (TGA has none: the fallback), since OIIO picks its reader by extension first.
// Limits are small so that header-declared bombs are refused (the path under test)
// and decoding stays fast. Invariant checked: whatever the bytes, a successful open
// reports a sane header and reading rows either succeeds or fails with a Status.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "fuzz_util.h"
#include "texkit/io/io.h"

namespace {

const char* extension_for(const uint8_t* d, size_t n) {
    auto starts = [&](const char* magic, size_t len) {
        return n >= len && std::memcmp(d, magic, len) == 0;
    };
    if (starts("\x89PNG", 4)) return ".png";
    if (starts("\xff\xd8", 2)) return ".jpg";
    if (starts("II*\0", 4) || starts("MM\0*", 4) || starts("II+\0", 4)) return ".tif";
    if (starts("v/1\x01", 4)) return ".exr";
    if (starts("#?", 2)) return ".hdr";
    if (n >= 2 && d[0] == 'P' && d[1] >= '1' && d[1] <= '7') return ".ppm";
    if (starts("BM", 2)) return ".bmp";
    if (starts("GIF8", 4)) return ".gif";
    if (starts("DDS ", 4)) return ".dds";
    return ".tga";
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string path = texkit_fuzz::write_scratch(
        std::string("in") + extension_for(data, size), data, size);
    texkit::ReadLimits limits;
    limits.max_pixels = 1 << 18;  // 512 x 512: bombs are refused, decoding stays fast
    limits.max_bytes = 16 << 20;
    limits.max_channels = 16;
    auto reader = texkit::ImageReader::open(path, limits);
    if (!reader) return 0;
    auto& rd = *reader.value();
    const texkit::ImageInfo info = rd.info();
    if (info.width <= 0 || info.height <= 0 || info.channels <= 0 ||
        uint64_t(info.width) * uint64_t(info.height) > limits.max_pixels)
        __builtin_trap();  // open() let an out-of-limits header through
    std::vector<float> rows(size_t(info.width) * info.channels * 4);
    for (int y = 0; y < info.height; y += 4) {
        const int y1 = std::min(info.height, y + 4);
        texkit::ImageView v(rows.data(), info.width, y1 - y, info.channels);
        if (!rd.read_rows(y, y1, v)) break;
    }
    std::vector<uint8_t> native(size_t(info.width) * info.channels);
    (void)rd.read_rows_native(0, 1, texkit::PixelType::UInt8, native.data());
    if (info.subimages > 1) (void)rd.seek(1, 0);
    if (info.miplevels > 1) (void)rd.seek(0, 1);
    // The whole-image path as the tools use it (a second open: different code path).
    (void)texkit::read_image(path, nullptr, limits);
    return 0;
}
