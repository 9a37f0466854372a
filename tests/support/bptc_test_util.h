// Helpers for the BC7 / BC6H block tests: a bit packer written apart from the library's
// (so that hand-built spec vectors do not share its code), a minimal DX10 DDS writer so
// that OpenImageIO's DDS reader can decode our blocks independently, and a
// deterministic random source.
#pragma once

#include <OpenImageIO/imageio.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

namespace bptc_test {

// Appends fields LSB first to a 16-byte block.
struct Packer {
    uint8_t b[16] = {};
    int pos = 0;
    Packer& put(uint64_t v, int n) {
        for (int k = 0; k < n; ++k, ++pos)
            if ((v >> k) & 1) b[pos / 8] = uint8_t(b[pos / 8] | (1 << (pos % 8)));
        return *this;
    }
};

struct Rng {  // splitmix64
    uint64_t s;
    explicit Rng(uint64_t seed) : s(seed) {}
    uint64_t next() {
        uint64_t z = (s += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }
};

// Writes `blocks` (16 bytes each, bw x bh blocks, row-major) as a DX10 DDS of DXGI
// format `dxgi` (95 BC6H_UF16, 96 BC6H_SF16, 98 BC7_UNORM).
inline bool write_dds(const std::string& path, int dxgi, int bw, int bh,
                      const std::vector<uint8_t>& blocks) {
    uint32_t h[31] = {};
    h[0] = 124;                                 // dwSize
    h[1] = 0x1 | 0x2 | 0x4 | 0x1000 | 0x80000;  // CAPS HEIGHT WIDTH PIXELFORMAT LINEARSIZE
    h[2] = uint32_t(bh * 4), h[3] = uint32_t(bw * 4);
    h[4] = uint32_t(blocks.size());  // linear size
    h[6] = 1;                        // mip count
    h[18] = 32, h[19] = 0x4;         // pixel format: size, DDPF_FOURCC
    std::memcpy(&h[20], "DX10", 4);
    h[26] = 0x1000;                                         // DDSCAPS_TEXTURE
    const uint32_t dx10[5] = {uint32_t(dxgi), 3, 0, 1, 0};  // TEXTURE2D, array size 1
    FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) return false;
    bool ok = std::fwrite("DDS ", 1, 4, f) == 4 && std::fwrite(h, 4, 31, f) == 31 &&
              std::fwrite(dx10, 4, 5, f) == 5 &&
              std::fwrite(blocks.data(), 1, blocks.size(), f) == blocks.size();
    return std::fclose(f) == 0 && ok;
}

// Reads a DDS through OpenImageIO as `type` (all channels); empty on failure.
template <typename T>
std::vector<T> oiio_read(const std::string& path, OIIO::TypeDesc type, int* channels) {
    auto in = OIIO::ImageInput::open(path);
    if (!in) return {};
    const OIIO::ImageSpec& spec = in->spec();
    std::vector<T> px(size_t(spec.width) * spec.height * spec.nchannels);
    if (!in->read_image(0, 0, 0, spec.nchannels, type, px.data())) return {};
    *channels = spec.nchannels;
    return px;
}

inline std::string temp_path(const std::string& name) {
    return (std::filesystem::temp_directory_path() /
            ("texkit_bptc_" + std::to_string(::getpid()) + "_" + name))
        .string();
}

}  // namespace bptc_test
