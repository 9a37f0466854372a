// The native readers' entry point (image_io_detail.h): formats texkit decodes through
// their own libraries, without loading the OpenImageIO module.
#include <Imath/half.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "io/exr_reader.h"
#include "io/hdr_reader.h"
#include "io/image_io_detail.h"
#include "io/jpeg_reader.h"
#include "io/png_reader.h"

namespace texkit::detail {

Status rows_error(const std::string& path, int y0, int y1, const std::string& what) {
    return {ErrorCode::InputUnreadable, path + ": cannot read rows " + std::to_string(y0) +
                                            "-" + std::to_string(y1 - 1) +
                                            " (truncated or corrupt file?)" +
                                            (what.empty() ? "" : ": " + what)};
}

Status no_subimage_error(const std::string& path, int subimage, int miplevel) {
    return {ErrorCode::InvalidArgument, path + ": has no subimage " +
                                            std::to_string(subimage) + " mip level " +
                                            std::to_string(miplevel)};
}

Status seek_single_image(const std::string& path, int subimage, int miplevel) {
    if (subimage == 0 && miplevel == 0) return {};
    return no_subimage_error(path, subimage, miplevel);
}

size_t pixel_type_size(PixelType type) {
    switch (type) {
    case PixelType::UInt8: return 1;
    case PixelType::UInt16:
    case PixelType::Half: return 2;
    case PixelType::Float: return 4;
    case PixelType::Auto: return 0;
    }
    return 0;
}

void store_floats_as(PixelType type, const float* v, size_t n, void* out) {
    auto* o = static_cast<unsigned char*>(out);
    for (size_t i = 0; i < n; ++i) {
        const float x = v[i];
        if (type == PixelType::Float) {
            std::memcpy(o + 4 * i, &x, 4);
        } else if (type == PixelType::Half) {
            const uint16_t h = half(x).bits();
            std::memcpy(o + 2 * i, &h, 2);
        } else if (type == PixelType::UInt16) {
            const auto u = uint16_t(std::lround(std::clamp(x, 0.0f, 1.0f) * 65535.0f));
            std::memcpy(o + 2 * i, &u, 2);
        } else if (type == PixelType::UInt8) {
            o[i] = uint8_t(std::lround(std::clamp(x, 0.0f, 1.0f) * 255.0f));
        }
    }
}

Result<std::unique_ptr<ImageReader>> open_native_reader(const std::string& path,
                                                        const std::string& format,
                                                        const ReadLimits& limits,
                                                        const Executor* exec) {
    if (format == "png") return open_native_png(path, limits);
    if (format == "jpeg") return open_native_jpeg(path, limits);
    if (format == "openexr") return open_native_exr(path, limits, exec);
    if (format == "hdr") return open_native_hdr(path, limits);
    return std::unique_ptr<ImageReader>();
}

}  // namespace texkit::detail
