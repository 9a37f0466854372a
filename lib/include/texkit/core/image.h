// texkit/core/image.h: float images and the strided views algorithms work on.
//
// Conventions (docs/conventions.md):
// - Pixels are interleaved float32 channels; row 0 is the top row of the image as stored.
// - (u, v) = (0, 0) is the top-left corner of the top-left texel; texel (x, y) has its
//   centre at ((x + 0.5) / W, (y + 0.5) / H). Texel-space coordinates are (u*W, v*H).
// - Values are whatever the caller put there; colour-managed code keeps linear light.
//
// BasicImageView is a non-owning window: it never allocates, is cheap to copy, and is
// valid only while the owner lives. Image is the move-only owner. Sizes use size_t
// throughout so that images whose byte count passes 2^31 (16384^2 RGBA and beyond) work.
#pragma once

#include <cassert>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <type_traits>

#include "texkit/core/export.h"
#include "texkit/core/result.h"

TEXKIT_PUBLIC_BEGIN
namespace texkit {

template <class T>
struct BasicImageView {
    T* data = nullptr;
    int width = 0;
    int height = 0;
    int channels = 0;
    size_t row_stride = 0;  // in floats, >= width * channels

    BasicImageView() = default;
    BasicImageView(T* d, int w, int h, int c, size_t stride = 0)
        : data(d),
          width(w),
          height(h),
          channels(c),
          row_stride(stride ? stride : size_t(w) * size_t(c)) {}
    // A mutable view converts to a const one.
    template <class U, class = std::enable_if_t<std::is_same_v<T, const U>>>
    BasicImageView(const BasicImageView<U>& o)
        : data(o.data),
          width(o.width),
          height(o.height),
          channels(o.channels),
          row_stride(o.row_stride) {}

    bool empty() const { return width <= 0 || height <= 0 || channels <= 0; }
    size_t pixel_count() const { return size_t(width) * size_t(height); }
    T* row(int y) const {
        assert(y >= 0 && y < height);
        return data + size_t(y) * row_stride;
    }
    T* pixel(int x, int y) const {
        assert(x >= 0 && x < width);
        return row(y) + size_t(x) * size_t(channels);
    }
    T& at(int x, int y, int c) const {
        assert(c >= 0 && c < channels);
        return pixel(x, y)[c];
    }
    // Rows [y0, y1) as a view of the same storage.
    BasicImageView rows(int y0, int y1) const {
        assert(0 <= y0 && y0 <= y1 && y1 <= height);
        return BasicImageView(data + size_t(y0) * row_stride, width, y1 - y0, channels,
                              row_stride);
    }
};

using ImageView = BasicImageView<float>;
using ConstImageView = BasicImageView<const float>;

// Move-only owner of a contiguous float image (row_stride == width * channels).
class Image {
public:
    Image() = default;
    // Allocates zero-filled storage. Throws std::bad_alloc on failure; use create()
    // where the size comes from user input.
    Image(int width, int height, int channels);
    // Checked allocation: fails with ResourceLimit when the size overflows or memory
    // is not available, with InvalidArgument for non-positive sizes.
    static Result<Image> create(int width, int height, int channels);
    // Like the constructor but leaves the values unset, for outputs that are written in
    // full (saves a pass over the memory). Throws std::bad_alloc on failure.
    static Image uninitialized(int width, int height, int channels);
    // create()'s checks and errors, but the values are left unset (indeterminate): only
    // for an image whose every texel the caller writes before anything reads it (a
    // decoder's destination, a resampler's output). Saves the zero-fill, a full pass
    // over the memory (on a 6 x 256^2 RGB float cube about 5 MiB of stores).
    static Result<Image> create_uninitialized(int width, int height, int channels);

    Image(Image&&) noexcept = default;
    Image& operator=(Image&&) noexcept = default;
    Image(const Image&) = delete;
    Image& operator=(const Image&) = delete;

    // Deep copy of any view.
    static Image copy_of(ConstImageView v);

    int width() const { return m_width; }
    int height() const { return m_height; }
    int channels() const { return m_channels; }
    bool empty() const { return !m_data; }
    size_t size() const { return size_t(m_width) * size_t(m_height) * size_t(m_channels); }
    float* data() { return m_data.get(); }
    const float* data() const { return m_data.get(); }

    ImageView view() { return ImageView(m_data.get(), m_width, m_height, m_channels); }
    ConstImageView view() const { return cview(); }
    ConstImageView cview() const {
        return ConstImageView(m_data.get(), m_width, m_height, m_channels);
    }
    float& at(int x, int y, int c) { return view().at(x, y, c); }
    float at(int x, int y, int c) const { return cview().at(x, y, c); }

private:
    std::unique_ptr<float[]> m_data;
    int m_width = 0, m_height = 0, m_channels = 0;
};

// Largest width or height texkit accepts in any one dimension (2^24).
inline constexpr int kMaxImageDimension = 1 << 24;

}  // namespace texkit
TEXKIT_PUBLIC_END
