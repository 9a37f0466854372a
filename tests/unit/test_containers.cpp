// KTX2 and DDS writers (texkit/io/containers.h) checked field by field against the
// specifications by an independent parser written here from the KTX 2.0 / Khronos Data
// Format 1.3 and Microsoft DDS reference pages (not by reading back through the
// writer), plus OIIO readback of the DDS forms OpenImageIO 2.4 can read.
#include <Imath/half.h>
#include <OpenImageIO/imageio.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <numeric>

#include "support/test_util.h"
#include "texkit/io/containers.h"
#include "texkit/mip/mipmap.h"

namespace {

using texkit::ContainerFormat;
using texkit::ContainerImage;
using texkit::DdsHeader;
using texkit_test::random_image;

uint32_t u32(const std::vector<uint8_t>& b, size_t at) {
    EXPECT_LE(at + 4, b.size());
    if (at + 4 > b.size()) return 0;
    return uint32_t(b[at]) | uint32_t(b[at + 1]) << 8 | uint32_t(b[at + 2]) << 16 |
           uint32_t(b[at + 3]) << 24;
}
uint64_t u64(const std::vector<uint8_t>& b, size_t at) {
    return uint64_t(u32(b, at)) | uint64_t(u32(b, at + 4)) << 32;
}

// The expected bytes of one texel channel, from the quantisation rule in the header.
void expect_bytes(const std::vector<uint8_t>& file, size_t at, texkit::ConstImageView img,
                  ContainerFormat f) {
    const int N = texkit::container_channels(f);
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x)
            for (int c = 0; c < N; ++c) {
                const float v = c < img.channels ? img.at(x, y, c) : 1.f;
                if (f == ContainerFormat::RGBA32F) {
                    uint32_t bits;
                    std::memcpy(&bits, &v, 4);
                    ASSERT_EQ(u32(file, at), bits) << x << "," << y << "," << c;
                    at += 4;
                } else if (f == ContainerFormat::RGBA16F) {
                    const uint16_t h = Imath::half(v).bits();
                    ASSERT_EQ(file[at] | file[at + 1] << 8, h) << x << "," << y << "," << c;
                    at += 2;
                } else {
                    const int q = int(std::lround(std::clamp(v, 0.f, 1.f) * 255.f));
                    ASSERT_EQ(int(file[at]), q) << x << "," << y << "," << c;
                    at += 1;
                }
            }
}

struct Chain {
    std::vector<texkit::Image> levels;  // level 0 first
    ContainerImage image(ContainerFormat f) const {
        ContainerImage ci;
        ci.format = f;
        for (const auto& l : levels) ci.levels.push_back({l.cview()});
        return ci;
    }
};

Chain make_chain(int w, int h, int c, unsigned seed) {
    Chain ch;
    ch.levels.push_back(random_image(w, h, c, seed));
    texkit::MipmapOptions mo;
    auto rest = texkit::build_mip_chain(ch.levels[0].cview(), mo, texkit::Executor(1));
    EXPECT_TRUE(rest.ok());
    for (auto& l : rest.value()) ch.levels.push_back(std::move(l));
    return ch;
}

// Checks a KTX2 file against the spec; returns the level index (offset, length).
std::vector<std::pair<uint64_t, uint64_t>> check_ktx2(const std::vector<uint8_t>& b,
                                                      ContainerFormat f, int w, int h,
                                                      int faces, int levels,
                                                      bool premultiplied = false) {
    static const uint8_t id[12] = {0xAB, 0x4B, 0x54, 0x58, 0x20, 0x32,
                                   0x30, 0xBB, 0x0D, 0x0A, 0x1A, 0x0A};
    EXPECT_EQ(std::memcmp(b.data(), id, 12), 0);
    const int n = texkit::container_channels(f);
    const int texel = texkit::container_texel_bytes(f);
    const bool flt = f == ContainerFormat::RGBA16F || f == ContainerFormat::RGBA32F;
    const uint32_t vk[] = {37, 43, 16, 9, 97, 109};
    EXPECT_EQ(u32(b, 12), vk[int(f)]);           // vkFormat
    EXPECT_EQ(u32(b, 16), uint32_t(texel / n));  // typeSize
    EXPECT_EQ(u32(b, 20), uint32_t(w));          // pixelWidth
    EXPECT_EQ(u32(b, 24), uint32_t(h));          // pixelHeight
    EXPECT_EQ(u32(b, 28), 0u);                   // pixelDepth
    EXPECT_EQ(u32(b, 32), 0u);                   // layerCount
    EXPECT_EQ(u32(b, 36), uint32_t(faces));      // faceCount
    EXPECT_EQ(u32(b, 40), uint32_t(levels));     // levelCount
    EXPECT_EQ(u32(b, 44), 0u);                   // supercompressionScheme
    const uint32_t dfd_off = u32(b, 48), dfd_len = u32(b, 52);
    const uint32_t kvd_off = u32(b, 56), kvd_len = u32(b, 60);
    EXPECT_EQ(u64(b, 64), 0u);                         // sgdByteOffset
    EXPECT_EQ(u64(b, 72), 0u);                         // sgdByteLength
    EXPECT_EQ(dfd_off, 80u + 24u * uint32_t(levels));  // right after the level index
    EXPECT_EQ(dfd_off % 4, 0u);

    // DFD: dfdTotalSize, then one basic block of 24 + 16 * samples bytes.
    const uint32_t block = 24 + 16 * uint32_t(n);
    EXPECT_EQ(dfd_len, 4 + block);
    EXPECT_EQ(u32(b, dfd_off), dfd_len);
    const size_t d = dfd_off + 4;
    EXPECT_EQ(u32(b, d) & 0x1FFFFu, 0u);     // vendorId: Khronos
    EXPECT_EQ(u32(b, d) >> 17, 0u);          // descriptorType: basic
    EXPECT_EQ(u32(b, d + 4) & 0xFFFFu, 2u);  // versionNumber 1.3
    EXPECT_EQ(u32(b, d + 4) >> 16, block);   // descriptorBlockSize
    EXPECT_EQ(b[d + 8], 1);                  // colorModel RGBSDA
    EXPECT_EQ(b[d + 9], 1);                  // colorPrimaries BT709
    EXPECT_EQ(b[d + 10], f == ContainerFormat::RGBA8_SRGB ? 2 : 1);   // SRGB : LINEAR
    EXPECT_EQ(b[d + 11], premultiplied ? 1 : 0);                      // flags
    for (int k = 0; k < 4; ++k) EXPECT_EQ(b[d + 12 + size_t(k)], 0);  // block 1x1x1x1
    EXPECT_EQ(b[d + 16], texel);                                      // bytesPlane0
    for (int k = 1; k < 8; ++k) EXPECT_EQ(b[d + 16 + size_t(k)], 0);
    const int bits = texel * 8 / n;
    for (int c = 0; c < n; ++c) {
        const size_t s = d + 24 + 16 * size_t(c);
        const uint32_t w0 = u32(b, s);
        EXPECT_EQ(w0 & 0xFFFFu, uint32_t(c * bits)) << "bitOffset " << c;
        EXPECT_EQ((w0 >> 16) & 0xFFu, uint32_t(bits - 1)) << "bitLength " << c;
        const uint32_t channel = (w0 >> 24) & 0xFu, qual = w0 >> 28;
        EXPECT_EQ(channel, c == 3 ? 15u : uint32_t(c));  // R=0 G=1 B=2 A=15
        // Qualifiers (bits 4..7 of the byte): linear 1, exponent 2, signed 4, float 8.
        uint32_t want_qual = flt ? 0xCu : 0u;
        if (f == ContainerFormat::RGBA8_SRGB && c == 3) want_qual = 0x1u;
        EXPECT_EQ(qual, want_qual) << "qualifiers of sample " << c;
        EXPECT_EQ(u32(b, s + 4), 0u);  // samplePosition
        EXPECT_EQ(u32(b, s + 8), flt ? 0xBF800000u : 0u);
        EXPECT_EQ(u32(b, s + 12), flt ? 0x3F800000u : 255u);
    }

    // KVD: sorted entries, each 4 + length bytes padded to 4, filling kvdByteLength.
    EXPECT_EQ(kvd_off, dfd_off + dfd_len);
    std::vector<std::pair<std::string, std::string>> kv;
    size_t at = kvd_off;
    while (at < kvd_off + kvd_len) {
        const uint32_t len = u32(b, at);
        const std::string entry(reinterpret_cast<const char*>(&b[at + 4]), len);
        const size_t nul = entry.find('\0');
        EXPECT_NE(nul, std::string::npos);
        kv.emplace_back(entry.substr(0, nul), entry.substr(nul + 1));
        for (size_t p = at + 4 + len; p % 4; ++p) EXPECT_EQ(b[p], 0) << "padding";
        at += 4 + (len + 3) / 4 * 4;
    }
    EXPECT_EQ(at, kvd_off + kvd_len);
    EXPECT_EQ(kv.size(), 2u);
    if (kv.size() == 2) {
        EXPECT_EQ(kv[0].first, "KTXorientation");
        EXPECT_EQ(kv[0].second, std::string("rd\0", 3));
        EXPECT_EQ(kv[1].first, "KTXwriter");
        EXPECT_EQ(kv[1].second.rfind("texkit ", 0), 0u);
        EXPECT_EQ(kv[1].second.back(), '\0');
    }

    // Level index: level 0 first; data smallest level first, aligned, tightly packed.
    std::vector<std::pair<uint64_t, uint64_t>> idx;
    const uint64_t align = uint64_t(std::lcm(texel, 4));
    uint64_t expect_next = kvd_off + kvd_len;
    for (int l = levels - 1; l >= 0; --l) {
        const size_t e = 80 + 24 * size_t(l);
        const uint64_t off = u64(b, e), len = u64(b, e + 8);
        const auto sz = texkit::mip_level_size(w, h, l);
        EXPECT_EQ(off % align, 0u) << "level " << l;
        EXPECT_EQ(off, (expect_next + align - 1) / align * align) << "level " << l;
        EXPECT_EQ(len, uint64_t(sz.width) * sz.height * texel * faces) << "level " << l;
        EXPECT_EQ(u64(b, e + 16), len);  // uncompressedByteLength
        expect_next = off + len;
    }
    EXPECT_EQ(expect_next, b.size());
    for (int l = 0; l < levels; ++l)
        idx.emplace_back(u64(b, 80 + 24 * size_t(l)), u64(b, 88 + 24 * size_t(l)));
    return idx;
}

TEST(Ktx2, Rgba8SrgbMipChainStructureAndBytes) {
    const Chain ch = make_chain(37, 21, 4, 3);
    auto file = texkit::encode_ktx2(ch.image(ContainerFormat::RGBA8_SRGB));
    ASSERT_TRUE(file.ok()) << file.error().message;
    const auto idx = check_ktx2(file.value(), ContainerFormat::RGBA8_SRGB, 37, 21, 1, 6);
    ASSERT_EQ(idx.size(), 6u);
    for (int l = 0; l < 6; ++l)
        expect_bytes(file.value(), idx[size_t(l)].first, ch.levels[size_t(l)].cview(),
                     ContainerFormat::RGBA8_SRGB);
}

TEST(Ktx2, EveryFormatHasItsDescriptor) {
    for (ContainerFormat f :
         {ContainerFormat::RGBA8, ContainerFormat::RG8, ContainerFormat::R8,
          ContainerFormat::RGBA16F, ContainerFormat::RGBA32F}) {
        SCOPED_TRACE(std::string(texkit::to_string(f)));
        const int c = texkit::container_channels(f);
        // Values outside [0, 1] and negative ones test the clamp and the float paths.
        Chain ch;
        ch.levels.push_back(random_image(5, 3, c, 7, -0.5f, 1.5f));
        ch.levels.push_back(random_image(2, 1, c, 8, -0.5f, 1.5f));
        ch.levels.push_back(random_image(1, 1, c, 9, -0.5f, 1.5f));
        ContainerImage ci = ch.image(f);
        ci.alpha_premultiplied = c == 4;
        auto file = texkit::encode_ktx2(ci);
        ASSERT_TRUE(file.ok()) << file.error().message;
        const auto idx = check_ktx2(file.value(), f, 5, 3, 1, 3, c == 4);
        for (int l = 0; l < 3; ++l)
            expect_bytes(file.value(), idx[size_t(l)].first, ch.levels[size_t(l)].cview(),
                         f);
    }
}

TEST(Ktx2, CubeStoresSixFacesPerLevelInOrder) {
    std::vector<Chain> faces;
    for (unsigned f = 0; f < 6; ++f) faces.push_back(make_chain(4, 4, 4, 20 + f));
    ContainerImage ci;
    ci.format = ContainerFormat::RGBA16F;
    ci.cube = true;
    for (size_t l = 0; l < faces[0].levels.size(); ++l) {
        ci.levels.emplace_back();
        for (const auto& f : faces) ci.levels.back().push_back(f.levels[l].cview());
    }
    auto file = texkit::encode_ktx2(ci);
    ASSERT_TRUE(file.ok()) << file.error().message;
    const auto idx = check_ktx2(file.value(), ContainerFormat::RGBA16F, 4, 4, 6, 3);
    for (size_t l = 0; l < 3; ++l) {
        const int n = 4 >> l;
        for (size_t f = 0; f < 6; ++f)
            expect_bytes(file.value(), idx[l].first + f * size_t(n * n * 8),
                         faces[f].levels[l].cview(), ContainerFormat::RGBA16F);
    }
}

TEST(Containers, ThreeChannelsGetOpaqueAlpha) {
    texkit::Image rgb = random_image(3, 2, 3, 5);
    ContainerImage ci;
    ci.format = ContainerFormat::RGBA8;
    ci.levels = {{rgb.cview()}};
    auto file = texkit::encode_ktx2(ci);
    ASSERT_TRUE(file.ok());
    const uint64_t off = u64(file.value(), 80);
    for (int i = 0; i < 6; ++i) EXPECT_EQ(file.value()[off + 4 * size_t(i) + 3], 255);
    expect_bytes(file.value(), off, rgb.cview(), ContainerFormat::RGBA8);
}

TEST(Containers, PackTexelsAppendsTightRowsInTheFormat) {
    for (ContainerFormat f :
         {ContainerFormat::RGBA8, ContainerFormat::RG8, ContainerFormat::R8,
          ContainerFormat::RGBA16F, ContainerFormat::RGBA32F}) {
        SCOPED_TRACE(std::string(texkit::to_string(f)));
        const int c = texkit::container_channels(f);
        texkit::Image img = random_image(5, 3, c, 11, -0.25f, 1.25f);
        std::vector<uint8_t> out = {42};  // appended to, not replaced
        ASSERT_TRUE(texkit::pack_texels(img.cview(), f, &out).ok());
        ASSERT_EQ(out.size(), 1 + size_t(5 * 3) * texkit::container_texel_bytes(f));
        EXPECT_EQ(out[0], 42);
        expect_bytes(out, 1, img.cview(), f);
    }
    std::vector<uint8_t> out;
    texkit::Image img = random_image(4, 4, 4, 3);
    EXPECT_FALSE(texkit::pack_texels(img.cview(), ContainerFormat::BC7, &out).ok());
    EXPECT_FALSE(
        texkit::pack_texels(random_image(2, 2, 4, 1).cview(), ContainerFormat::R8, &out)
            .ok());
}

TEST(Containers, RefusesWhatCannotBeStored) {
    texkit::Image five(4, 4, 5), two(4, 4, 2);
    ContainerImage ci;
    ci.format = ContainerFormat::RGBA8;
    ci.levels = {{five.cview()}};
    auto r = texkit::encode_ktx2(ci);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, texkit::ErrorCode::InvalidArgument);
    EXPECT_NE(r.error().message.find("5 channel"), std::string::npos);
    ci.format = ContainerFormat::R8;  // 2 channels into r8
    ci.levels = {{two.cview()}};
    EXPECT_FALSE(texkit::encode_dds(ci).ok());
    // Level 1 of a 4x4 must be 2x2 (floor rule).
    texkit::Image a(4, 4, 4), b(3, 2, 4);
    ci.format = ContainerFormat::RGBA8;
    ci.levels = {{a.cview()}, {b.cview()}};
    EXPECT_FALSE(texkit::encode_ktx2(ci).ok());
    // A cube needs six square faces.
    ci.cube = true;
    ci.levels = {{a.cview()}};
    EXPECT_FALSE(texkit::encode_dds(ci).ok());
}

// DDS_HEADER checks shared by both header styles; returns the data offset.
size_t check_dds_header(const std::vector<uint8_t>& b, int w, int h, int levels, int texel,
                        bool cube) {
    EXPECT_EQ(u32(b, 0), 0x20534444u);                // "DDS "
    EXPECT_EQ(u32(b, 4), 124u);                       // dwSize
    uint32_t flags = 0x1 | 0x2 | 0x4 | 0x8 | 0x1000;  // CAPS HEIGHT WIDTH PITCH PIXELFORMAT
    if (levels > 1) flags |= 0x20000;                 // MIPMAPCOUNT
    EXPECT_EQ(u32(b, 8), flags);
    EXPECT_EQ(u32(b, 12), uint32_t(h));
    EXPECT_EQ(u32(b, 16), uint32_t(w));
    EXPECT_EQ(u32(b, 20), uint32_t(w * texel));  // pitch of an uncompressed format
    EXPECT_EQ(u32(b, 24), 0u);                   // depth
    EXPECT_EQ(u32(b, 28), uint32_t(levels));     // dwMipMapCount
    EXPECT_EQ(u32(b, 76), 32u);                  // DDS_PIXELFORMAT.dwSize
    uint32_t caps = 0x1000;                      // TEXTURE
    if (levels > 1 || cube) caps |= 0x8;         // COMPLEX
    if (levels > 1) caps |= 0x400000;            // MIPMAP
    EXPECT_EQ(u32(b, 108), caps);
    EXPECT_EQ(u32(b, 112), cube ? 0xFE00u : 0u);  // CUBEMAP | all six faces
    const bool dx10 = u32(b, 84) == 0x30315844u;  // "DX10"
    return dx10 ? 148 : 128;
}

TEST(Dds, Dx10HeaderMipsAndCube) {
    const uint32_t dxgi[] = {28, 29, 49, 61, 10, 2};
    for (ContainerFormat f :
         {ContainerFormat::RGBA8, ContainerFormat::RGBA8_SRGB, ContainerFormat::RG8,
          ContainerFormat::R8, ContainerFormat::RGBA16F, ContainerFormat::RGBA32F}) {
        for (bool cube : {false, true}) {
            SCOPED_TRACE(std::string(texkit::to_string(f)) + (cube ? " cube" : ""));
            const int c = texkit::container_channels(f),
                      texel = texkit::container_texel_bytes(f);
            std::vector<Chain> faces;
            for (unsigned k = 0; k < (cube ? 6u : 1u); ++k)
                faces.push_back(make_chain(8, cube ? 8 : 5, c, 40 + k));
            ContainerImage ci;
            ci.format = f;
            ci.cube = cube;
            for (size_t l = 0; l < faces[0].levels.size(); ++l) {
                ci.levels.emplace_back();
                for (const auto& fc : faces)
                    ci.levels.back().push_back(fc.levels[l].cview());
            }
            const int levels = int(ci.levels.size());
            auto file = texkit::encode_dds(ci, DdsHeader::DX10);
            ASSERT_TRUE(file.ok()) << file.error().message;
            const auto& b = file.value();
            size_t at = check_dds_header(b, 8, cube ? 8 : 5, levels, texel, cube);
            ASSERT_EQ(at, 148u);
            EXPECT_EQ(u32(b, 80), 0x4u);  // DDPF_FOURCC
            EXPECT_EQ(u32(b, 128), dxgi[int(f)]);
            EXPECT_EQ(u32(b, 132), 3u);                // TEXTURE2D
            EXPECT_EQ(u32(b, 136), cube ? 0x4u : 0u);  // TEXTURECUBE
            EXPECT_EQ(u32(b, 140), 1u);                // arraySize
            EXPECT_EQ(u32(b, 144), c == 4 ? 1u : 0u);  // alpha mode straight
            // Per face, levels largest first.
            for (const auto& fc : faces)
                for (const auto& l : fc.levels) {
                    expect_bytes(b, at, l.cview(), f);
                    at += size_t(l.width()) * size_t(l.height()) * size_t(texel);
                }
            EXPECT_EQ(at, b.size());
        }
    }
}

TEST(Dds, LegacyPixelFormats) {
    struct Want {
        ContainerFormat f;
        uint32_t flags, fourcc, bits, r, g, b, a;
    };
    const Want wants[] = {
        {ContainerFormat::RGBA8, 0x41, 0, 32, 0xff, 0xff00, 0xff0000, 0xff000000},
        {ContainerFormat::RG8, 0x40, 0, 16, 0xff, 0xff00, 0, 0},
        {ContainerFormat::R8, 0x20000, 0, 8, 0xff, 0, 0, 0},
        {ContainerFormat::RGBA16F, 0x4, 113, 0, 0, 0, 0, 0},
        {ContainerFormat::RGBA32F, 0x4, 116, 0, 0, 0, 0, 0},
    };
    for (const Want& w : wants) {
        SCOPED_TRACE(std::string(texkit::to_string(w.f)));
        const Chain ch = make_chain(6, 3, texkit::container_channels(w.f), 60);
        auto file = texkit::encode_dds(ch.image(w.f), DdsHeader::Legacy);
        ASSERT_TRUE(file.ok());
        const auto& b = file.value();
        const int texel = texkit::container_texel_bytes(w.f);
        size_t at = check_dds_header(b, 6, 3, 3, texel, false);
        ASSERT_EQ(at, 128u);
        EXPECT_EQ(u32(b, 80), w.flags);
        EXPECT_EQ(u32(b, 84), w.fourcc);
        EXPECT_EQ(u32(b, 88), w.bits);
        EXPECT_EQ(u32(b, 92), w.r);
        EXPECT_EQ(u32(b, 96), w.g);
        EXPECT_EQ(u32(b, 100), w.b);
        EXPECT_EQ(u32(b, 104), w.a);
        for (const auto& l : ch.levels) {
            expect_bytes(b, at, l.cview(), w.f);
            at += size_t(l.width()) * size_t(l.height()) * size_t(texel);
        }
        EXPECT_EQ(at, b.size());
    }
    // Auto: legacy where OIIO 2.4 reads it, DX10 where legacy would lose information.
    EXPECT_EQ(texkit::resolve_dds_header(DdsHeader::Auto, ContainerFormat::RGBA8),
              DdsHeader::Legacy);
    EXPECT_EQ(texkit::resolve_dds_header(DdsHeader::Auto, ContainerFormat::RGBA8_SRGB),
              DdsHeader::DX10);
    EXPECT_EQ(texkit::resolve_dds_header(DdsHeader::Auto, ContainerFormat::RGBA16F),
              DdsHeader::DX10);
}

// OIIO 2.4 reads legacy RGBA8 DDS cube maps: level 0 is one n x 6n image (faces
// stacked in +X..-Z order) and every texel must equal what we wrote. It sees all the
// levels, but OIIO 2.4.7 reports the size of cube level l >= 1 as that of level l - 1
// (8x48, 8x48, 4x24, 2x12 for an 8x8 cube; measured), so coarser cube levels are
// checked by the structural tests above, not through OIIO.
TEST(Dds, LegacyCubeReadsBackThroughOiio) {
    texkit_test::TempDir dir;
    std::vector<Chain> faces;
    for (unsigned k = 0; k < 6; ++k) faces.push_back(make_chain(8, 8, 4, 80 + k));
    ContainerImage ci;
    ci.format = ContainerFormat::RGBA8;
    ci.cube = true;
    for (size_t l = 0; l < faces[0].levels.size(); ++l) {
        ci.levels.emplace_back();
        for (const auto& fc : faces) ci.levels.back().push_back(fc.levels[l].cview());
    }
    const std::string path = dir.file("cube.dds");
    ASSERT_TRUE(texkit::write_container(path, ci, DdsHeader::Legacy).ok());
    auto in = OIIO::ImageInput::open(path);
    ASSERT_TRUE(in) << OIIO::geterror();
    EXPECT_TRUE(in->seek_subimage(0, 3));  // four levels: 8, 4, 2, 1
    EXPECT_FALSE(in->seek_subimage(0, 4));
    for (int l = 0; l < 1; ++l) {
        ASSERT_TRUE(in->seek_subimage(0, l)) << "level " << l;
        const OIIO::ImageSpec spec = in->spec();
        const int n = 8 >> l;
        ASSERT_EQ(spec.nchannels, 4);
        ASSERT_EQ(spec.width, n);
        ASSERT_EQ(spec.height, 6 * n);
        std::vector<uint8_t> px(size_t(n) * 6 * size_t(n) * 4);
        ASSERT_TRUE(in->read_image(0, l, 0, 4, OIIO::TypeDesc::UINT8, px.data()));
        for (int f = 0; f < 6; ++f)
            for (int y = 0; y < n; ++y)
                for (int x = 0; x < n; ++x)
                    for (int c = 0; c < 4; ++c) {
                        const float v = faces[size_t(f)].levels[size_t(l)].at(x, y, c);
                        const int want = int(std::lround(std::clamp(v, 0.f, 1.f) * 255.f));
                        ASSERT_EQ(int(px[((size_t(f) * n + y) * n + x) * 4 + c]), want)
                            << "level " << l << " face " << f << " x " << x << " y " << y;
                    }
    }
}

}  // namespace
