// Private: OpenEXR input through OpenEXR's Core C API (openexr.h), without OpenImageIO.
//
// open_native_exr describes a single-part, flat (not deep) scanline or tiled OpenEXR
// exactly as OIIO 2.4's OpenEXR plugin does (the same oiio_module::Spec, so ImageInfo
// comes out of the same fill_image_info):
// - the data window is the image (width, height and pixels are the data window's; the
//   display window is not used), as OIIO's spec gives it;
// - channels in OIIO's order: sorted by layer (the name up to its last '.'), then R,
//   Red, G, Green, B, Blue, Y, real, imag, A, Alpha, AR, RA, AG, GA, AB, BA, Z, Depth,
//   Zback (case-insensitive), then the rest by name; the alpha channel is the first
//   whose suffix is A or Alpha;
// - the format is the channels' merged type (all half: half; all float: float; mixed,
//   or any uint: float); uint samples read as float(v) * 2^-32, as OIIO converts them;
// - metadata: oiio:ColorSpace "Linear" unless the file names one, compression,
//   textureformat / oiio:updirection / oiio:sampleborder for mip-mapped textures and
//   environment maps, the header's string, int and float attributes under OIIO's names
//   (comments -> ImageDescription, owner -> Copyright, capDate -> DateTime, ...).
// - mip levels: MIPMAP_LEVELS files have floor/ceil-rounded levels, read natively.
// A file it does not cover (multi-part, ripmap, subsampled channels, a header the Core
// API refuses) gives a null reader: OIIO reads it, with OIIO's own description and
// error message. Deep files are refused here (UnsupportedInput), as OIIO's are.
//
// Pixels: each read_rows decodes the chunks (scanline blocks or tiles) that cover the
// rows, one chunk per task of the Executor given to open (serially without one), with
// the Core API's own decompression (exr_decoding_run); the result does not depend on
// the thread count. The chunk row that straddles the end of a request is kept for the
// next request. A chunk that fails to read or decompress (truncated file, corrupt
// data) is InputUnreadable naming the rows, never a partly filled image.
#pragma once

#include <memory>
#include <string>

#include "texkit/core/exec.h"
#include "texkit/io/io.h"

namespace texkit::detail {

// A native reader, a null pointer (read it through OIIO), or an error. `exec`, when
// not null, must outlive the reader.
Result<std::unique_ptr<ImageReader>> open_native_exr(const std::string& path,
                                                     const ReadLimits& limits,
                                                     const Executor* exec);

}  // namespace texkit::detail
