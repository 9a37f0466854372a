// Private: PNG input through libspng (Debian libspng-dev), without OpenImageIO.
//
// open_native_png describes a PNG exactly as OIIO 2.4's PNG plugin does (the same
// oiio_module::Spec, so ImageInfo comes out of the same fill_image_info): 8/16-bit
// grey, grey+alpha, RGB, RGBA; palette expanded to RGB(A); 1/2/4-bit grey expanded to
// 8 bits (v * 255 / (2^bits - 1)); a tRNS chunk adds an alpha channel; interlaced
// files decoded whole. Values are as OIIO converts them: v / 255 or v / 65535 as
// float. Metadata: the colour-space tag (sRGB by default; from sRGB, else gAMA:
// "linear" or "GammaG"), tEXt chunks before the first IDAT (Description, Author,
// Title renamed ImageDescription, Artist, DocumentName as OIIO does), tIME
// (DateTime), pHYs (ResolutionUnit). A file with anything else before its IDAT (zTXt,
// iTXt, eXIf, unknown chunks, a gAMA that OIIO would name in a way not matched here),
// or whose header chunks are damaged, is left to OIIO (a null reader), so OIIO's own
// description and error message apply.
#pragma once

#include <memory>
#include <string>

#include "texkit/io/io.h"

namespace texkit::detail {

// A native reader, a null pointer (read it through OIIO), or an error.
Result<std::unique_ptr<ImageReader>> open_native_png(const std::string& path,
                                                     const ReadLimits& limits);

// For a PNG that OIIO opened (see above): rows through libspng when the file is plain
// 8-bit, `oiio` keeping seek and read_rows_native; `oiio` unchanged otherwise.
std::unique_ptr<ImageReader> with_fast_png_rows(std::unique_ptr<ImageReader> oiio);

}  // namespace texkit::detail
