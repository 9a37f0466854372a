// Private: faster rows for plain 8-bit PNGs (png_reader.cpp). OIIO still opens every
// PNG and describes it (ImageInfo, metadata, limits); for a PNG that is 8-bit gray,
// gray+alpha, RGB or RGBA, not interlaced, not palette, with as many channels as OIIO
// reports (a tRNS chunk adds one), read_rows decodes through libspng (Debian
// libspng-dev) instead of libpng through OIIO. Values are identical: byte v -> v/255
// as float, as OIIO converts. Everything else (16-bit, palette, interlaced, seek,
// read_rows_native) stays with the OIIO reader.
#pragma once

#include <memory>

#include "texkit/io/io.h"

namespace texkit::detail {

// Returns a reader that decodes rows through libspng and delegates the rest to
// `oiio`, or `oiio` unchanged when the file is not a plain 8-bit PNG.
std::unique_ptr<ImageReader> with_fast_png_rows(std::unique_ptr<ImageReader> oiio);

}  // namespace texkit::detail
