// The native readers' entry point (image_io_detail.h): formats texkit decodes through
// their own libraries, without loading the OpenImageIO module.
#include "io/image_io_detail.h"
#include "io/png_reader.h"

namespace texkit::detail {

Result<std::unique_ptr<ImageReader>> open_native_reader(const std::string& path,
                                                        const std::string& format,
                                                        const ReadLimits& limits) {
    if (format == "png") return open_native_png(path, limits);
    return std::unique_ptr<ImageReader>();
}

}  // namespace texkit::detail
