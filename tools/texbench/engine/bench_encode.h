// tools/texbench/engine/bench_encode.h: `texbench encode`: texkit's block encoders
// (texkit/compress/compress.h) at every format and effort on the same images, their
// error against the time they take, charted like `texbench chart` (bench_chart.h).
//
// What is measured, per image, format and effort:
// - error of the decoded level 0 against the stored values the encoder saw (the image
//   as read, values as stored: no colour conversion, as `--colorspace data`), by
//   compress::measure_level_error: PSNR (dB) and RMSE (8-bit steps) over the channels
//   the format stores; with normal_map the mean and max angle (degrees) instead.
// - time: the encode call alone (no I/O), the minimum of `repeats` runs on `threads`
//   threads, as ms per megapixel of level 0. Wall-clock: it depends on the machine's
//   load, so it is reported and charted but asserts nothing.
// - HDR: a float input (EXR, HDR: ImageInfo::is_float) is measured in the HDR formats
//   only (default BC6H unsigned and signed, ASTC 4x4/6x6/8x8 HDR; an LDR format asked
//   for on it, or an HDR one on an 8-bit image, is InvalidArgument), and its error is
//   measure_level_error's HDR metric: per channel tone-mapped x / (1 + x) (negatives
//   -> 0), RMSE in those units, PSNR against a peak of 1. Its peer is `astcenc -ch ...
//   4x4 -medium` on the image written as a float EXR; Debian's NVTT 2.0.8 has no BC6H
//   (nvcompress offers -bc1..-bc5), so BC6H has no peer row.
// Peers, on the same 8-bit image (written once as STEM/peer_input.png), each a child
// process timed whole (start-up and file I/O included, so their ms per megapixel is an
// upper bound), their output decoded by texkit's decoders (bit-exact to nvdecompress
// and the astcenc CLI, tests/unit/test_compress*.cpp, test_cli_astc.cpp) and measured
// as ours: rgbcx BC1 at levels 8 and 18 and bc7enc BC7 (`bc7enc -1 -L8|-L18`,
// `bc7enc -C`, from EncodeBenchOptions::anchors_dir, ../shared/anchors/README.md),
// Debian's `nvcompress -bc1 -nomips` and `astcenc -cl ... 4x4 -medium`. A peer whose
// program is absent, that fails, or that the image does not suit (peers run on RGB
// images, not normal maps) is a row with `skipped` saying why.
//
// Files written into the output directory (created; files replaced atomically):
// results.json (every row), and per image a sub-directory STEM/ with chart.svg and
// chart.png (x: ms per megapixel, y: RMSE or mean angle, both log; the Pareto front of
// time against error in red), and index.html linking them with a table per image.
#pragma once

#include <string>
#include <vector>

#include "texkit/compress/compress.h"
#include "texkit/core/result.h"

namespace texkit {

struct EncodeBenchOptions {
    // Container-style format names (compress::to_string: "bc1", "bc7", "astc-6x6",
    // ...); empty: the default set for the image (encode_bench_default_formats).
    std::vector<std::string> formats;
    std::vector<compress::Effort> efforts{compress::Effort::Fast, compress::Effort::Normal,
                                          compress::Effort::Max};
    bool normal_map = false;  // the images hold normals 0.5 n + 0.5: angular error
    int threads = 0;          // 0: all cores
    int repeats = 1;          // timed encodes per row (the minimum is kept), >= 1
    bool timing = true;       // false: one untimed encode per row (the tests)
    bool peers = true;        // false: every peer row skipped ("peers disabled")
    std::string anchors_dir = "../shared/anchors";  // rgbcx/bc7enc's bc7enc binary
};

struct EncodeRow {
    std::string image;    // the input path
    std::string encoder;  // "texkit", or the peer's name
    std::string format;   // "bc7", "astc-6x6", ...
    std::string effort;   // "fast" | "normal" | "max" (peers: their own preset)
    double bits_per_texel = 0;
    compress::LevelError error;
    double ms_per_megapixel = 0;  // 0 without timing
    bool pareto = false;          // on the image's front (time against error)
    std::string skipped;          // non-empty: not run, and why
};

struct EncodeBenchReport {
    std::vector<std::string> images;
    int threads = 1, repeats = 1;
    bool normal_map = false, timed = true;
    bool hdr = false;             // some input was HDR: errors in tone-mapped units
    std::vector<EncodeRow> rows;  // image by image, format, then effort; peers last
};

// BC1, BC7 and ASTC 4x4 / 6x6 / 8x8 for RGB; BC1A, BC3, BC7 and the ASTC sizes with
// alpha; BC4 for one channel; BC5, BC7 and the ASTC sizes for normal maps; for HDR
// (float) images BC6H, BC6H signed and ASTC 4x4 / 6x6 / 8x8 HDR.
std::vector<compress::BlockFormat> encode_bench_default_formats(int channels,
                                                                bool normal_map,
                                                                bool hdr = false);

// Everything measured; no files unless peers run (their inputs and outputs go to
// work_dir, which must exist; "" runs no peer). The tests' entry point. Errors:
// InvalidArgument (no image, an unknown format or one that does not suit the image's
// range, repeats < 1), the images' read
// errors, the codecs'.
Result<EncodeBenchReport> measure_encode_bench(const std::vector<std::string>& images,
                                               const EncodeBenchOptions& options,
                                               const std::string& work_dir = "");
// measure_encode_bench, then the files above into out_dir. Adds OutputError.
Result<EncodeBenchReport> run_encode_bench(const std::vector<std::string>& images,
                                           const std::string& out_dir,
                                           const EncodeBenchOptions& options);
std::string encode_bench_json(const EncodeBenchReport& report);

}  // namespace texkit
