// Image views, wrap modes, the executor's determinism, error types.
#include <gtest/gtest.h>

#include <numeric>

#include "support/test_util.h"
#include "texkit/core/exec.h"
#include "texkit/core/image.h"
#include "texkit/core/wrap.h"

using namespace texkit;

TEST(Image, ViewsAddressRowsAndChannels) {
    Image img(3, 2, 2);
    img.at(2, 1, 1) = 5.f;
    EXPECT_EQ(img.cview().pixel(2, 1)[1], 5.f);
    EXPECT_EQ(img.cview().row(1)[2 * 2 + 1], 5.f);
    ImageView sub = img.view().rows(1, 2);
    EXPECT_EQ(sub.height, 1);
    EXPECT_EQ(sub.at(2, 0, 1), 5.f);
    ConstImageView c = sub;  // mutable -> const view
    EXPECT_EQ(c.at(2, 0, 1), 5.f);
}

TEST(Image, CheckedCreateRejectsBadSizes) {
    EXPECT_EQ(Image::create(0, 4, 1).error().code, ErrorCode::InvalidArgument);
    EXPECT_EQ(Image::create(4, -1, 1).error().code, ErrorCode::InvalidArgument);
    EXPECT_EQ(Image::create(kMaxImageDimension + 1, 1, 1).error().code,
              ErrorCode::ResourceLimit);
    auto ok = Image::create(5, 3, 4);
    ASSERT_TRUE(ok);
    EXPECT_EQ(ok->size(), 60u);
    EXPECT_EQ(ok->data()[59], 0.f);
}

TEST(Image, SizesPast2GiBDoNotOverflow) {
    // 16384^2 RGBA float is 4 GiB: the element count must be computed in size_t.
    BasicImageView<const float> v(nullptr, 16384, 16384, 4);
    EXPECT_EQ(v.pixel_count(), size_t(16384) * 16384);
    EXPECT_EQ(v.row_stride, size_t(16384) * 4);
    EXPECT_EQ(size_t(v.height - 1) * v.row_stride * sizeof(float), size_t(4294705152));
}

TEST(Wrap, ModesFoldIndices) {
    // n = 4: repeat is modular, mirror repeats the edge texel, clamp clamps.
    const int n = 4;
    EXPECT_EQ(wrap_index(-1, n, WrapMode::Black), -1);
    EXPECT_EQ(wrap_index(4, n, WrapMode::Black), -1);
    EXPECT_EQ(wrap_index(-1, n, WrapMode::Clamp), 0);
    EXPECT_EQ(wrap_index(9, n, WrapMode::Clamp), 3);
    EXPECT_EQ(wrap_index(-1, n, WrapMode::Repeat), 3);
    EXPECT_EQ(wrap_index(-5, n, WrapMode::Repeat), 3);
    EXPECT_EQ(wrap_index(9, n, WrapMode::Repeat), 1);
    EXPECT_EQ(wrap_index(-1, n, WrapMode::Mirror), 0);
    EXPECT_EQ(wrap_index(-2, n, WrapMode::Mirror), 1);
    EXPECT_EQ(wrap_index(4, n, WrapMode::Mirror), 3);
    EXPECT_EQ(wrap_index(5, n, WrapMode::Mirror), 2);
    EXPECT_EQ(wrap_index(8, n, WrapMode::Mirror), 0);
    EXPECT_EQ(wrap_index(0, 1, WrapMode::Mirror), 0);
    EXPECT_EQ(wrap_index(-3, 1, WrapMode::Repeat), 0);
}

TEST(Wrap, NamesRoundTrip) {
    for (auto m : {WrapMode::Black, WrapMode::Clamp, WrapMode::Repeat, WrapMode::Mirror})
        EXPECT_EQ(parse_wrap_mode(to_string(m)), m);
    EXPECT_EQ(parse_wrap_mode("periodic"), WrapMode::Repeat);
    EXPECT_EQ(to_oiio_name(WrapMode::Repeat), "periodic");
    EXPECT_FALSE(parse_wrap_mode("tile").has_value());
}

TEST(Executor, ChunksCoverTheRangeOnce) {
    for (int threads : {1, 2, 5}) {
        Executor exec(threads);
        std::vector<int> hits(1001, 0);
        exec.parallel_for(0, hits.size(), 7, [&](size_t b, size_t e) {
            for (size_t i = b; i < e; ++i) hits[i]++;
        });
        for (int h : hits) ASSERT_EQ(h, 1);
    }
}

TEST(Executor, ReductionIsBitIdenticalForAnyThreadCount) {
    // Float summation order depends only on the grain, so every thread count agrees.
    texkit::Image img = texkit_test::random_image(1000, 1, 1, 7, -1e3f, 1e3f);
    auto sum_with = [&](int threads) {
        Executor exec(threads);
        return exec.parallel_reduce(
            0, img.size(), 64, 0.f,
            [&](size_t b, size_t e) {
                float s = 0;
                for (size_t i = b; i < e; ++i) s += img.data()[i];
                return s;
            },
            [](float a, float b) { return a + b; });
    };
    const float one = sum_with(1);
    EXPECT_EQ(one, sum_with(2));
    EXPECT_EQ(one, sum_with(3));
    EXPECT_EQ(one, sum_with(16));
}

TEST(Result, CarriesValueOrError) {
    Result<int> ok(5);
    ASSERT_TRUE(ok);
    EXPECT_EQ(ok.value(), 5);
    Result<int> bad(ErrorCode::InputNotFound, "x.png: no such file");
    ASSERT_FALSE(bad);
    EXPECT_EQ(bad.error().code, ErrorCode::InputNotFound);
    EXPECT_EQ(to_string(bad.error().code), "input-not-found");
    EXPECT_FALSE(bad.status().ok());
}
