// texkit/io/io.h: reading and writing image files (through OpenImageIO, which stays
// behind this header: no OIIO type appears here).
//
// Every writer here is atomic: it writes to a temporary file beside the destination and
// renames it into place only when everything succeeded, so an error, a crash or a full
// disk never leaves a half-written or clobbered output. Pixel values are returned as
// stored in the file (no colour conversion: see texkit/core/color.h).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "texkit/core/export.h"
#include "texkit/core/image.h"
#include "texkit/core/result.h"

TEXKIT_PUBLIC_BEGIN
namespace texkit {

enum class PixelType { Auto, UInt8, UInt16, Half, Float };
std::optional<PixelType> parse_pixel_type(std::string_view name);  // "uint8", "half"...
std::string_view to_string(PixelType type);

struct ImageInfo {
    std::string path;
    std::string format;  // OIIO format name: "png", "openexr", "tiff", "jpeg", ...
    int width = 0, height = 0, channels = 0;
    PixelType type = PixelType::Float;  // closest texkit type of the stored data
    int bits_per_sample = 32;
    bool is_float = true;  // stored as half/float (may hold NaN/Inf)
    std::vector<std::string> channel_names;
    int alpha_channel = -1;            // -1 when there is no alpha channel
    bool alpha_premultiplied = false;  // EXR and associated-alpha TIFF are premultiplied
    std::string colorspace_tag;        // the file's own colour-space tag, "" if none
    int subimages = 1;                 // faces/parts in the file
    int miplevels = 1;                 // of subimage 0
    bool tiled = false;
    std::vector<std::pair<std::string, std::string>> attributes;  // string metadata
    std::string attribute(std::string_view name) const;           // "" when absent
};

// The colour space texkit assumes for a file: its tag where it has one ("sRGB",
// "Linear", "GammaN", or an OCIO name), otherwise srgb for 8/16-bit integer data and
// linear for float data. Returns a canonical name (see canonical_colorspace).
std::string default_colorspace(const ImageInfo& info);

// Limits checked from the header, before any pixel memory is allocated.
// max_bytes bounds the decoded float image (width * height * channels * 4 bytes), the
// first and largest allocation of every reader; 0 means no byte limit. The tools set
// both from --max-pixels / --max-memory (tools/common/limits.h, docs/security.md).
struct ReadLimits {
    uint64_t max_pixels = uint64_t(1) << 32;  // 65536^2
    int max_channels = 64;
    uint64_t max_bytes = 0;
};

// The image formats the readers accept, by OpenImageIO plugin name ("png", "jpeg",
// "tiff", "openexr", "hdr", "pnm", ...). A file's format is found from its magic
// number, else its extension, and only that format's plugin opens it: OIIO's other
// plugins (video, camera raw, DICOM, volumes, HEIF, ...) never see texkit's inputs
// (docs/security.md).
const std::vector<std::string>& readable_image_formats();

// Streaming reader: rows in any order (sequential is fastest), converted to float.
class ImageReader {
public:
    // Errors: InputNotFound (missing path, directory), InputUnreadable (empty,
    // truncated, corrupt), UnsupportedInput (neither the magic number nor the extension
    // names a readable format), ResourceLimit (over the limits).
    static Result<std::unique_ptr<ImageReader>> open(const std::string& path,
                                                     const ReadLimits& limits = {});
    virtual ~ImageReader() = default;
    virtual const ImageInfo& info() const = 0;
    // Rows [y0, y1), all channels, as float, into dst (width x (y1-y0) x channels).
    virtual Status read_rows(int y0, int y1, ImageView dst) = 0;
    // Rows [y0, y1) converted to `type` (not Auto), tightly packed, into dst.
    virtual Status read_rows_native(int y0, int y1, PixelType type, void* dst) = 0;
    // Selects another subimage / mip level; info() then describes it.
    virtual Status seek(int subimage, int miplevel) = 0;
};

// Reads subimage `subimage`, mip level `miplevel` entirely as float.
Result<Image> read_image(const std::string& path, ImageInfo* info = nullptr,
                         const ReadLimits& limits = {}, int subimage = 0, int miplevel = 0);

struct WriteOptions {
    PixelType type = PixelType::Auto;        // Auto: half for EXR, uint8 for 8-bit formats
    std::string compression;                 // "" = format default ("zip" for EXR/TIFF)
    int tile = 0;                            // 0: scanline file; else square tiles
    std::vector<std::string> channel_names;  // default R,G,B,A / Y,A / channelN
    int alpha_channel = -1;
    bool alpha_premultiplied = false;  // false: colour is straight (unassociated)
    std::vector<std::pair<std::string, std::string>> attributes;  // string metadata
    std::vector<std::pair<std::string, float>> float_attributes;
    std::vector<std::pair<std::string, int>> int_attributes;
};

// Writes one image atomically. Errors: OutputError (directory missing, not writable,
// unknown extension, disk full), InvalidArgument (empty image).
Status write_image(const std::string& path, ConstImageView image,
                   const WriteOptions& options = {});

// Writes several images as subimages of one file (e.g. the six faces of a cube map in
// one OpenEXR/TIFF); OutputError if the format cannot hold subimages.
Status write_subimages(const std::string& path, const std::vector<ConstImageView>& images,
                       const WriteOptions& options = {});

// Checks that `input` names a readable, non-empty regular file: InputNotFound (missing,
// a directory) or InputUnreadable (empty, no read permission). ImageReader::open and
// the SAT/ripmap readers start with it.
Status check_input_path(const std::string& input);

// Checks that `output` can be written as a new file: its directory exists and is
// writable, it is not a directory, and it is not the same file as `input` (which may
// be empty). Call before doing expensive work.
Status check_output_path(const std::string& output, const std::string& input = {});

// A temporary file beside `path` that becomes `path` on commit() (rename), and is
// removed if destroyed uncommitted. While it exists it is registered for removal by an
// interrupt handler (texkit/io/interrupt.h). temp_path() keeps the extension's meaning only
// through the writer (OIIO picks the format from the final name).
class AtomicFile {
public:
    explicit AtomicFile(std::string path);
    ~AtomicFile();
    AtomicFile(const AtomicFile&) = delete;
    AtomicFile& operator=(const AtomicFile&) = delete;
    const std::string& path() const { return m_path; }
    const std::string& temp_path() const { return m_temp; }
    // Refuses (Cancelled) once an interrupt has arrived (texkit/io/interrupt.h).
    Status commit();

private:
    std::string m_path, m_temp;
    bool m_committed = false;
    int m_slot = -1;  // in the interrupt-cleanup registry (texkit/io/interrupt.h)
};

// Multi-level tiled texture writer (OpenEXR MIPMAP_LEVELS or tiled TIFF with one
// subimage level per mip): level 0 may be streamed in whole tile rows, coarser levels
// are appended whole. Atomic like write_image.
struct TextureWriteOptions {
    PixelType type = PixelType::Half;
    std::string compression = "zip";
    int tile_width = 64, tile_height = 64;
    bool mipmapped = true;  // false: a single tiled level
    std::vector<std::string> channel_names;
    int alpha_channel = -1;
    bool alpha_premultiplied = true;  // OpenEXR stores premultiplied colour
    std::vector<std::pair<std::string, std::string>> attributes;
    // OpenEXR compression threads (StreamingMipWriter), the Executor rule: <= 0 one per
    // core, 1 none. Jobs pass their Executor's count (--threads).
    int threads = 1;
};
class TiledTextureWriter {
public:
    static Result<std::unique_ptr<TiledTextureWriter>> create(
        const std::string& path, int width, int height, int channels,
        const TextureWriteOptions& options);
    virtual ~TiledTextureWriter() = default;
    // Level 0 rows [y0, y1): y0 a multiple of tile_height, y1 too or the image height.
    virtual Status write_level0_rows(int y0, ConstImageView rows) = 0;
    // The next level, whole (floor-rule size of the previous one).
    virtual Status append_level(ConstImageView level) = 0;
    // Closes and renames into place.
    virtual Status commit() = 0;
};

// Formats that can hold a mip chain in one file (by the output's extension).
bool format_supports_mipmaps(const std::string& path);

// OpenEXR only, through the OpenEXR API: tiles of any level may be written in any
// order (line order RANDOM_Y), so every level of a chain can be streamed and none has
// to be held whole. Levels follow the floor rule (ROUND_DOWN). Atomic like the others.
class StreamingMipWriter {
public:
    static Result<std::unique_ptr<StreamingMipWriter>> create(
        const std::string& path, int width, int height, int channels,
        const TextureWriteOptions& options);
    virtual ~StreamingMipWriter() = default;
    virtual int levels() const = 0;
    // Rows [y0, y0 + rows.height) of `level`: y0 a multiple of the tile height, and the
    // rows a whole tile row (or the level's last, shorter one).
    virtual Status write_rows(int level, int y0, ConstImageView rows) = 0;
    virtual Status commit() = 0;
};
// True when `path` names a format StreamingMipWriter writes (.exr).
bool supports_streaming_mips(const std::string& path);

}  // namespace texkit
TEXKIT_PUBLIC_END
