// io/shared_library.h: the loader behind the libraries texkit opens on first use
// (libtiff, libturbojpeg, libastcenc). A library or symbol missing at run time gives
// one line naming the library and the reason, and the table says "not loaded" for good.
#include <gtest/gtest.h>

#include "io/astc_api.h"
#include "io/jpeg_api.h"
#include "io/shared_library.h"

namespace detail = texkit::detail;

namespace {

struct FakeApi {
    int (*fn)();
};

detail::LoadedTable<FakeApi> load_missing() {
    detail::LoadedTable<FakeApi> r;
    detail::open_shared_library("libtexkit_no_such_library.so.0", "libnosuch", &r.why);
    return r;
}

}  // namespace

TEST(DeferredLibraries, MissingLibraryIsOneLineNamingIt) {
    std::string why;
    EXPECT_EQ(
        detail::open_shared_library("libtexkit_no_such_library.so.0", "libnosuch", &why),
        nullptr);
    EXPECT_EQ(why.rfind("cannot load libnosuch (", 0), 0u) << why;
    EXPECT_NE(why.find("libtexkit_no_such_library.so.0"), std::string::npos) << why;
    EXPECT_EQ(why.find('\n'), std::string::npos) << why;
    std::string why2;
    EXPECT_EQ(detail::load_table_once<FakeApi>(load_missing, &why2), nullptr);
    EXPECT_EQ(why2, why);
    EXPECT_EQ(detail::load_table_once<FakeApi>(load_missing, nullptr), nullptr);  // cached
}

TEST(DeferredLibraries, MissingSymbolIsNamed) {
    std::string why;
    void* h = detail::open_shared_library("libturbojpeg.so.0", "libturbojpeg", &why);
    ASSERT_NE(h, nullptr) << why;
    std::string missing;
    FakeApi a{};
    detail::bind_symbol(h, "tjNoSuchFunction", a.fn, &missing);
    EXPECT_EQ(a.fn, nullptr);
    EXPECT_EQ(missing, "tjNoSuchFunction");
    EXPECT_EQ(detail::missing_symbol_error("libturbojpeg.so.0", "libturbojpeg", missing),
              "cannot load libturbojpeg (libturbojpeg.so.0 has no tjNoSuchFunction)");
}

TEST(DeferredLibraries, TurbojpegAndAstcencTablesLoad) {
    std::string why;
    const detail::JpegApi* j = detail::jpeg_api(&why);
    ASSERT_NE(j, nullptr) << why;
    tjhandle tj = j->InitDecompress();
    ASSERT_NE(tj, nullptr);
    EXPECT_EQ(j->Destroy(tj), 0);
    const detail::AstcApi* a = detail::astc_api(&why);
    ASSERT_NE(a, nullptr) << why;
    EXPECT_NE(std::string(a->get_error_string(ASTCENC_ERR_BAD_BLOCK_SIZE)), "");
}
