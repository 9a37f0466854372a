// Private: the deflate codec stage of the tiled writers (exr_mip_writer.cpp,
// tiff_tile_writer.cpp) and of the OpenEXR reader's ZIP chunks (exr_reader.cpp). Each
// function packs one tile (one chunk) independently, so the tiles of a tile row are packed
// in parallel on the Executor and the bytes depend only on the tile's pixels and the level:
// identical for any thread count.
//
// Deflate itself is libdeflate's (Debian libdeflate-dev): whole-buffer compression,
// 2-3x zlib's speed at equal level and a similar ratio. The stream format is zlib's
// (RFC 1950), what OpenEXR's ZIP and TIFF's Adobe Deflate both store, so any reader
// decodes it with plain zlib. The predictors below are hand-written because no library
// exposes them on their own: OpenEXR keeps its ZIP preprocessing internal, libtiff
// applies its predictor only inside TIFFWriteEncodedTile.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace texkit::detail {

// libdeflate's level (1..12) used for "zip". Measured on 4096^2 RGBA noise+checker
// (docs/performance.md): level 3 takes 17% less CPU for the whole EXR job than level 6,
// and its files are still 1% smaller than OpenEXR's own zip (3% larger than OIIO's
// TIFF deflate).
inline constexpr int kDeflateLevel = 3;

// zlib stream of data[0, n) appended to out (out is cleared first). Thread-safe (one
// compressor per thread, kept for the thread's lifetime; ~0.5 MiB each).
void zlib_compress(const uint8_t* data, size_t n, int level, std::vector<uint8_t>& out);

// OpenEXR ZIP/ZIPS chunk: the bytes are split into even and odd positions (even ones
// first), then each byte is replaced by its difference to the previous one plus 128
// (mod 256), then deflated. When that is not smaller than the raw chunk, the raw bytes
// are stored (OpenEXR's rule: a chunk as large as its unpacked size is uncompressed).
// `raw` is the chunk in OpenEXR's layout (per scanline, channels in name order).
void exr_zip_pack(const uint8_t* raw, size_t n, int level, std::vector<uint8_t>& out,
                  std::vector<uint8_t>& scratch);

// The inverse of exr_zip_pack: the chunk's `n` packed bytes into `unpacked` bytes at
// `raw` (a chunk whose packed size equals its unpacked size is stored raw). False when
// the stream is corrupt or does not inflate to exactly `unpacked` bytes. libdeflate
// inflates a whole chunk in one call (about 2x zlib's speed, measured in docs/io.md).
bool exr_zip_unpack(const uint8_t* packed, size_t n, uint8_t* raw, size_t unpacked,
                    std::vector<uint8_t>& scratch);

// TIFF predictor 2 (horizontal differencing) applied in place to one tile of `rows`
// rows of `width` pixels, `spp` samples of `bytes` (1 or 2, native order) each.
void tiff_horizontal_predict(uint8_t* tile, int width, int rows, int spp, int bytes);

// TIFF predictor 3 (floating point, Adobe TN3): per row, the bytes of each 4- or 2-byte
// sample are regrouped most significant byte plane first, then differenced byte-wise
// across the row with a stride of spp. `tile` is native-order floats (or halfs); the
// result is written to `out` (same size).
void tiff_float_predict(const uint8_t* tile, int width, int rows, int spp, int bytes,
                        uint8_t* out);

}  // namespace texkit::detail
