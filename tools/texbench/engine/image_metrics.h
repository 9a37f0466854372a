// tools/texbench/engine/image_metrics.h: error metrics between a rendered image and its
// reference, over a mask of counted pixels (texbench: the hit pixels of a scene).
//
// Conventions:
// - Both images have the same size; the colour channels compared are the first
//   min(3, channels) of each (both must have at least that many). Values are linear and
//   nominally in [0, 1]: the PSNR peak is 1.
// - RMSE = sqrt(mean over counted pixels and compared channels of (test - ref)^2);
//   PSNR = 20 log10(1 / RMSE) dB (+inf when RMSE == 0); max_abs = the largest
//   |test - ref| of any compared channel of any counted pixel.
// - SSIM (Wang, Bovik, Sheikh, Simoncelli 2004) on luminance Y = 0.2126 R + 0.7152 G +
//   0.0722 B (the first channel for grey images), with the paper's constants
//   K1 = 0.01, K2 = 0.03, L = 1 and an 11 x 11 Gaussian window, sigma 1.5, normalised;
//   at the image border the window is cut and renormalised. The SSIM map is computed
//   over the whole image and averaged over the counted pixels. Identical images give
//   exactly 1.
// - Non-finite values in either image count as an error of +inf for that pixel (RMSE,
//   max become +inf), so a method that produces NaN cannot look accurate.
// Deterministic: a fixed summation order, independent of any thread count. Cost:
// O(W H) for the first three, O(W H 22) for SSIM (separable window).
#pragma once

#include <cstdint>
#include <vector>

#include "texkit/core/image.h"
#include "texkit/core/result.h"

namespace texkit {

struct ImageMetrics {
    double rmse = 0;
    double psnr = 0;  // dB, +inf for identical images
    double max_abs = 0;
    double ssim = 1;
    uint64_t pixels = 0;  // counted pixels
};

// mask: one byte per pixel, row-major, non-zero = counted; empty = all pixels.
// Errors: InvalidArgument for different sizes, too few channels, a mask of the wrong
// size or no counted pixel.
Result<ImageMetrics> compare_images(ConstImageView test, ConstImageView reference,
                                    const std::vector<uint8_t>& mask = {});

// The SSIM map alone (one value per pixel, in [-1, 1]), same conventions.
Result<std::vector<double>> ssim_map(ConstImageView test, ConstImageView reference);

// A false-coloured error heat map (3 channels, values in [0, 1], sRGB-ready display
// colours): per pixel e = max over compared channels of |test - ref|, mapped through
// the "inferno"-like ramp black -> purple -> orange -> yellow-white at e / max_error
// (clamped to 1); non-finite errors are bright green, pixels outside the mask mid grey.
// Errors as compare_images; InvalidArgument for max_error <= 0.
Result<Image> error_heatmap(ConstImageView test, ConstImageView reference,
                            const std::vector<uint8_t>& mask, double max_error);

// The ramp used by error_heatmap and the mip-level images: t in [0, 1] -> RGB.
void false_colour(double t, float rgb[3]);

}  // namespace texkit
