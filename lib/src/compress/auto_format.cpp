// The automatic format choice (texkit/compress/compress.h): the candidates of a
// family by bits per texel, and the bisection for the cheapest one meeting a bound.
#include <algorithm>
#include <cmath>
#include <limits>

#include "texkit/compress/compress.h"

namespace texkit::compress {

double bits_per_texel(BlockFormat f) {
    return 8.0 * double(block_bytes(f)) / double(block_width(f) * block_height(f));
}

bool ErrorBound::met_by(const LevelError& e) const {
    if (min_psnr > 0 && !(e.psnr >= min_psnr)) return false;
    if (max_rmse > 0 && !(e.rmse <= max_rmse)) return false;
    if (max_angle_deg > 0 && !(e.mean_angle_deg <= max_angle_deg)) return false;
    return true;
}

namespace {

std::vector<BlockFormat> bc_candidates(int C, bool srgb, bool hdr, bool normal_map) {
    using F = BlockFormat;
    if (normal_map) return {F::BC5};
    if (hdr) return C == 1 || C == 3 ? std::vector<F>{F::BC6H} : std::vector<F>{};
    if (C == 1) return {F::BC4};
    if (C == 2) return {srgb ? F::BC3 : F::BC5};
    std::vector<F> c;
    c.push_back(C == 4 ? F::BC1A : F::BC1);
    if (C == 4) c.push_back(F::BC3);
    if (block_format_available(F::BC7)) c.push_back(F::BC7);
    return c;
}

std::vector<BlockFormat> astc_candidates(bool srgb, bool hdr) {
    std::vector<BlockFormat> c;
    for (int i = 0; i < kAstcBlockSizes; ++i)
        c.push_back(astc_format(i, hdr ? 2 : srgb ? 1 : 0));
    // Fewest bits first; equal bits (none among the 2D sizes) keep the size order.
    std::stable_sort(c.begin(), c.end(), [](BlockFormat a, BlockFormat b) {
        return bits_per_texel(a) < bits_per_texel(b);
    });
    return c;
}

// The faces' errors as one: squared error averaged (the faces have equal sizes),
// maxima kept, mean angles averaged.
LevelError pool(const std::vector<LevelError>& es, BlockFormat f) {
    LevelError p;
    double mse = 0;
    for (const LevelError& e : es) {
        mse += e.rmse * e.rmse;
        p.max_error = std::max(p.max_error, e.max_error);
        p.mean_angle_deg += e.mean_angle_deg;
        p.max_angle_deg = std::max(p.max_angle_deg, e.max_angle_deg);
    }
    mse /= double(es.size());
    p.mean_angle_deg /= double(es.size());
    p.rmse = std::sqrt(mse);
    const double peak = block_is_float(f) ? 1.0 : 255.0;
    p.psnr = mse > 0 ? 10.0 * std::log10(peak * peak / mse)
                     : std::numeric_limits<double>::infinity();
    return p;
}

// Encodes, decodes and measures every face in format f.
Status try_format(const std::vector<ConstImageView>& faces, BlockFormat f, Effort effort,
                  bool normal_map, const Executor& exec, FormatTrial* trial,
                  std::vector<std::vector<uint8_t>>* blocks) {
    std::vector<LevelError> errors;
    blocks->clear();
    for (const ConstImageView& v : faces) {
        std::vector<uint8_t> bytes;
        if (Status s = encode_level(v, f, effort, normal_map, exec, &bytes); !s) return s;
        auto dec = decode_level(bytes.data(), bytes.size(), v.width, v.height, f,
                                normal_map, exec);
        if (!dec) return dec.status();
        errors.push_back(measure_level_error(v, dec->cview(), f, normal_map, exec));
        blocks->push_back(std::move(bytes));
    }
    trial->format = f;
    trial->error = pool(errors, f);
    return {};
}

}  // namespace

std::vector<BlockFormat> auto_candidates(FormatFamily family, int channels, bool srgb,
                                         bool hdr, bool normal_map) {
    if (family == FormatFamily::ASTC) return astc_candidates(srgb && !normal_map, hdr);
    return bc_candidates(channels, srgb, hdr, normal_map);
}

Result<FormatChoice> choose_block_format(const std::vector<ConstImageView>& faces,
                                         const std::vector<BlockFormat>& candidates,
                                         const ErrorBound& bound, Effort effort,
                                         bool normal_map, const Executor& exec) {
    if (bound.empty())
        return Error{ErrorCode::InvalidArgument,
                     "the automatic format needs a bound (PSNR, RMSE or angle)"};
    if (faces.empty())
        return Error{ErrorCode::InvalidArgument, "the automatic format needs an image"};
    FormatChoice choice;
    // Bisection for the first candidate that meets the bound: [lo, hi) is undecided,
    // candidates[hi] (when hi < n) met it.
    size_t lo = 0, hi = candidates.size();
    while (lo < hi) {
        const size_t mid = lo + (hi - lo) / 2;
        FormatTrial t;
        std::vector<std::vector<uint8_t>> blocks;
        if (Status s =
                try_format(faces, candidates[mid], effort, normal_map, exec, &t, &blocks);
            !s)
            return s;
        t.meets = bound.met_by(t.error);
        choice.trials.push_back(t);
        if (t.meets) {
            hi = mid;
            choice.format = t.format;
            choice.blocks = std::move(blocks);
        } else {
            lo = mid + 1;
        }
    }
    return choice;
}

}  // namespace texkit::compress
