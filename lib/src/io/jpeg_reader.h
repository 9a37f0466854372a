// Private: JPEG input through libjpeg-turbo's TurboJPEG API (Debian libturbojpeg0-dev),
// without OpenImageIO.
//
// Decoder settings match OIIO 2.4's JPEG plugin, which runs the same libjpeg-turbo
// with libjpeg's defaults: accurate integer IDCT (no TJFLAG_FASTDCT), fancy (smooth)
// chroma upsampling (no TJFLAG_FASTUPSAMPLE), output RGB or grey; so the pixels are
// identical, v / 255 as float. A libjpeg warning (a truncated file: "Premature end of
// JPEG file") fails the read (TJFLAG_STOPONWARNING), InputUnreadable naming the rows.
// The image is decoded whole at the first read (8 bits a sample).
//
// Only files whose markers before the scan are JFIF, quantisation and Huffman tables,
// restart interval and a baseline/extended/progressive frame are read here, described
// as OIIO does (oiio:ColorSpace sRGB, jpeg:subsampling, JFIF inch resolution); a file
// with Exif, XMP, IPTC, ICC, Adobe (CMYK/YCCK) or comment markers, or one libjpeg-turbo
// refuses at the header, is left to OIIO (a null reader), whose description has those.
#pragma once

#include <memory>
#include <string>

#include "texkit/io/io.h"

namespace texkit::detail {

Result<std::unique_ptr<ImageReader>> open_native_jpeg(const std::string& path,
                                                      const ReadLimits& limits);

}  // namespace texkit::detail
