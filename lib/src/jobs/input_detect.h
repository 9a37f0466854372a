// Private: maketx's detection flags for make_mipmap_file (MakeTextureOptions::
// constant_color_detect, opaque_detect, monochrome_detect; docs/mipmap.md).
#pragma once

#include <memory>

#include "texkit/core/exec.h"
#include "texkit/core/result.h"
#include "texkit/io/io.h"

namespace texkit::detail {

struct DetectRequest {
    bool constant = false;    // one value everywhere -> a constant tile
    bool opaque = false;      // alpha 1 everywhere -> alpha dropped
    bool monochrome = false;  // 3 channels, no alpha, R == G == B -> one channel
    int alpha = -1;           // the input's alpha channel as the job decided it
    int tile_width = 64, tile_height = 64;
    bool any() const { return constant || opaque || monochrome; }
};

// What was found, and applied, in maketx's order: constant colour, then opaque alpha,
// then monochrome (after the alpha is gone).
struct Detection {
    bool constant = false, opaque = false, monochrome = false;
    bool any() const { return constant || opaque || monochrome; }
};

// One pass over `reader`'s rows, in strips (one more decode of the input; it stops as
// soon as nothing asked for can still hold), with texkit::PixelStats: "equal" is exact
// equality of the decoded values (8/16-bit: the codes). Returns the reader the job
// reads: `reader` itself when nothing applies, else a reader of the reduced image:
// - opaque: the alpha channel, when it is the last one (maketx's rule) and 1 in every
//   texel, is dropped (info: one channel fewer, no alpha);
// - monochrome: an image of exactly 3 channels and no alpha (after the drop) whose
//   channels are equal in every texel keeps channel 0, named "Y" (maketx's name);
// - constant: every texel equal: a min(tile, width) x min(tile, height) image of that
//   value, as maketx writes (its mip chain is that value at every level).
// The reduced reader's info keeps the input's other fields (type, colour tag,
// metadata); it reads rows only (seek and read_rows_native: Internal errors).
// Errors: the reader's.
Result<std::unique_ptr<ImageReader>> detect_reductions(std::unique_ptr<ImageReader> reader,
                                                       const DetectRequest& request,
                                                       const Executor& exec,
                                                       Detection* found);

}  // namespace texkit::detail
