// OpenEXR input through the Core C API (see exr_reader.h).
//
// ZIP and ZIPS chunks (what OIIO, maketx and texkit write by default) are read raw
// through the Core API and inflated by libdeflate (io/deflate.h), which measured about
// twice the speed of the Core API's zlib (docs/io.md, "OpenEXR input"); the other
// codecs (RLE, PIZ, PXR24) decompress in the Core API (exr_decoding_run). Unpacking
// the decompressed lines into interleaved float rows is ours either way (unpack()).
#include "io/exr_reader.h"

#include <Imath/half.h>
#include <OpenEXR/openexr.h>
#include <sys/stat.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <optional>
#include <vector>

#include "core/util.h"
#include "io/deflate.h"
#include "io/exr_core.h"
#include "io/image_io_detail.h"

namespace texkit::detail {
namespace {

using oiio_module::Attribute;
using oiio_module::BaseType;

// The Core API reports errors through a callback, on the thread that made the call:
// the last message per thread is what an error names.
thread_local std::string t_exr_error;

void capture_error(exr_const_context_t, exr_result_t code, const char* msg) {
    t_exr_error = msg ? msg : exr_get_default_error_message(code);
}

std::string take_error(exr_result_t rv) {
    std::string e = t_exr_error.empty() ? exr_get_default_error_message(rv) : t_exr_error;
    t_exr_error.clear();
    return e;
}

bool iequals(std::string_view a, std::string_view b) {
    return a.size() == b.size() && lower(a) == lower(b);
}

// One channel as OIIO presents it (ChanNameHolder in OIIO's exrinput.cpp).
struct Channel {
    std::string name, layer, suffix;
    int file_index = 0;  // in the file's channel list (sorted by name)
    exr_pixel_type_t type = EXR_PIXEL_HALF;
    int special = 10000;
};

int special_index(std::string_view suffix) {
    static const char* kSpecial[] = {"R",    "Red",  "G",  "Green", "B",     "Blue", "Y",
                                     "real", "imag", "A",  "Alpha", "AR",    "RA",   "AG",
                                     "GA",   "AB",   "BA", "Z",     "Depth", "Zback"};
    for (int i = 0; i < int(std::size(kSpecial)); ++i)
        if (iequals(suffix, kSpecial[i])) return i;
    return 10000;
}

// The file's channels in OIIO's order; empty when one is subsampled (OIIO refuses it
// with its own message).
std::vector<Channel> oiio_channel_order(const exr_attr_chlist_t& list) {
    std::vector<Channel> ch;
    for (int i = 0; i < list.num_channels; ++i) {
        const exr_attr_chlist_entry_t& e = list.entries[i];
        if (e.x_sampling != 1 || e.y_sampling != 1) return {};
        Channel c;
        c.name.assign(e.name.str, size_t(e.name.length));
        const size_t dot = c.name.rfind('.');
        c.layer = dot == std::string::npos ? "" : c.name.substr(0, dot + 1);
        c.suffix = dot == std::string::npos ? c.name : c.name.substr(dot + 1);
        c.file_index = i;
        c.type = e.pixel_type;
        c.special = special_index(c.suffix);
        ch.push_back(std::move(c));
    }
    std::sort(ch.begin(), ch.end(), [](const Channel& a, const Channel& b) {
        if (a.layer != b.layer) return a.layer < b.layer;
        if (a.special != b.special) return a.special < b.special;
        return a.suffix < b.suffix;
    });
    return ch;
}

// OIIO's TypeDesc of the merged channel types: one type stays; anything mixed (or
// uint with anything else) is float.
BaseType merged_format(const std::vector<Channel>& ch) {
    const exr_pixel_type_t t = ch[0].type;
    for (const Channel& c : ch)
        if (c.type != t) return BaseType::Float;
    return t == EXR_PIXEL_HALF   ? BaseType::Half
           : t == EXR_PIXEL_UINT ? BaseType::UInt32
                                 : BaseType::Float;
}

// OIIO's name for a header attribute ("" skips it: handled apart or not metadata).
std::string oiio_name(const std::string& exr) {
    static const std::pair<const char*, const char*> kNames[] = {
        {"cameraTransform", "worldtocamera"},
        {"worldToCamera", "worldtocamera"},
        {"worldToNDC", "worldtoscreen"},
        {"capDate", "DateTime"},
        {"comments", "ImageDescription"},
        {"owner", "Copyright"},
        {"pixelAspectRatio", "PixelAspectRatio"},
        {"xDensity", "XResolution"},
        {"expTime", "ExposureTime"},
        {"aperture", "FNumber"},
        {"version", "openexr:version"},
        {"chunkCount", "openexr:chunkCount"},
        {"maxSamplesPerPixel", "openexr:maxSamplesPerPixel"},
        {"dwaCompressionLevel", "openexr:dwaCompressionLevel"},
        {"channels", ""},
        {"compression", ""},
        {"dataWindow", ""},
        {"displayWindow", ""},
        {"envmap", ""},
        {"tiledesc", ""},
        {"tiles", ""},
        {"type", ""}};
    for (const auto& [from, to] : kNames)
        if (exr == from) return to;
    return exr;
}

const char* compression_name(exr_compression_t c) {
    switch (c) {
    case EXR_COMPRESSION_NONE: return "none";
    case EXR_COMPRESSION_RLE: return "rle";
    case EXR_COMPRESSION_ZIPS: return "zips";
    case EXR_COMPRESSION_ZIP: return "zip";
    case EXR_COMPRESSION_PIZ: return "piz";
    case EXR_COMPRESSION_PXR24: return "pxr24";
    case EXR_COMPRESSION_B44: return "b44";
    case EXR_COMPRESSION_B44A: return "b44a";
    case EXR_COMPRESSION_DWAA: return "dwaa";
    case EXR_COMPRESSION_DWAB: return "dwab";
    default: return nullptr;
    }
}

const Attribute* find(const oiio_module::Spec& s, std::string_view name) {
    for (const Attribute& a : s.attributes)
        if (a.name == name) return &a;
    return nullptr;
}

// The header as OpenEXR describes it, and the Spec OIIO 2.4 makes of it.
struct Header {
    int x0 = 0, y0 = 0, width = 0, height = 0;  // the data window
    bool tiled = false;
    int tile_w = 0, tile_h = 0, levels = 1;
    int lines_per_chunk = 1;
    bool zip = false;               // ZIP or ZIPS: inflated by libdeflate
    std::vector<Channel> channels;  // OIIO's order
    oiio_module::Spec spec;
};

// The metadata of the spec (OIIO's PartInfo::parse_header, in its order).
void describe_metadata(exr_const_context_t ctx, const Header& h, bool mipmapped,
                       oiio_module::Spec& s) {
    set_attr(s, "oiio:ColorSpace", "Linear");
    const exr_attribute_t* env = nullptr;
    if (exr_get_attribute_by_name(ctx, 0, "envmap", &env) == EXR_ERR_SUCCESS && env &&
        env->type == EXR_ATTR_ENVMAP) {
        const bool cube = env->uc == EXR_ENVMAP_CUBE;
        set_attr(s, "textureformat", cube ? "CubeFace Environment" : "LatLong Environment");
        if (!cube) set_attr(s, "oiio:updirection", "y");
        set_attr(s, "oiio:sampleborder", 1);
    } else if (h.tiled && mipmapped) {
        set_attr(s, "textureformat", "Plain Texture");
    }
    t_exr_error.clear();  // (a missing envmap is not an error)
    exr_compression_t comp = EXR_COMPRESSION_NONE;
    if (exr_get_compression(ctx, 0, &comp) == EXR_ERR_SUCCESS)
        if (const char* n = compression_name(comp)) set_attr(s, "compression", n);
    int32_t count = 0;
    exr_get_attribute_count(ctx, 0, &count);
    for (int32_t i = 0; i < count; ++i) {
        const exr_attribute_t* a = nullptr;
        if (exr_get_attribute_by_index(ctx, 0, EXR_ATTR_LIST_SORTED_ORDER, i, &a) !=
                EXR_ERR_SUCCESS ||
            !a)
            continue;
        const std::string name = oiio_name(a->name);
        if (name.empty()) continue;
        if (a->type == EXR_ATTR_STRING)
            set_attr(s, name, std::string(a->string->str, size_t(a->string->length)));
        else if (a->type == EXR_ATTR_INT)
            set_attr(s, name, a->i);
        else if (a->type == EXR_ATTR_FLOAT)
            set_attr(s, name, a->f);
    }
    const Attribute* aspect = find(s, "PixelAspectRatio");
    const Attribute* xres = find(s, "XResolution");
    if (xres && xres->kind == Attribute::Kind::Float && xres->f != 0.0f) {
        const float a = aspect && aspect->kind == Attribute::Kind::Float && aspect->f != 0
                            ? aspect->f
                            : 1.0f;
        set_attr(s, "YResolution", xres->f * a);
        set_attr(s, "ResolutionUnit", "in");  // EXR densities are per inch
    }
}

// The chunk layout: tiles (size, mip levels) or scanline blocks; false leaves the file
// to OIIO (ripmaps, absurd tile sizes).
bool read_layout(exr_const_context_t ctx, Header& h, bool* mipmapped) {
    *mipmapped = false;
    if (h.tiled) {
        uint32_t tw = 0, th = 0;
        exr_tile_level_mode_t mode = EXR_TILE_ONE_LEVEL;
        exr_tile_round_mode_t round = EXR_TILE_ROUND_DOWN;
        if (exr_get_tile_descriptor(ctx, 0, &tw, &th, &mode, &round) != EXR_ERR_SUCCESS ||
            mode == EXR_TILE_RIPMAP_LEVELS || tw == 0 || th == 0 || tw > (1u << 30) ||
            th > (1u << 30))
            return false;
        h.tile_w = int(tw);
        h.tile_h = int(th);
        int32_t lx = 1, ly = 1;
        if (exr_get_tile_levels(ctx, 0, &lx, &ly) != EXR_ERR_SUCCESS) return false;
        h.levels = std::max(1, int(lx));
        *mipmapped = mode == EXR_TILE_MIPMAP_LEVELS;
        if (*mipmapped) set_attr(h.spec, "openexr:roundingmode", int(round));
    } else {
        int32_t lpc = 1;
        if (exr_get_scanlines_per_chunk(ctx, 0, &lpc) != EXR_ERR_SUCCESS || lpc < 1)
            return false;
        h.lines_per_chunk = int(lpc);
    }
    return true;
}

// Reads the header of a file the native path covers; nullopt leaves it to OIIO.
std::optional<Header> read_header(exr_const_context_t ctx) {
    Header h;
    exr_attr_box2i_t dw{};
    if (exr_get_data_window(ctx, 0, &dw) != EXR_ERR_SUCCESS) return std::nullopt;
    h.x0 = dw.min.x;
    h.y0 = dw.min.y;
    h.width = int(int64_t(dw.max.x) - dw.min.x + 1);
    h.height = int(int64_t(dw.max.y) - dw.min.y + 1);
    exr_storage_t storage = EXR_STORAGE_SCANLINE;
    if (exr_get_storage(ctx, 0, &storage) != EXR_ERR_SUCCESS) return std::nullopt;
    if (storage == EXR_STORAGE_DEEP_SCANLINE || storage == EXR_STORAGE_DEEP_TILED) {
        h.spec.deep = true;  // refused by check_spec_limits, as OIIO's spec is
        return h;
    }
    // B44(A) and DWA(A/B) decode differently from OpenEXR's C++ library in the Core
    // API of OpenEXR 3.1 (B44: other values; DWA: errors): OIIO reads those.
    exr_compression_t comp = EXR_COMPRESSION_NONE;
    if (exr_get_compression(ctx, 0, &comp) != EXR_ERR_SUCCESS ||
        !(comp == EXR_COMPRESSION_NONE || comp == EXR_COMPRESSION_RLE ||
          comp == EXR_COMPRESSION_ZIPS || comp == EXR_COMPRESSION_ZIP ||
          comp == EXR_COMPRESSION_PIZ || comp == EXR_COMPRESSION_PXR24))
        return std::nullopt;
    h.zip = comp == EXR_COMPRESSION_ZIP || comp == EXR_COMPRESSION_ZIPS;
    h.tiled = storage == EXR_STORAGE_TILED;
    bool mipmapped = false;
    if (!read_layout(ctx, h, &mipmapped)) return std::nullopt;
    const exr_attr_chlist_t* list = nullptr;
    if (exr_get_channels(ctx, 0, &list) != EXR_ERR_SUCCESS || !list ||
        list->num_channels < 1)
        return std::nullopt;
    h.channels = oiio_channel_order(*list);
    if (h.channels.empty()) return std::nullopt;
    oiio_module::Spec& s = h.spec;
    s.x = h.x0;
    s.y = h.y0;
    s.width = h.width;
    s.height = h.height;
    s.nchannels = int(h.channels.size());
    s.tile_width = h.tile_w;
    s.tile_height = h.tile_h;
    s.format = merged_format(h.channels);
    for (size_t c = 0; c < h.channels.size(); ++c) {
        s.channel_names.push_back(h.channels[c].name);
        if (s.alpha_channel < 0 &&
            (iequals(h.channels[c].suffix, "A") || iequals(h.channels[c].suffix, "Alpha")))
            s.alpha_channel = int(c);
    }
    describe_metadata(ctx, h, mipmapped, s);
    set_attr(s, "oiio:subimages", 1);
    return h;
}

class ExrReader final : public ImageReader {
public:
    ExrReader(exr_context_t ctx, Header h, ImageInfo info, const Executor* exec,
              uint64_t file_size)
        : m_ctx(ctx),
          m_h(std::move(h)),
          m_info(std::move(info)),
          m_exec(exec),
          m_file_size(file_size) {
        m_lw = m_h.width;
        m_lh = m_h.height;
        m_file_order.resize(m_h.channels.size());
        for (size_t c = 0; c < m_h.channels.size(); ++c)
            m_file_order[size_t(m_h.channels[c].file_index)] = int(c);
    }
    ~ExrReader() override { exr_finish(&m_ctx); }

    const ImageInfo& info() const override { return m_info; }

    Status read_rows(int y0, int y1, ImageView dst) override {
        if (y0 < 0 || y1 > m_lh || y0 > y1 || dst.width != m_lw ||
            dst.channels != m_info.channels || dst.height < y1 - y0)
            return {ErrorCode::Internal, "read_rows: bad row range or destination"};
        if (y0 == y1) return {};
        return decode_rows(y0, y1, dst.data, dst.row_stride);
    }

    Status read_rows_native(int y0, int y1, PixelType type, void* dst) override {
        if (y0 < 0 || y1 > m_lh || y0 > y1 || type == PixelType::Auto)
            return {ErrorCode::Internal, "read_rows_native: bad row range"};
        if (y0 == y1) return {};
        const size_t row = size_t(m_lw) * size_t(m_info.channels);
        std::vector<float> f(row * size_t(y1 - y0));
        if (Status s = decode_rows(y0, y1, f.data(), row); !s) return s;
        store_floats_as(type, f.data(), f.size(), dst);
        return {};
    }

    Status seek(int subimage, int miplevel) override {
        if (subimage != 0 || miplevel < 0 || miplevel >= m_h.levels)
            return no_subimage_error(m_info.path, subimage, miplevel);
        int32_t w = m_h.width, h = m_h.height;
        if (m_h.tiled &&
            exr_get_level_sizes(m_ctx, 0, miplevel, miplevel, &w, &h) != EXR_ERR_SUCCESS)
            return no_subimage_error(m_info.path, subimage, miplevel);
        m_level = miplevel;
        m_lw = m_info.width = int(w);
        m_lh = m_info.height = int(h);
        m_cached_band = -1;
        return {};
    }

private:
    struct Target {  // band `band` decodes into base (row 0), row stride in floats
        int band;
        float* base;
        size_t stride;
    };
    int band_height() const { return m_h.tiled ? m_h.tile_h : m_h.lines_per_chunk; }
    int band_rows(int band) const {
        return std::min(band_height(), m_lh - band * band_height());
    }

    // Rows [y0, y1) of the current level into out (row stride `stride` floats).
    // Chunk rows ("bands") inside the range decode straight into out; the first and
    // last may stick out of it and decode into a band buffer (the last is kept).
    Status decode_rows(int y0, int y1, float* out, size_t stride) {
        const int bh = band_height();
        const int b0 = y0 / bh, b1 = (y1 - 1) / bh + 1;
        const size_t band_floats = size_t(bh) * size_t(m_lw) * size_t(m_info.channels);
        const size_t row_floats = size_t(m_lw) * size_t(m_info.channels);
        std::vector<Target> targets;
        std::vector<std::vector<float>> partial;
        partial.reserve(2);
        for (int b = b0; b < b1; ++b) {
            const int r0 = b * bh, r1 = r0 + band_rows(b);
            if (r0 >= y0 && r1 <= y1) {
                targets.push_back({b, out + size_t(r0 - y0) * stride, stride});
            } else if (b == m_cached_band) {
                continue;  // copied from the cache below
            } else {
                partial.emplace_back(band_floats);
                targets.push_back({b, partial.back().data(), row_floats});
            }
        }
        if (Status s = decode_bands(targets, y0, y1); !s) return s;
        // The rows of the bands that stick out of [y0, y1).
        for (int b : {b0, b1 - 1}) {
            const int r0 = b * bh, r1 = r0 + band_rows(b);
            if (r0 >= y0 && r1 <= y1) continue;
            const float* src = m_cache.data();
            if (b != m_cached_band)
                for (const Target& t : targets)
                    if (t.band == b) src = t.base;
            for (int y = std::max(y0, r0); y < std::min(y1, r1); ++y)
                std::memcpy(out + size_t(y - y0) * stride,
                            src + size_t(y - r0) * row_floats, row_floats * sizeof(float));
            if (b == b1 - 1 && b != m_cached_band) {
                m_cache.assign(src, src + band_floats);
                m_cached_band = b;
            }
            if (b0 == b1 - 1) break;
        }
        return {};
    }

    // Decodes every chunk of `targets`' bands, one chunk per Executor task; the error
    // reported is the first failing chunk's in band/tile order (thread-independent).
    Status decode_bands(const std::vector<Target>& targets, int y0, int y1) {
        const int tiles =
            m_h.tiled ? (m_lw + m_h.tile_w - 1) / m_h.tile_w : 1;  // chunks per band
        const size_t n = targets.size() * size_t(tiles);
        std::vector<std::string> errors(n);
        auto run = [&](size_t i0, size_t i1) {
            for (size_t i = i0; i < i1; ++i) {
                const Target& t = targets[i / size_t(tiles)];
                errors[i] = decode_chunk(t.band, int(i % size_t(tiles)), t.base, t.stride);
            }
        };
        if (m_exec && n > 1)
            m_exec->parallel_for(0, n, 1, run);
        else
            run(0, n);
        for (const std::string& e : errors)
            if (!e.empty()) return rows_error(m_info.path, y0, y1, e);
        return {};
    }

    // Chunk (band, tx) of the current level into base (its band's row 0); "" or what
    // failed. The Core API reads and decompresses; the unpacking into our rows is ours
    // (unpack()): OpenEXR 3.1's own half -> float interleaving routines put the
    // channels of a 3- or 4-channel chunk in the wrong order.
    std::string decode_chunk(int band, int tx, float* base, size_t stride) const {
        exr_chunk_info_t ci{};
        exr_result_t rv =
            m_h.tiled ? exr_read_tile_chunk_info(m_ctx, 0, tx, band, m_level, m_level, &ci)
                      : exr_read_scanline_chunk_info(m_ctx, 0,
                                                     m_h.y0 + band * band_height(), &ci);
        if (rv != EXR_ERR_SUCCESS) return chunk_error(band, tx, rv, nullptr);
        if (ci.data_offset + ci.packed_size > m_file_size)
            return chunk_error(band, tx, EXR_ERR_READ_IO, &ci);
        float* at = base + size_t(tx) * size_t(m_h.tile_w) * size_t(m_info.channels);
        if (m_h.zip) return decode_zip_chunk(band, tx, ci, at, stride);
        exr_decode_pipeline_t dec = EXR_DECODE_PIPELINE_INITIALIZER;
        rv = exr_decoding_initialize(m_ctx, 0, &ci, &dec);
        if (rv == EXR_ERR_SUCCESS)
            rv = exr_decoding_choose_default_routines(m_ctx, 0, &dec);
        if (rv == EXR_ERR_SUCCESS) {
            dec.unpack_and_convert_fn = nullptr;  // read and decompress only
            rv = exr_decoding_run(m_ctx, 0, &dec);
        }
        std::string e;
        if (rv != EXR_ERR_SUCCESS)
            e = chunk_error(band, tx, rv, &ci);
        else if (!unpack(static_cast<const uint8_t*>(dec.unpacked_buffer),
                         dec.unpacked_buffer ? ci.unpacked_size : 0, ci, at, stride))
            e = chunk_error(band, tx, EXR_ERR_CORRUPT_CHUNK, &ci);
        exr_decoding_destroy(m_ctx, &dec);
        return e;
    }

    // ZIP / ZIPS: the packed bytes read by the Core API, inflated by libdeflate
    // (exr_zip_unpack), which is about twice as fast as the Core API's zlib here.
    std::string decode_zip_chunk(int band, int tx, const exr_chunk_info_t& ci, float* at,
                                 size_t stride) const {
        thread_local std::vector<uint8_t> packed, raw, scratch;
        packed.resize(size_t(ci.packed_size));
        raw.resize(size_t(ci.unpacked_size));
        const exr_result_t rv = exr_read_chunk(m_ctx, 0, &ci, packed.data());
        if (rv != EXR_ERR_SUCCESS) return chunk_error(band, tx, rv, &ci);
        if (!exr_zip_unpack(packed.data(), packed.size(), raw.data(), raw.size(), scratch))
            return chunk_error(band, tx, EXR_ERR_CORRUPT_CHUNK, &ci, "corrupt zip data");
        if (!unpack(raw.data(), raw.size(), ci, at, stride))
            return chunk_error(band, tx, EXR_ERR_CORRUPT_CHUNK, &ci);
        return {};
    }

    // The decompressed chunk (per line, each channel's samples in file order, little
    // endian) into our interleaved float rows at `at`, channels in OIIO's order: half
    // exactly, float as is, uint as OIIO converts it, float(v) * (1 / float(2^32 - 1))
    // where float(2^32 - 1) rounds to 2^32. False when the chunk is short.
    bool unpack(const uint8_t* src, uint64_t size, const exr_chunk_info_t& ci, float* at,
                size_t stride) const {
        const size_t w = size_t(ci.width), C = size_t(m_info.channels);
        size_t line_bytes = 0;
        for (const Channel& ch : m_h.channels)
            line_bytes += w * (ch.type == EXR_PIXEL_HALF ? 2 : 4);
        if (!src || uint64_t(ci.height) * line_bytes > size) return false;
        for (int y = 0; y < ci.height; ++y) {
            float* row = at + size_t(y) * stride;
            for (const int c : m_file_order) {  // output position, by file channel
                float* o = row + size_t(c);
                switch (m_h.channels[size_t(c)].type) {
                case EXR_PIXEL_HALF:
                    for (size_t x = 0; x < w; ++x, src += 2)
                        o[x * C] = imath_half_to_float(uint16_t(src[0] | src[1] << 8));
                    break;
                case EXR_PIXEL_FLOAT:
                    for (size_t x = 0; x < w; ++x, src += 4) std::memcpy(o + x * C, src, 4);
                    break;
                default: {
                    for (size_t x = 0; x < w; ++x, src += 4) {
                        uint32_t v;
                        std::memcpy(&v, src, 4);
                        o[x * C] = float(v) * (1.0f / 4294967296.0f);
                    }
                }
                }
            }
        }
        return true;
    }

    std::string chunk_error(int band, int tx, exr_result_t rv, const exr_chunk_info_t* ci,
                            const char* what = nullptr) const {
        std::string where = m_h.tiled ? "tile " + std::to_string(tx) + "," +
                                            std::to_string(band) + " of level " +
                                            std::to_string(m_level)
                                      : "chunk " + std::to_string(band);
        if (ci && ci->data_offset + ci->packed_size > m_file_size)
            return where + ": unexpected end of file";
        // The Core API finds a truncated file when a chunk's leader points past its
        // end ("found corrupt leader: packed size N, file size M").
        const std::string e = what ? what : take_error(rv);
        if (rv == EXR_ERR_READ_IO ||
            (rv == EXR_ERR_BAD_CHUNK_LEADER && e.find("file size") != std::string::npos))
            return where + ": unexpected end of file (" + e + ")";
        return where + ": " + e;
    }

    exr_context_t m_ctx;
    Header m_h;
    ImageInfo m_info;
    const Executor* m_exec;
    uint64_t m_file_size;
    int m_level = 0, m_lw = 0, m_lh = 0;  // current level and its size
    std::vector<float> m_cache;           // band m_cached_band of the current level
    int m_cached_band = -1;
    std::vector<int> m_file_order;  // [file channel] = its position in our rows
};

}  // namespace

Result<std::unique_ptr<ImageReader>> open_native_exr(const std::string& path,
                                                     const ReadLimits& limits,
                                                     const Executor* exec) {
    struct stat st {};
    if (!has_exr_magic(path) || ::stat(path.c_str(), &st) != 0)
        return std::unique_ptr<ImageReader>();
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = capture_error;
    exr_context_t ctx = nullptr;
    int parts = 0;
    if (exr_start_read(&ctx, path.c_str(), &init) != EXR_ERR_SUCCESS ||
        exr_get_count(ctx, &parts) != EXR_ERR_SUCCESS || parts != 1) {
        if (ctx) exr_finish(&ctx);
        t_exr_error.clear();
        return std::unique_ptr<ImageReader>();  // OIIO's description and message
    }
    auto header = read_header(ctx);
    t_exr_error.clear();
    if (!header) {
        exr_finish(&ctx);
        return std::unique_ptr<ImageReader>();
    }
    if (Status s = check_spec_limits(path, header->spec, limits); !s) {
        exr_finish(&ctx);
        return s;
    }
    ImageInfo info;
    fill_image_info(header->spec, path, "openexr", info);
    info.miplevels = header->levels;
    auto r = std::make_unique<ExrReader>(ctx, std::move(*header), std::move(info), exec,
                                         uint64_t(st.st_size));
    return std::unique_ptr<ImageReader>(std::move(r));
}

}  // namespace texkit::detail
