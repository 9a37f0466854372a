// Private: Radiance RGBE (.hdr, .rgbe) input, without OpenImageIO.
//
// Hand-written: RGBE is a one-page format, and Debian's libstb-dev (stb_image 2022) was
// evaluated and does not do the job exactly: it reads zeros past the end of a truncated
// file instead of failing, accepts only the "-Y H +X W" layout, gives none of the header
// (GAMMA, EXPOSURE, orientation), and after one flat scanline in an RLE file decodes the
// rest of the image flat, where OIIO decides per scanline.
//
// open_native_hdr describes and decodes a file exactly as OIIO 2.4's hdr plugin does:
// - Header: "#?..." then lines up to a blank one, which must include
//   "FORMAT=32-bit_rle_rgbe"; GAMMA=g gives oiio:Gamma = round(100 / g) / 100 and
//   oiio:ColorSpace "linear" (gamma 1) or "Gamma%.2g" (else "linear" without GAMMA);
//   EXPOSURE=e gives hdr:exposure (float); other lines are ignored. The resolution line
//   "-Y H +X W" (or any of OIIO's eight sign/axis orders "+Y H -X W", "+X H -Y W", ...)
//   gives height = first number, width = second, and Orientation 1..8; the pixels stay
//   in file order (OIIO does not reorient them either).
// - Pixels: 3 float channels R, G, B, value = m * 2^(e - 136) (e = 0: black), exact in
//   float (no Ward "+0.5"). Scanlines are flat (4 bytes a pixel) or new-style RLE
//   (2, 2, width >> 8, width & 255, then four channel planes of runs: count > 128 is a
//   run of count - 128 copies of one byte, else count literal bytes), chosen per
//   scanline as OIIO does; widths under 8 or over 32767 are always flat. Old-style RLE
//   (1, 1, 1, n) is not run-length decoded, by OIIO either.
// A header this reader does not parse exactly as OIIO would (no "#?", lines over 127
// bytes, 100 header lines, GAMMA/EXPOSURE/resolution lines with anything but plain
// numbers, no FORMAT line, end of file in the header) gives a null reader: OIIO then
// reads the file or reports its own error. A file shorter than its header's size
// needs at the least, or a scanline that is truncated or corrupt (bad run, wrong
// width), is an InputUnreadable error naming the rows.
// Decoding is sequential (RLE scanlines have no index): rows are read in order, and a
// read before the last row read restarts from that row's remembered file offset.
// Cost: one pass over the file, 64 KiB buffer, no whole-file copy.
#pragma once

#include <memory>
#include <string>

#include "texkit/io/io.h"

namespace texkit::detail {

// A native reader, a null pointer (read it through OIIO), or an error.
Result<std::unique_ptr<ImageReader>> open_native_hdr(const std::string& path,
                                                     const ReadLimits& limits);

}  // namespace texkit::detail
