// Private: OpenEXR files texkit writes and reads back whole (rip-maps, summed-area
// tables, lat-long maps, the non-zip mip chains), through OpenEXR's Core C API
// (openexr.h) only: libtexkit does not link OpenEXR's C++ library (libOpenEXR, Iex,
// IlmThread), which cost every process its load. The Core API does the container and
// every codec (exr_encoding_run / exr_decoding_run, compress and decompress only); the
// layout of a chunk's samples (per line, each channel's run in name order, little
// endian) is packed and unpacked here, as exr_reader.cpp does for input: OpenEXR
// 3.1's own interleaving routines put a 3- or 4-channel chunk's channels in the wrong
// order.
#pragma once

#include <OpenEXR/openexr.h>

#include <cstdint>
#include <string>
#include <vector>

#include "texkit/core/exec.h"
#include "texkit/core/result.h"

namespace texkit::detail {

// An open OpenEXR file being written: the header is set up by `open` and the
// attribute setters, fixed by write_header, then the chunks are written and `finish`
// writes the chunk offset table. Single part, flat, every channel of one type.
class ExrCoreWriter {
public:
    struct Layout {
        int width = 0, height = 0;
        bool tiled = false;
        int tile_w = 64, tile_h = 64;
        exr_tile_level_mode_t levels = EXR_TILE_ONE_LEVEL;  // tiled only; ROUND_DOWN
        exr_lineorder_t order = EXR_LINEORDER_INCREASING_Y;
        exr_compression_t compression = EXR_COMPRESSION_ZIP;
        exr_pixel_type_t type = EXR_PIXEL_HALF;
    };

    ExrCoreWriter() = default;
    ExrCoreWriter(const ExrCoreWriter&) = delete;
    ExrCoreWriter& operator=(const ExrCoreWriter&) = delete;
    ~ExrCoreWriter();  // an unfinished file is closed as is (its AtomicFile removes it)

    // Creates `file` (a temporary path); `shown` names the file in errors. `names` in
    // the caller's channel order (the file stores them sorted; pLinear 0, as the C++
    // API's Channel() writes it).
    Status open(const std::string& file, const std::string& shown, const Layout& layout,
                const std::vector<std::string>& names);
    Status set_string(const char* name, const std::string& value);
    Status set_int(const char* name, int value);
    Status set_envmap(exr_envmap_t value);
    Status write_header();

    const Layout& layout() const { return m_layout; }
    int channels() const { return int(m_order.size()); }
    // Stored channel k is the caller's channel order()[k].
    const std::vector<int>& order() const { return m_order; }
    size_t sample_bytes() const { return m_layout.type == EXR_PIXEL_HALF ? 2 : 4; }
    int levels_x() const { return m_levels_x; }
    int levels_y() const { return m_levels_y; }
    int scanlines_per_chunk() const { return m_lines_per_chunk; }
    // Level (lx, ly)'s size (after write_header; tiled files), false when none.
    bool level_size(int lx, int ly, int* w, int* h) const;

    // Compresses one chunk's raw samples (pack_rows' layout) with the file's codec:
    // thread-safe (chunks of one file compress in parallel). The stored bytes in *out,
    // or an OutputError.
    Status encode_tile(int tx, int ty, int lx, int ly, const std::vector<uint8_t>& raw,
                       std::vector<uint8_t>* out) const;
    Status encode_scanlines(int y, const std::vector<uint8_t>& raw,
                            std::vector<uint8_t>* out) const;
    // Writes stored bytes (not thread-safe: one writer at a time, in any order for
    // RANDOM_Y tiles, increasing y for scanline files).
    Status write_tile(int tx, int ty, int lx, int ly, const std::vector<uint8_t>& bytes);
    Status write_scanlines(int y, const std::vector<uint8_t>& bytes);
    Status finish();

    const std::string& shown() const { return m_shown; }

private:
    Status encode(const exr_chunk_info_t& ci, exr_result_t rv,
                  const std::vector<uint8_t>& raw, std::vector<uint8_t>* out) const;
    Status failed(const char* what) const;

    exr_context_t m_ctx = nullptr;
    Layout m_layout;
    std::string m_shown, m_error;
    std::vector<int> m_order;
    int m_levels_x = 1, m_levels_y = 1, m_lines_per_chunk = 1;
};

// Rows of interleaved samples (src: `width` pixels of `channels` values a row,
// `stride` values between rows) as one chunk's raw layout: per line, the stored
// channels' runs (order as ExrCoreWriter::order()), each sample as half (round to
// nearest even), float or uint32 (sizeof(T) == 4 sources only for float/uint).
void pack_rows(const float* src, size_t stride, int width, int height,
               const std::vector<int>& order, exr_pixel_type_t type,
               std::vector<uint8_t>* raw);
void pack_rows(const uint32_t* src, size_t stride, int width, int height,
               const std::vector<int>& order, std::vector<uint8_t>* raw);

// A whole level (tiled files; lx, ly the level) or the whole image (scanline files)
// of interleaved floats written chunk by chunk: packed and compressed in parallel on
// exec (bytes identical for any thread count), written in order. Cost: one pass plus
// the codec.
Status write_level(ExrCoreWriter& w, const float* src, size_t stride, int width, int height,
                   int lx, int ly, const Executor& exec);
// Scanline files of uint32 samples (summed-area tables).
Status write_uint_image(ExrCoreWriter& w, const uint32_t* src, int width, int height,
                        const Executor& exec);

// True when the file starts with OpenEXR's magic number (a cheap test before opening).
bool has_exr_magic(const std::string& path);

// An OpenEXR file opened for reading its header and whole levels.
class ExrCoreReader {
public:
    ExrCoreReader() = default;
    ExrCoreReader(const ExrCoreReader&) = delete;
    ExrCoreReader& operator=(const ExrCoreReader&) = delete;
    ~ExrCoreReader();

    // False (with error() set) when the file is not an OpenEXR the Core API opens.
    bool open(const std::string& path);
    const std::string& error() const { return m_error; }
    exr_const_context_t ctx() const { return m_ctx; }

    bool tiled() const;
    // Tile level mode and rounding (tiled files only; false otherwise).
    bool tile_mode(exr_tile_level_mode_t* mode, exr_tile_round_mode_t* round) const;
    int levels_x() const;  // 1 for scanline files
    int levels_y() const;
    bool level_size(int lx, int ly, int* w, int* h) const;  // the data window for 0, 0
    // File channels in file (sorted) order, with their types.
    std::vector<std::string> channel_names() const;
    exr_pixel_type_t channel_type(const std::string& name) const;  // or LAST_TYPE
    const char* string_attr(const char* name) const;               // null when absent
    bool int_attr(const char* name, int* v) const;

    // Level (lx, ly) (the whole image for scanline files) into dst: `names` channels
    // interleaved in that order, w * h * names.size() values; half and float as float,
    // uint as float(v) (float dst) or exactly (uint32 dst). Chunks decode in parallel
    // on exec. False with error() naming the chunk.
    bool read_level(int lx, int ly, const std::vector<std::string>& names, float* dst,
                    const Executor& exec);
    bool read_level(int lx, int ly, const std::vector<std::string>& names, uint32_t* dst,
                    const Executor& exec);

private:
    template <class T>
    bool read_level_as(int lx, int ly, const std::vector<std::string>& names, T* dst,
                       const Executor& exec);

    exr_context_t m_ctx = nullptr;
    std::string m_error;
};

}  // namespace texkit::detail
