// The native readers (lib/src/io: PNG, JPEG, OpenEXR, Radiance HDR) against OpenImageIO
// on the same file: the same ImageInfo and bit-identical float pixels (shared by
// tests/unit/test_native_readers.cpp and test_hdr_reader.cpp; private parts: link
// texkit_private).
#pragma once

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "io/image_io_detail.h"
#include "texkit/core/image.h"
#include "texkit/io/io.h"

namespace texkit_test {

inline std::vector<std::pair<std::string, std::string>> sorted(
    std::vector<std::pair<std::string, std::string>> v) {
    std::sort(v.begin(), v.end());
    return v;
}

// Everything ImageInfo says, native against OIIO (attributes as a set: their order
// is OIIO's internal one and no caller depends on it).
inline void expect_same_info(const texkit::ImageInfo& n, const texkit::ImageInfo& o) {
    EXPECT_EQ(n.format, o.format);
    EXPECT_EQ(n.width, o.width);
    EXPECT_EQ(n.height, o.height);
    EXPECT_EQ(n.channels, o.channels);
    EXPECT_EQ(n.type, o.type);
    EXPECT_EQ(n.bits_per_sample, o.bits_per_sample);
    EXPECT_EQ(n.is_float, o.is_float);
    EXPECT_EQ(n.channel_names, o.channel_names);
    EXPECT_EQ(n.alpha_channel, o.alpha_channel);
    EXPECT_EQ(n.alpha_premultiplied, o.alpha_premultiplied);
    EXPECT_EQ(n.colorspace_tag, o.colorspace_tag);
    EXPECT_EQ(n.subimages, o.subimages);
    EXPECT_EQ(n.miplevels, o.miplevels);
    EXPECT_EQ(n.tiled, o.tiled);
    EXPECT_EQ(sorted(n.attributes), sorted(o.attributes));
}

// The file through OIIO itself, as float (straight alpha, as texkit asks).
inline std::vector<float> oiio_pixels(const std::string& path) {
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    auto in = OIIO::ImageInput::open(path, &config);
    EXPECT_TRUE(in) << OIIO::geterror();
    if (!in) return {};
    const auto& s = in->spec();
    std::vector<float> v(size_t(s.image_pixels()) * size_t(s.nchannels));
    EXPECT_TRUE(in->read_image(0, 0, 0, s.nchannels, OIIO::TypeDesc::FLOAT, v.data()));
    return v;
}

// Native and OIIO agree on `path` (of OIIO format `format`), which the native reader
// must cover.
inline void expect_native_matches_oiio(const std::string& path, const std::string& format) {
    SCOPED_TRACE(path);
    auto native = texkit::detail::open_native_reader(path, format, {});
    ASSERT_TRUE(native) << native.error().message;
    ASSERT_TRUE(native.value()) << "left to OIIO, expected native";
    auto oiio = texkit::detail::open_oiio_reader(path);
    ASSERT_TRUE(oiio) << oiio.error().message;
    const auto& ni = native.value()->info();
    expect_same_info(ni, oiio.value()->info());
    auto img = texkit::Image::create(ni.width, ni.height, ni.channels);
    ASSERT_TRUE(img);
    ASSERT_TRUE(native.value()->read_rows(0, ni.height, img->view()).ok());
    const auto ref = oiio_pixels(path);
    ASSERT_EQ(ref.size(), img->size());
    size_t differ = 0;
    for (size_t i = 0; i < ref.size(); ++i) differ += ref[i] != img->data()[i];
    EXPECT_EQ(differ, 0u) << "of " << ref.size() << " samples";
    // Strips in order and a restart from row 0 give the same rows.
    if (ni.height >= 2) {
        auto strip = texkit::Image::create(ni.width, 1, ni.channels);
        ASSERT_TRUE(native.value()->read_rows(1, 2, strip->view()).ok());
        ASSERT_TRUE(native.value()->read_rows(0, 1, strip->view()).ok());
        EXPECT_EQ(std::memcmp(strip->data(), img->data(), strip->size() * sizeof(float)),
                  0);
    }
}

}  // namespace texkit_test
