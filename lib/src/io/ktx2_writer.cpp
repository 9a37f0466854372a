// encode_ktx2: a KTX 2.0 file (Khronos KTX File Format Specification 2.0) with one
// basic Data Format Descriptor block (Khronos Data Format Specification 1.3).
//
// File layout (all integers little-endian):
//   0   identifier  AB 4B 54 58 20 32 30 BB 0D 0A 1A 0A  ("«KTX 20»\r\n\x1A\n")
//   12  header      vkFormat typeSize pixelWidth pixelHeight pixelDepth(0) layerCount(0)
//                   faceCount(1|6) levelCount supercompressionScheme        9 x u32
//                   (0 none, 2 Zstandard; typeSize is 1 for block formats)
//   48  index       dfdByteOffset dfdByteLength kvdByteOffset kvdByteLength (u32)
//                   sgdByteOffset sgdByteLength (u64, both 0: Zstandard has no
//                   global data)
//   80  level index levelCount x {byteOffset, byteLength, uncompressedByteLength} u64,
//                   level 0 (the largest) first
//   ..  DFD         dfdTotalSize (u32, counts itself) + one basic descriptor block
//   ..  KVD         entries {u32 keyAndValueByteLength, key NUL, value NUL} sorted by
//                   key, each padded with zeros to a multiple of 4 (padding not counted)
//   ..  level data  smallest level first (mip padding before each level to a multiple
//                   of lcm(texel or block size, 4); none when supercompressed); a
//                   level holds its faces in order; with Zstandard each level (all its
//                   faces) is one zstd frame, byteLength its size and
//                   uncompressedByteLength the size before compression.
// Block formats' DFD (Khronos Data Format 1.3 section 5.6 and the BCn chapter):
// colour model BC1A 128, BC3 130, BC4 131, BC5 132, BC6H 133, BC7 134;
// texelBlockDimension 3, 3 (4x4); bytesPlane0 the block size; one sample per
// independent part of the block: BC1 colour (channel 0; 1 "alpha present" for bc1a),
// BC3 alpha (15) then colour (0), BC4 data (0), BC5 red (0) then green (1), BC6H and
// BC7 colour (0); each sample's sampleLower/Upper 0 / 0xFFFFFFFF, or for BC6H -1.0f
// (signed; 0 unsigned) / 1.0f with the float (and signed) qualifiers. ASTC: colour
// model ASTC 162, texelBlockDimension W - 1, H - 1, bytesPlane0 16, one sample of 128
// bits (channel 0, ASTC data); the -hdr formats float + signed, -1.0f / 1.0f.
#include <zstd.h>

#include <cstring>
#include <numeric>

#include "texkit/io/containers.h"
#include "texkit/jobs/texture.h"
#include "texkit/version.h"

namespace texkit {
namespace {

// Khronos Data Format Specification 1.3 constants (khr_df.h).
constexpr uint32_t kDfVersion13 = 2;            // KHR_DF_VERSIONNUMBER_1_3
constexpr uint8_t kModelRgbsda = 1;             // KHR_DF_MODEL_RGBSDA
constexpr uint8_t kPrimariesBt709 = 1;          // KHR_DF_PRIMARIES_BT709
constexpr uint8_t kTransferLinear = 1;          // KHR_DF_TRANSFER_LINEAR
constexpr uint8_t kTransferSrgb = 2;            // KHR_DF_TRANSFER_SRGB
constexpr uint8_t kFlagAlphaPremultiplied = 1;  // KHR_DF_FLAG_ALPHA_PREMULTIPLIED
constexpr uint8_t kChannelAlpha = 15;           // KHR_DF_CHANNEL_RGBSDA_ALPHA
// Sample qualifier bits, stored above the 4-bit channel id in the channelType byte.
constexpr uint8_t kQualifierLinear = 0x10;  // KHR_DF_SAMPLE_DATATYPE_LINEAR
constexpr uint8_t kQualifierSigned = 0x40;  // KHR_DF_SAMPLE_DATATYPE_SIGNED
constexpr uint8_t kQualifierFloat = 0x80;   // KHR_DF_SAMPLE_DATATYPE_FLOAT

class Bytes {
public:
    void u8(uint8_t v) { m_b.push_back(v); }
    void u32(uint32_t v) {
        for (int k = 0; k < 4; ++k) m_b.push_back(uint8_t(v >> (8 * k)));
    }
    void u64(uint64_t v) {
        for (int k = 0; k < 8; ++k) m_b.push_back(uint8_t(v >> (8 * k)));
    }
    void str0(const std::string& s) {
        m_b.insert(m_b.end(), s.begin(), s.end());
        m_b.push_back(0);
    }
    void pad_to(size_t multiple) {
        while (m_b.size() % multiple) m_b.push_back(0);
    }
    void put_u32(size_t at, uint32_t v) {
        for (int k = 0; k < 4; ++k) m_b[at + size_t(k)] = uint8_t(v >> (8 * k));
    }
    void put_u64(size_t at, uint64_t v) {
        for (int k = 0; k < 8; ++k) m_b[at + size_t(k)] = uint8_t(v >> (8 * k));
    }
    size_t size() const { return m_b.size(); }
    std::vector<uint8_t>& data() { return m_b; }

private:
    std::vector<uint8_t> m_b;
};

constexpr uint32_t kSupercompressionZstd = 2;

struct BlockSample {
    uint8_t channel;
    uint32_t bit_offset, bits;
};

// The samples of a block format's basic descriptor (see the file comment).
std::vector<BlockSample> block_samples(compress::BlockFormat f) {
    using compress::BlockFormat;
    switch (f) {
    case BlockFormat::BC1: return {{0, 0, 64}};
    case BlockFormat::BC1A: return {{1, 0, 64}};
    case BlockFormat::BC3: return {{kChannelAlpha, 0, 64}, {0, 64, 64}};
    case BlockFormat::BC4: return {{0, 0, 64}};
    case BlockFormat::BC5: return {{0, 0, 64}, {1, 64, 64}};
    default: return {{0, 0, 128}};  // BC6H, BC7
    }
}

uint8_t block_color_model(compress::BlockFormat f) {
    using compress::BlockFormat;
    switch (f) {
    case BlockFormat::BC1:
    case BlockFormat::BC1A: return 128;  // KHR_DF_MODEL_BC1A
    case BlockFormat::BC3: return 130;   // KHR_DF_MODEL_BC3
    case BlockFormat::BC4: return 131;   // KHR_DF_MODEL_BC4
    case BlockFormat::BC5: return 132;   // KHR_DF_MODEL_BC5
    case BlockFormat::BC6H:
    case BlockFormat::BC6H_SF: return 133;  // KHR_DF_MODEL_BC6H
    case BlockFormat::BC7: return 134;      // KHR_DF_MODEL_BC7
    default: break;
    }
    return compress::block_is_astc(f) ? 162 : 128;  // KHR_DF_MODEL_ASTC
}

void write_block_dfd(Bytes& b, ContainerFormat format, compress::BlockFormat f,
                     bool premultiplied) {
    const std::vector<BlockSample> samples = block_samples(f);
    const bool flt = compress::block_is_float(f);
    // Float blocks are signed for BC6H_SF and ASTC HDR (KTX-Software's dfd.c does so).
    const bool sgn =
        f == compress::BlockFormat::BC6H_SF || (flt && compress::block_is_astc(f));
    const uint32_t block_size = 24 + 16 * uint32_t(samples.size());
    b.u32(4 + block_size);  // dfdTotalSize
    b.u32(0);               // vendorId 0 | descriptorType 0
    b.u32(kDfVersion13 | (block_size << 16));
    b.u8(block_color_model(f));
    b.u8(kPrimariesBt709);
    b.u8(container_is_srgb(format) ? kTransferSrgb : kTransferLinear);
    b.u8(premultiplied ? kFlagAlphaPremultiplied : 0);
    // texelBlockDimension0..3 (size - 1): 4x4x1x1 for BCn, W x H x 1 x 1 for ASTC
    b.u8(uint8_t(compress::block_width(f) - 1)),
        b.u8(uint8_t(compress::block_height(f) - 1));
    b.u8(0), b.u8(0);
    b.u8(uint8_t(compress::block_bytes(f)));  // bytesPlane0
    for (int k = 1; k < 8; ++k) b.u8(0);
    for (const BlockSample& s : samples) {
        uint8_t type = s.channel;
        if (flt) type |= kQualifierFloat;
        if (sgn) type |= kQualifierSigned;
        b.u32(s.bit_offset | ((s.bits - 1) << 16) | (uint32_t(type) << 24));
        b.u32(0);  // samplePosition0..3
        b.u32(flt ? (sgn ? 0xBF800000u : 0u) : 0u);
        b.u32(flt ? 0x3F800000u : 0xFFFFFFFFu);
    }
}

// The basic descriptor block for `format`, preceded by dfdTotalSize.
void write_dfd(Bytes& b, ContainerFormat format, bool premultiplied) {
    if (auto bf = container_block_format(format))
        return write_block_dfd(b, format, *bf, premultiplied);
    const int n = container_channels(format);
    const int texel = container_texel_bytes(format);
    const int bits = texel * 8 / n;  // bits per channel: 8, 16 or 32
    const bool flt = container_is_float(format);
    const bool srgb = container_is_srgb(format);
    const uint32_t block_size = 24 + 16 * uint32_t(n);
    b.u32(4 + block_size);  // dfdTotalSize
    b.u32(0);               // vendorId 0 (Khronos, 17 bits) | descriptorType 0 << 17
    b.u32(kDfVersion13 | (block_size << 16));
    b.u8(kModelRgbsda);
    b.u8(kPrimariesBt709);
    b.u8(srgb ? kTransferSrgb : kTransferLinear);
    b.u8(premultiplied ? kFlagAlphaPremultiplied : 0);
    for (int k = 0; k < 4; ++k) b.u8(0);  // texelBlockDimension0..3 (size - 1): 1x1x1x1
    b.u8(uint8_t(texel));                 // bytesPlane0
    for (int k = 1; k < 8; ++k) b.u8(0);  // bytesPlane1..7
    for (int c = 0; c < n; ++c) {
        // Channel ids R=0 G=1 B=2; the fourth channel of RGBA is alpha (15).
        uint8_t type = uint8_t(c == 3 ? kChannelAlpha : c);
        if (flt) type |= kQualifierFloat | kQualifierSigned;
        if (srgb && c == 3) type |= kQualifierLinear;  // alpha is never sRGB-encoded
        const uint32_t bit_offset = uint32_t(c * bits);
        b.u32(bit_offset | (uint32_t(bits - 1) << 16) | (uint32_t(type) << 24));
        b.u32(0);  // samplePosition0..3: the texel's origin
        // sampleLower / sampleUpper: the integer range of UNORM, or -1.0f / 1.0f as
        // IEEE float bit patterns for float samples (the spec's convention).
        b.u32(flt ? 0xBF800000u : 0u);
        b.u32(flt ? 0x3F800000u : (1u << bits) - 1u);
    }
}

void write_kv(Bytes& b, const std::string& key, const std::string& value) {
    b.u32(uint32_t(key.size() + 1 + value.size() + 1));
    b.str0(key);
    b.str0(value);
    b.pad_to(4);
}

// The identifier, the header and the index (offsets filled in), the DFD and the
// key/value data. Returns the offset of the level index (3 x u64 per level).
size_t write_ktx2_head(Bytes& b, const ContainerImage& image, bool zstd) {
    const ContainerFormat f = image.format;
    const ConstImageView& base = image.levels[0][0];
    const int texel = container_texel_bytes(f);
    const int channel_bits =
        container_is_compressed(f) ? 8 : texel * 8 / container_channels(f);
    static const uint8_t kIdentifier[12] = {0xAB, 0x4B, 0x54, 0x58, 0x20, 0x32,
                                            0x30, 0xBB, 0x0D, 0x0A, 0x1A, 0x0A};
    for (uint8_t v : kIdentifier) b.u8(v);
    b.u32(vk_format_of(f));
    b.u32(uint32_t(channel_bits / 8));  // typeSize: size of the data type in bytes
    b.u32(uint32_t(base.width));
    b.u32(uint32_t(base.height));
    b.u32(0);  // pixelDepth: 2D
    b.u32(0);  // layerCount: not an array
    b.u32(uint32_t(image.cube ? 6 : 1));
    b.u32(uint32_t(image.levels.size()));
    b.u32(zstd ? kSupercompressionZstd : 0);  // supercompressionScheme
    const size_t index_at = b.size();
    for (int k = 0; k < 4; ++k) b.u32(0);  // dfd/kvd offsets and lengths, filled below
    b.u64(0);                              // sgdByteOffset
    b.u64(0);                              // sgdByteLength
    const size_t level_index_at = b.size();
    for (size_t l = 0; l < image.levels.size(); ++l)
        for (int k = 0; k < 3; ++k) b.u64(0);

    const size_t dfd_at = b.size();
    write_dfd(b, f, image.alpha_premultiplied);
    const size_t dfd_len = b.size() - dfd_at;

    const size_t kvd_at = b.size();
    // Keys sorted by their UTF-8 bytes: "KTXorientation" < "KTXwriter".
    // "rd": s increases to the right, t downward (row 0 is the top row).
    write_kv(b, "KTXorientation", "rd");
    write_kv(b, "KTXwriter", std::string("texkit ") + version());
    const size_t kvd_len = b.size() - kvd_at;

    b.put_u32(index_at, uint32_t(dfd_at));
    b.put_u32(index_at + 4, uint32_t(dfd_len));
    b.put_u32(index_at + 8, uint32_t(kvd_at));
    b.put_u32(index_at + 12, uint32_t(kvd_len));
    return level_index_at;
}

// Appends the level data, smallest first, and fills the level index. Each level starts
// on a multiple of lcm(texel, 4) (1 when supercompressed: the KTX2 specification's
// requiredAlignment). Uncompressed levels are packed straight into the file's bytes,
// reserved to the exact size up front (growing would hold two copies); zstd levels are
// packed, then compressed.
Status write_ktx2_levels(Bytes& b, const ContainerImage& image, bool zstd,
                         size_t level_index_at, const Executor& exec) {
    const int levels = int(image.levels.size());
    const int faces = image.cube ? 6 : 1;
    const size_t align =
        zstd ? 1 : size_t(std::lcm(container_texel_bytes(image.format), 4));
    if (!zstd) {
        size_t total = b.size();
        for (int l = 0; l < levels; ++l)
            total += align + size_t(faces) *
                                 container_level_bytes(image.format,
                                                       image.levels[size_t(l)][0].width,
                                                       image.levels[size_t(l)][0].height);
        b.data().reserve(total);
    }
    std::vector<uint8_t> raw, packed;
    for (int l = levels - 1; l >= 0; --l) {
        b.pad_to(align);
        raw.clear();
        const size_t at = b.size();
        std::vector<uint8_t>* dst = zstd ? &raw : &b.data();
        for (int face = 0; face < faces; ++face)
            if (Status s = pack_level(image, size_t(l), size_t(face), exec, dst); !s)
                return s;
        const size_t raw_size = zstd ? raw.size() : b.size() - at;
        if (zstd) {
            packed.resize(ZSTD_compressBound(raw.size()));
            const size_t n = ZSTD_compress(packed.data(), packed.size(), raw.data(),
                                           raw.size(), image.zstd_level);
            if (ZSTD_isError(n))
                return Error{ErrorCode::Internal,
                             std::string("zstd: ") + ZSTD_getErrorName(n)};
            b.data().insert(b.data().end(), packed.begin(), packed.begin() + long(n));
        }
        const size_t entry = level_index_at + size_t(l) * 24;
        b.put_u64(entry, at);
        b.put_u64(entry + 8, b.size() - at);
        b.put_u64(entry + 16, raw_size);  // uncompressedByteLength
    }
    return {};
}

}  // namespace

Result<std::vector<uint8_t>> encode_ktx2(const ContainerImage& image) {
    if (Status s = validate_container(image); !s) return s;
    if (image.zstd_level < 0 || image.zstd_level > ZSTD_maxCLevel())
        return Error{ErrorCode::InvalidArgument,
                     "zstd level " + std::to_string(image.zstd_level) + " is outside 0.." +
                         std::to_string(ZSTD_maxCLevel())};
    const bool zstd = image.zstd_level > 0;
    Executor serial(1);
    const Executor& exec = image.exec ? *image.exec : serial;
    Bytes b;
    const size_t level_index_at = write_ktx2_head(b, image, zstd);
    if (Status s = write_ktx2_levels(b, image, zstd, level_index_at, exec); !s) return s;
    return std::move(b.data());
}

}  // namespace texkit
