#include "texkit/core/image.h"

#include <cstdint>
#include <cstring>
#include <limits>
#include <new>
#include <string>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace texkit {

namespace {
// Large images ask for transparent huge pages (Linux, where THP is "madvise"): one fault
// per 2 MiB instead of per 4 KiB, which on a virtual machine costs more than the
// zero-fill itself (a 4096 x 2048 RGB float image: ~24,000 faults). The advice covers
// the 2 MiB-aligned part of the allocation; it is only advice (ignored if unsupported).
void advise_huge_pages(void* p, size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    constexpr uintptr_t kHuge = uintptr_t(2) << 20;
    if (bytes < 4 * kHuge) return;
    const uintptr_t a = (reinterpret_cast<uintptr_t>(p) + kHuge - 1) & ~(kHuge - 1);
    const uintptr_t b = (reinterpret_cast<uintptr_t>(p) + bytes) & ~(kHuge - 1);
    if (b > a) ::madvise(reinterpret_cast<void*>(a), b - a, MADV_HUGEPAGE);
#else
    (void)p;
    (void)bytes;
#endif
}
}  // namespace

Image::Image(int width, int height, int channels)
    : m_width(width), m_height(height), m_channels(channels) {
    assert(width > 0 && height > 0 && channels > 0);
    m_data.reset(new float[size()]());  // value-initialised: zeros
}

Result<Image> Image::create(int width, int height, int channels) {
    auto img = create_uninitialized(width, height, channels);
    if (img) std::memset(img->m_data.get(), 0, img->size() * sizeof(float));
    return img;
}

Result<Image> Image::create_uninitialized(int width, int height, int channels) {
    if (width <= 0 || height <= 0 || channels <= 0)
        return Error{ErrorCode::InvalidArgument,
                     "image size " + std::to_string(width) + "x" + std::to_string(height) +
                         "x" + std::to_string(channels) + " is not positive"};
    if (width > kMaxImageDimension || height > kMaxImageDimension)
        return Error{ErrorCode::ResourceLimit,
                     "image dimension over " + std::to_string(kMaxImageDimension)};
    const unsigned __int128 n = (unsigned __int128)width * height * channels;
    if (n * sizeof(float) > std::numeric_limits<size_t>::max() / 2)
        return Error{ErrorCode::ResourceLimit, "image too large to address"};
    Image img;
    img.m_data.reset(new (std::nothrow) float[size_t(n)]);
    if (!img.m_data)
        return Error{ErrorCode::ResourceLimit,
                     "out of memory allocating a " + std::to_string(width) + "x" +
                         std::to_string(height) + "x" + std::to_string(channels) +
                         " float image (" + std::to_string(size_t(n) * 4 >> 20) + " MiB)"};
    advise_huge_pages(img.m_data.get(), size_t(n) * sizeof(float));
    img.m_width = width;
    img.m_height = height;
    img.m_channels = channels;
    return img;
}

Image Image::uninitialized(int width, int height, int channels) {
    assert(width > 0 && height > 0 && channels > 0);
    Image img;
    img.m_width = width;
    img.m_height = height;
    img.m_channels = channels;
    img.m_data.reset(new float[img.size()]);
    advise_huge_pages(img.m_data.get(), img.size() * sizeof(float));
    return img;
}

Image Image::copy_of(ConstImageView v) {
    Image img = uninitialized(v.width, v.height, v.channels);
    const size_t row = size_t(v.width) * size_t(v.channels);
    for (int y = 0; y < v.height; ++y)
        std::memcpy(img.m_data.get() + size_t(y) * row, v.row(y), row * sizeof(float));
    return img;
}

}  // namespace texkit
