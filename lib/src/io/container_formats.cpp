// The format table, texel packing and validation shared by the KTX2 and DDS writers
// (texkit/io/containers.h), and write_container.
#include <Imath/half.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>

#include "texkit/io/containers.h"
#include "texkit/mip/mipmap.h"
#include "core/util.h"

namespace texkit {
namespace {

struct FormatRow {
    ContainerFormat format;
    const char* name;
    int channels, bytes;
    uint32_t vk, dxgi;
};
// Vulkan VkFormat and DXGI_FORMAT enumerant values (vulkan_core.h, dxgiformat.h).
constexpr FormatRow kFormats[] = {
    {ContainerFormat::RGBA8, "rgba8", 4, 4, 37, 28},
    {ContainerFormat::RGBA8_SRGB, "rgba8-srgb", 4, 4, 43, 29},
    {ContainerFormat::RG8, "rg8", 2, 2, 16, 49},
    {ContainerFormat::R8, "r8", 1, 1, 9, 61},
    {ContainerFormat::RGBA16F, "rgba16f", 4, 8, 97, 10},
    {ContainerFormat::RGBA32F, "rgba32f", 4, 16, 109, 2},
};

const FormatRow& row_of(ContainerFormat f) {
    for (const auto& r : kFormats)
        if (r.format == f) return r;
    return kFormats[0];
}

uint8_t unorm8(float v) {
    if (!(v > 0.f)) return 0;  // also NaN
    if (v >= 1.f) return 255;
    return uint8_t(std::lrint(v * 255.f));
}

}  // namespace

std::optional<ContainerFormat> parse_container_format(std::string_view name) {
    const std::string n = detail::lower(name);
    for (const auto& r : kFormats)
        if (n == r.name) return r.format;
    return std::nullopt;
}

std::string_view to_string(ContainerFormat format) {
    return row_of(format).name;
}

std::string container_format_names() {
    std::string s;
    for (const auto& r : kFormats) {
        if (!s.empty()) s += '|';
        s += r.name;
    }
    return s;
}

int container_channels(ContainerFormat format) {
    return row_of(format).channels;
}
int container_texel_bytes(ContainerFormat format) {
    return row_of(format).bytes;
}
bool container_is_srgb(ContainerFormat format) {
    return format == ContainerFormat::RGBA8_SRGB;
}
bool container_is_float(ContainerFormat format) {
    return format == ContainerFormat::RGBA16F || format == ContainerFormat::RGBA32F;
}
uint32_t vk_format_of(ContainerFormat format) {
    return row_of(format).vk;
}
uint32_t dxgi_format_of(ContainerFormat format) {
    return row_of(format).dxgi;
}

std::optional<ContainerKind> container_kind_for_path(std::string_view path) {
    if (detail::ends_with_ci(path, ".ktx2")) return ContainerKind::KTX2;
    if (detail::ends_with_ci(path, ".dds")) return ContainerKind::DDS;
    return std::nullopt;
}

std::optional<DdsHeader> parse_dds_header(std::string_view name) {
    const std::string n = detail::lower(name);
    if (n == "auto") return DdsHeader::Auto;
    if (n == "dx10") return DdsHeader::DX10;
    if (n == "legacy") return DdsHeader::Legacy;
    return std::nullopt;
}

std::string_view to_string(DdsHeader header) {
    switch (header) {
    case DdsHeader::Auto: return "auto";
    case DdsHeader::DX10: return "dx10";
    case DdsHeader::Legacy: return "legacy";
    }
    return "auto";
}

DdsHeader resolve_dds_header(DdsHeader header, ContainerFormat format) {
    if (header != DdsHeader::Auto) return header;
    return (format == ContainerFormat::RGBA8 || format == ContainerFormat::RG8 ||
            format == ContainerFormat::R8)
               ? DdsHeader::Legacy
               : DdsHeader::DX10;
}

Status check_container_channels(int channels, ContainerFormat format) {
    const int n = container_channels(format);
    if (channels == n || (n == 4 && channels >= 1 && channels <= 3)) return {};
    return {ErrorCode::InvalidArgument,
            std::to_string(channels) + (channels == 1 ? " channel" : " channels") +
                " cannot be stored as " + std::string(to_string(format)) + " (" +
                std::to_string(n) + " channels; " +
                (channels > n ? "choose a wider --format or fewer channels"
                              : "use a format with as many channels") +
                ")"};
}

ContainerFormat default_container_format(int channels, PixelType type, bool srgb) {
    if (type == PixelType::Half) return ContainerFormat::RGBA16F;
    if (type == PixelType::Float) return ContainerFormat::RGBA32F;
    if (channels == 1) return ContainerFormat::R8;
    if (channels == 2) return ContainerFormat::RG8;
    return srgb ? ContainerFormat::RGBA8_SRGB : ContainerFormat::RGBA8;
}

Status pack_texels(ConstImageView image, ContainerFormat format,
                   std::vector<uint8_t>* out) {
    if (Status s = check_container_channels(image.channels, format); !s) return s;
    const int C = image.channels, N = container_channels(format);
    const int B = container_texel_bytes(format);
    const size_t start = out->size();
    out->resize(start + image.pixel_count() * size_t(B));
    uint8_t* dst = out->data() + start;
    float px[4];
    for (int y = 0; y < image.height; ++y) {
        const float* r = image.row(y);
        for (int x = 0; x < image.width; ++x, dst += B) {
            const float* p = r + size_t(x) * size_t(C);
            // Channel mapping (texkit/io/containers.h).
            if (C == N) {
                std::copy(p, p + N, px);
            } else if (C == 3) {
                px[0] = p[0], px[1] = p[1], px[2] = p[2], px[3] = 1.f;
            } else {  // grey or grey + alpha into RGBA
                px[0] = px[1] = px[2] = p[0];
                px[3] = C == 2 ? p[1] : 1.f;
            }
            switch (format) {
            case ContainerFormat::RGBA8:
            case ContainerFormat::RGBA8_SRGB:
            case ContainerFormat::RG8:
            case ContainerFormat::R8:
                for (int c = 0; c < N; ++c) dst[c] = unorm8(px[c]);
                break;
            case ContainerFormat::RGBA16F:
                for (int c = 0; c < 4; ++c) {
                    const uint16_t h = Imath::half(px[c]).bits();
                    dst[2 * c] = uint8_t(h & 0xff);  // little-endian
                    dst[2 * c + 1] = uint8_t(h >> 8);
                }
                break;
            case ContainerFormat::RGBA32F:
                for (int c = 0; c < 4; ++c) {
                    uint32_t u;
                    std::memcpy(&u, &px[c], 4);
                    for (int k = 0; k < 4; ++k) dst[4 * c + k] = uint8_t(u >> (8 * k));
                }
                break;
            }
        }
    }
    return {};
}

Status validate_container(const ContainerImage& image) {
    auto bad = [](const std::string& m) { return Status(ErrorCode::InvalidArgument, m); };
    if (image.levels.empty() || image.levels[0].empty()) return bad("no image to store");
    const int faces = image.cube ? 6 : 1;
    const ConstImageView& base = image.levels[0][0];
    if (base.empty()) return bad("empty image");
    if (image.cube && base.width != base.height)
        return bad("cube faces must be square, got " + std::to_string(base.width) + "x" +
                   std::to_string(base.height));
    if (int(image.levels.size()) > mip_level_count(base.width, base.height))
        return bad("more levels than the floor rule allows");
    for (size_t l = 0; l < image.levels.size(); ++l) {
        if (int(image.levels[l].size()) != faces)
            return bad("level " + std::to_string(l) + " has " +
                       std::to_string(image.levels[l].size()) + " faces, expected " +
                       std::to_string(faces));
        const LevelSize sz = mip_level_size(base.width, base.height, int(l));
        for (const ConstImageView& v : image.levels[l]) {
            if (v.width != sz.width || v.height != sz.height)
                return bad("level " + std::to_string(l) + " is " + std::to_string(v.width) +
                           "x" + std::to_string(v.height) + ", the floor rule gives " +
                           std::to_string(sz.width) + "x" + std::to_string(sz.height));
            if (v.channels != base.channels) return bad("levels differ in channel count");
        }
    }
    return check_container_channels(base.channels, image.format);
}

Status write_container(const std::string& path, const ContainerImage& image,
                       DdsHeader dds_header) {
    const auto kind = container_kind_for_path(path);
    if (!kind)
        return {ErrorCode::InvalidArgument, path + ": not a .ktx2 or .dds file name"};
    if (Status s = check_output_path(path); !s) return s;
    auto bytes =
        *kind == ContainerKind::KTX2 ? encode_ktx2(image) : encode_dds(image, dds_header);
    if (!bytes) return bytes.status();
    AtomicFile file(path);
    {
        std::ofstream f(file.temp_path(), std::ios::binary | std::ios::trunc);
        if (!f) return {ErrorCode::OutputError, path + ": cannot create the file"};
        f.write(reinterpret_cast<const char*>(bytes->data()),
                std::streamsize(bytes->size()));
        f.flush();
        if (!f) return {ErrorCode::OutputError, path + ": write failed (disk full?)"};
    }
    return file.commit();
}

}  // namespace texkit
