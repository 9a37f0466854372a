// Error metrics: RMSE, PSNR, max error, SSIM and heat maps
// (tools/texbench/engine/image_metrics.h).
#include "engine/image_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace texkit {
namespace {

Status check_pair(ConstImageView a, ConstImageView b, const std::vector<uint8_t>& mask) {
    if (a.empty() || b.empty())
        return {ErrorCode::InvalidArgument, "image metrics: empty image"};
    if (a.width != b.width || a.height != b.height)
        return {ErrorCode::InvalidArgument, "image metrics: images differ in size"};
    if (!mask.empty() && mask.size() != a.pixel_count())
        return {ErrorCode::InvalidArgument, "image metrics: mask size differs from image"};
    return {};
}

int compared_channels(ConstImageView a, ConstImageView b) {
    return std::min({3, a.channels, b.channels});
}

// Rec. 709 luminance of a pixel (first channel for one or two channels).
double luminance(const float* p, int channels) {
    if (channels < 3) return p[0];
    return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2];
}

// Separable normalised Gaussian blur of a W x H double field with an 11-tap, sigma 1.5
// window; at the border the taps outside the image are dropped and the rest
// renormalised.
std::vector<double> gaussian_blur(const std::vector<double>& src, int w, int h) {
    constexpr int kRadius = 5;
    double k[2 * kRadius + 1];
    for (int i = -kRadius; i <= kRadius; ++i)
        k[i + kRadius] = std::exp(-i * i / (2 * 1.5 * 1.5));
    std::vector<double> tmp(src.size()), out(src.size());
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            double s = 0, ws = 0;
            for (int i = -kRadius; i <= kRadius; ++i) {
                const int xx = x + i;
                if (xx < 0 || xx >= w) continue;
                s += k[i + kRadius] * src[size_t(y) * size_t(w) + size_t(xx)];
                ws += k[i + kRadius];
            }
            tmp[size_t(y) * size_t(w) + size_t(x)] = s / ws;
        }
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            double s = 0, ws = 0;
            for (int i = -kRadius; i <= kRadius; ++i) {
                const int yy = y + i;
                if (yy < 0 || yy >= h) continue;
                s += k[i + kRadius] * tmp[size_t(yy) * size_t(w) + size_t(x)];
                ws += k[i + kRadius];
            }
            out[size_t(y) * size_t(w) + size_t(x)] = s / ws;
        }
    return out;
}

}  // namespace

void false_colour(double t, float rgb[3]) {
    // Piecewise-linear ramp through inferno-like stops.
    static constexpr float kStops[6][3] = {{0.00f, 0.00f, 0.02f}, {0.26f, 0.04f, 0.41f},
                                           {0.58f, 0.15f, 0.40f}, {0.87f, 0.32f, 0.23f},
                                           {0.98f, 0.64f, 0.04f}, {0.99f, 1.00f, 0.64f}};
    if (!(t >= 0)) t = 0;
    if (t > 1) t = 1;
    const double x = t * 5;
    const int i = std::min(4, int(x));
    const float f = float(x - i);
    for (int c = 0; c < 3; ++c)
        rgb[c] = kStops[i][c] + f * (kStops[i + 1][c] - kStops[i][c]);
}

Result<std::vector<double>> ssim_map(ConstImageView test, ConstImageView reference) {
    if (Status s = check_pair(test, reference, {}); !s) return s;
    const int w = test.width, h = test.height;
    const size_t n = test.pixel_count();
    std::vector<double> x(n), y(n), xx(n), yy(n), xy(n);
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i) {
            const size_t k = size_t(j) * size_t(w) + size_t(i);
            double a = luminance(test.pixel(i, j), test.channels);
            double b = luminance(reference.pixel(i, j), reference.channels);
            if (!std::isfinite(a)) a = 1e6;  // non-finite: far from any reference
            if (!std::isfinite(b)) b = -1e6;
            x[k] = a;
            y[k] = b;
            xx[k] = a * a;
            yy[k] = b * b;
            xy[k] = a * b;
        }
    const auto mx = gaussian_blur(x, w, h), my = gaussian_blur(y, w, h);
    const auto sxx = gaussian_blur(xx, w, h), syy = gaussian_blur(yy, w, h),
               sxy = gaussian_blur(xy, w, h);
    constexpr double C1 = (0.01 * 1) * (0.01 * 1), C2 = (0.03 * 1) * (0.03 * 1);
    std::vector<double> map(n);
    for (size_t k = 0; k < n; ++k) {
        // SSIM = (2 mx my + C1)(2 sxy + C2) / ((mx^2 + my^2 + C1)(sx^2 + sy^2 + C2)),
        // with the (co)variances from the blurred moments.
        const double vx = std::max(0.0, sxx[k] - mx[k] * mx[k]);
        const double vy = std::max(0.0, syy[k] - my[k] * my[k]);
        const double cxy = sxy[k] - mx[k] * my[k];
        if (mx[k] == my[k] && sxx[k] == syy[k] && sxy[k] == sxx[k]) {
            map[k] = 1;  // identical neighbourhoods: exactly 1, free of rounding
            continue;
        }
        map[k] = (2 * mx[k] * my[k] + C1) * (2 * cxy + C2) /
                 ((mx[k] * mx[k] + my[k] * my[k] + C1) * (vx + vy + C2));
    }
    return map;
}

Result<ImageMetrics> compare_images(ConstImageView test, ConstImageView reference,
                                    const std::vector<uint8_t>& mask) {
    if (Status s = check_pair(test, reference, mask); !s) return s;
    const int ch = compared_channels(test, reference);
    ImageMetrics m;
    double sum = 0;  // row sums added in row order: deterministic
    for (int j = 0; j < test.height; ++j) {
        double row = 0;
        for (int i = 0; i < test.width; ++i) {
            const size_t k = size_t(j) * size_t(test.width) + size_t(i);
            if (!mask.empty() && !mask[k]) continue;
            ++m.pixels;
            const float* a = test.pixel(i, j);
            const float* b = reference.pixel(i, j);
            for (int c = 0; c < ch; ++c) {
                double e = std::abs(double(a[c]) - double(b[c]));
                if (!std::isfinite(e)) e = std::numeric_limits<double>::infinity();
                row += e * e;
                m.max_abs = std::max(m.max_abs, e);
            }
        }
        sum += row;
    }
    if (m.pixels == 0)
        return Error{ErrorCode::InvalidArgument, "image metrics: no pixel is counted"};
    m.rmse = std::sqrt(sum / (double(m.pixels) * ch));
    m.psnr =
        m.rmse > 0 ? 20 * std::log10(1 / m.rmse) : std::numeric_limits<double>::infinity();
    auto map = ssim_map(test, reference);
    if (!map) return map.status();
    double ssum = 0;
    for (size_t k = 0; k < map->size(); ++k)
        if (mask.empty() || mask[k]) ssum += (*map)[k];
    m.ssim = ssum / double(m.pixels);
    return m;
}

Result<Image> error_heatmap(ConstImageView test, ConstImageView reference,
                            const std::vector<uint8_t>& mask, double max_error) {
    if (Status s = check_pair(test, reference, mask); !s) return s;
    if (!(max_error > 0))
        return Error{ErrorCode::InvalidArgument, "error heat map: max_error must be > 0"};
    const int ch = compared_channels(test, reference);
    auto img = Image::create(test.width, test.height, 3);
    if (!img) return img.status();
    for (int j = 0; j < test.height; ++j)
        for (int i = 0; i < test.width; ++i) {
            const size_t k = size_t(j) * size_t(test.width) + size_t(i);
            float* o = img->view().pixel(i, j);
            if (!mask.empty() && !mask[k]) {
                o[0] = o[1] = o[2] = 0.5f;
                continue;
            }
            double e = 0;
            for (int c = 0; c < ch; ++c)
                e = std::max(e, std::abs(double(test.pixel(i, j)[c]) -
                                         double(reference.pixel(i, j)[c])));
            const float* a = test.pixel(i, j);
            bool finite = true;
            for (int c = 0; c < ch; ++c) finite = finite && std::isfinite(a[c]);
            if (!finite || !std::isfinite(e)) {
                o[0] = 0;
                o[1] = 1;
                o[2] = 0;
                continue;
            }
            false_colour(e / max_error, o);
        }
    return img;
}

}  // namespace texkit
