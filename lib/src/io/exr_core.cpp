// OpenEXR through the Core C API (see exr_core.h).
#include "io/exr_core.h"

#include <Imath/half.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <numeric>

namespace texkit::detail {
namespace {

// The Core library's last error message, captured for the one-line error.
void capture(exr_const_context_t ctxt, exr_result_t code, const char* msg) {
    void* user = nullptr;
    if (exr_get_user_data(ctxt, &user) == EXR_ERR_SUCCESS && user)
        *static_cast<std::string*>(user) =
            std::string(exr_get_error_code_as_string(code)) + ": " + msg;
}

// The encode pipeline's "pack" step: our raw chunk, already in the file's layout.
exr_result_t copy_raw(exr_encode_pipeline_t* e) {
    const auto* raw = static_cast<const std::vector<uint8_t>*>(e->encoding_user_data);
    std::memcpy(e->packed_buffer, raw->data(), raw->size());
    e->packed_bytes = raw->size();
    return EXR_ERR_SUCCESS;
}

size_t type_bytes(exr_pixel_type_t t) {
    return t == EXR_PIXEL_HALF ? 2 : 4;
}

}  // namespace

// ------------------------------------------------------------------------ writing

ExrCoreWriter::~ExrCoreWriter() {
    if (m_ctx) exr_finish(&m_ctx);
}

Status ExrCoreWriter::failed(const char* what) const {
    return {ErrorCode::OutputError, m_shown + ": " + what + ": " + m_error};
}

Status ExrCoreWriter::open(const std::string& file, const std::string& shown,
                           const Layout& layout, const std::vector<std::string>& names) {
    m_layout = layout;
    m_shown = shown;
    // A chunk stores channels in name order: m_order[k] is the k-th stored channel.
    m_order.resize(names.size());
    std::iota(m_order.begin(), m_order.end(), 0);
    std::sort(m_order.begin(), m_order.end(),
              [&](int a, int b) { return names[size_t(a)] < names[size_t(b)]; });
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = capture;
    init.user_data = &m_error;
    int part = 0;
    bool ok =
        exr_start_write(&m_ctx, file.c_str(), EXR_WRITE_FILE_DIRECTLY, &init) == 0 &&
        exr_add_part(m_ctx, nullptr,
                     layout.tiled ? EXR_STORAGE_TILED : EXR_STORAGE_SCANLINE, &part) == 0 &&
        exr_initialize_required_attr_simple(m_ctx, 0, layout.width, layout.height,
                                            layout.compression) == 0 &&
        exr_set_lineorder(m_ctx, 0, layout.order) == 0;
    if (ok && layout.tiled)
        ok = exr_set_tile_descriptor(m_ctx, 0, uint32_t(layout.tile_w),
                                     uint32_t(layout.tile_h), layout.levels,
                                     EXR_TILE_ROUND_DOWN) == 0;
    for (const auto& n : names)
        ok = ok && exr_add_channel(m_ctx, 0, n.c_str(), layout.type,
                                   EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1) == 0;
    return ok ? Status{} : failed("cannot create");
}

Status ExrCoreWriter::set_string(const char* name, const std::string& value) {
    if (exr_attr_set_string(m_ctx, 0, name, value.c_str()) == 0) return {};
    return failed("cannot create");
}

Status ExrCoreWriter::set_int(const char* name, int value) {
    if (exr_attr_set_int(m_ctx, 0, name, value) == 0) return {};
    return failed("cannot create");
}

Status ExrCoreWriter::set_envmap(exr_envmap_t value) {
    if (exr_attr_set_envmap(m_ctx, 0, "envmap", value) == 0) return {};
    return failed("cannot create");
}

Status ExrCoreWriter::write_header() {
    bool ok = exr_write_header(m_ctx) == 0;
    if (ok && m_layout.tiled)
        ok = exr_get_tile_levels(m_ctx, 0, &m_levels_x, &m_levels_y) == 0;
    if (ok && !m_layout.tiled)
        ok = exr_get_scanlines_per_chunk(m_ctx, 0, &m_lines_per_chunk) == 0;
    return ok ? Status{} : failed("cannot create");
}

bool ExrCoreWriter::level_size(int lx, int ly, int* w, int* h) const {
    return exr_get_level_sizes(m_ctx, 0, lx, ly, w, h) == EXR_ERR_SUCCESS;
}

// Compress only: our pack step (copy_raw), the Core API's codec, no write (the caller
// writes the chunks in its order). An uncompressed file stores the raw bytes.
Status ExrCoreWriter::encode(const exr_chunk_info_t& ci, exr_result_t rv,
                             const std::vector<uint8_t>& raw,
                             std::vector<uint8_t>* out) const {
    if (rv == EXR_ERR_SUCCESS && raw.size() != size_t(ci.unpacked_size))
        return {ErrorCode::Internal, m_shown + ": chunk of the wrong size"};
    if (rv == EXR_ERR_SUCCESS && m_layout.compression == EXR_COMPRESSION_NONE) {
        *out = raw;
        return {};
    }
    exr_encode_pipeline_t enc{};  // EXR_ENCODE_PIPELINE_INITIALIZER: all zero
    if (rv == EXR_ERR_SUCCESS) rv = exr_encoding_initialize(m_ctx, 0, &ci, &enc);
    if (rv == EXR_ERR_SUCCESS) {
        // The pipeline checks every channel has a source; ours is the whole raw chunk.
        for (int c = 0; c < enc.channel_count; ++c) {
            enc.channels[c].encode_from_ptr = raw.data();
            enc.channels[c].user_data_type = uint16_t(m_layout.type);
            enc.channels[c].user_bytes_per_element = int16_t(sample_bytes());
            enc.channels[c].user_pixel_stride = int32_t(sample_bytes());
            enc.channels[c].user_line_stride = int32_t(sample_bytes()) * ci.width;
        }
        rv = exr_encoding_choose_default_routines(m_ctx, 0, &enc);
    }
    if (rv == EXR_ERR_SUCCESS) {
        enc.convert_and_pack_fn = copy_raw;
        enc.encoding_user_data = const_cast<std::vector<uint8_t>*>(&raw);
        enc.yield_until_ready_fn = nullptr;
        enc.write_fn = nullptr;
        rv = exr_encoding_run(m_ctx, 0, &enc);
    }
    if (rv == EXR_ERR_SUCCESS) {
        const auto* b = static_cast<const uint8_t*>(enc.compressed_buffer);
        out->assign(b, b + enc.compressed_bytes);
    }
    exr_encoding_destroy(m_ctx, &enc);
    if (rv == EXR_ERR_SUCCESS) return {};
    return {ErrorCode::OutputError, m_shown + ": cannot compress: " +
                                        std::string(exr_get_default_error_message(rv))};
}

Status ExrCoreWriter::encode_tile(int tx, int ty, int lx, int ly,
                                  const std::vector<uint8_t>& raw,
                                  std::vector<uint8_t>* out) const {
    exr_chunk_info_t ci{};
    const exr_result_t rv = exr_write_tile_chunk_info(m_ctx, 0, tx, ty, lx, ly, &ci);
    // OpenEXR 3.1.5 gives every tile the full tile size, the level's last column and
    // row included: the tile as it is stored (clipped to the level, as the C++ library
    // and every reader take it), so that the codec sees the right width and height.
    int lw = 0, lh = 0;
    if (rv == EXR_ERR_SUCCESS && level_size(lx, ly, &lw, &lh)) {
        ci.width = std::min(m_layout.tile_w, lw - tx * m_layout.tile_w);
        ci.height = std::min(m_layout.tile_h, lh - ty * m_layout.tile_h);
        ci.unpacked_size = uint64_t(ci.width) * uint64_t(ci.height) * uint64_t(channels()) *
                           sample_bytes();
    }
    return encode(ci, rv, raw, out);
}

Status ExrCoreWriter::encode_scanlines(int y, const std::vector<uint8_t>& raw,
                                       std::vector<uint8_t>* out) const {
    exr_chunk_info_t ci{};
    const exr_result_t rv = exr_write_scanline_chunk_info(m_ctx, 0, y, &ci);
    return encode(ci, rv, raw, out);
}

Status ExrCoreWriter::write_tile(int tx, int ty, int lx, int ly,
                                 const std::vector<uint8_t>& bytes) {
    if (exr_write_tile_chunk(m_ctx, 0, tx, ty, lx, ly, bytes.data(), bytes.size()) == 0)
        return {};
    return failed("write failed");
}

Status ExrCoreWriter::write_scanlines(int y, const std::vector<uint8_t>& bytes) {
    if (exr_write_scanline_chunk(m_ctx, 0, y, bytes.data(), bytes.size()) == 0) return {};
    return failed("write failed");
}

Status ExrCoreWriter::finish() {
    const exr_result_t rv = exr_finish(&m_ctx);  // writes the chunk offset table
    m_ctx = nullptr;
    return rv == EXR_ERR_SUCCESS ? Status{} : failed("write failed");
}

void pack_rows(const float* src, size_t stride, int width, int height,
               const std::vector<int>& order, exr_pixel_type_t type,
               std::vector<uint8_t>* raw) {
    const size_t C = order.size(), elem = type_bytes(type), run = size_t(width) * elem;
    raw->resize(run * C * size_t(height));
    uint8_t* dst = raw->data();
    for (int y = 0; y < height; ++y) {
        const float* row = src + size_t(y) * stride;
        for (int c : order) {
            for (int x = 0; x < width; ++x) {
                const float v = row[size_t(x) * C + size_t(c)];
                if (type == EXR_PIXEL_HALF) {
                    const uint16_t h = Imath::half(v).bits();
                    std::memcpy(dst + size_t(x) * 2, &h, 2);
                } else if (type == EXR_PIXEL_FLOAT) {
                    std::memcpy(dst + size_t(x) * 4, &v, 4);
                } else {
                    const uint32_t u = uint32_t(v);
                    std::memcpy(dst + size_t(x) * 4, &u, 4);
                }
            }
            dst += run;
        }
    }
}

void pack_rows(const uint32_t* src, size_t stride, int width, int height,
               const std::vector<int>& order, std::vector<uint8_t>* raw) {
    const size_t C = order.size(), run = size_t(width) * 4;
    raw->resize(run * C * size_t(height));
    uint8_t* dst = raw->data();
    for (int y = 0; y < height; ++y) {
        const uint32_t* row = src + size_t(y) * stride;
        for (int c : order) {
            for (int x = 0; x < width; ++x)
                std::memcpy(dst + size_t(x) * 4, &row[size_t(x) * C + size_t(c)], 4);
            dst += run;
        }
    }
}

namespace {

// The chunks of a level (tiles, row-major) or of a scanline image (bands), each
// packed by `pack` and compressed in parallel, then written in order. The first
// failing chunk's error (in chunk order, thread-independent).
template <class Pack>
Status write_chunks(ExrCoreWriter& w, int width, int height, int lx, int ly,
                    const Executor& exec, Pack pack) {
    const auto& L = w.layout();
    const int cw = L.tiled ? L.tile_w : width;
    const int ch = L.tiled ? L.tile_h : w.scanlines_per_chunk();
    const int nx = (width + cw - 1) / cw, ny = (height + ch - 1) / ch;
    // One chunk row at a time bounds the compressed bytes held to one row's.
    std::vector<std::vector<uint8_t>> stored(static_cast<size_t>(nx));
    std::vector<Status> status(static_cast<size_t>(nx));
    for (int ty = 0; ty < ny; ++ty) {
        exec.parallel_for(0, size_t(nx), 1, [&](size_t t0, size_t t1) {
            std::vector<uint8_t> raw;
            for (size_t t = t0; t < t1; ++t) {
                const int x0 = int(t) * cw, y0 = ty * ch;
                pack(x0, y0, std::min(cw, width - x0), std::min(ch, height - y0), &raw);
                status[t] = L.tiled ? w.encode_tile(int(t), ty, lx, ly, raw, &stored[t])
                                    : w.encode_scanlines(y0, raw, &stored[t]);
            }
        });
        for (int tx = 0; tx < nx; ++tx) {
            if (!status[size_t(tx)]) return status[size_t(tx)];
            const Status s = L.tiled ? w.write_tile(tx, ty, lx, ly, stored[size_t(tx)])
                                     : w.write_scanlines(ty * ch, stored[size_t(tx)]);
            if (!s) return s;
        }
    }
    return {};
}

}  // namespace

Status write_level(ExrCoreWriter& w, const float* src, size_t stride, int width, int height,
                   int lx, int ly, const Executor& exec) {
    const size_t C = size_t(w.channels());
    return write_chunks(w, width, height, lx, ly, exec,
                        [&](int x0, int y0, int cw, int ch, std::vector<uint8_t>* raw) {
                            pack_rows(src + size_t(y0) * stride + size_t(x0) * C, stride,
                                      cw, ch, w.order(), w.layout().type, raw);
                        });
}

Status write_uint_image(ExrCoreWriter& w, const uint32_t* src, int width, int height,
                        const Executor& exec) {
    const size_t C = size_t(w.channels()), stride = size_t(width) * C;
    return write_chunks(w, width, height, 0, 0, exec,
                        [&](int x0, int y0, int cw, int ch, std::vector<uint8_t>* raw) {
                            pack_rows(src + size_t(y0) * stride + size_t(x0) * C, stride,
                                      cw, ch, w.order(), raw);
                        });
}

// ------------------------------------------------------------------------ reading

bool has_exr_magic(const std::string& path) {
    unsigned char b[4] = {};
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) return false;
    const size_t n = std::fread(b, 1, 4, f);
    std::fclose(f);
    return n == 4 && b[0] == 0x76 && b[1] == 0x2f && b[2] == 0x31 && b[3] == 0x01;
}

ExrCoreReader::~ExrCoreReader() {
    if (m_ctx) exr_finish(&m_ctx);
}

bool ExrCoreReader::open(const std::string& path) {
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = capture;
    init.user_data = &m_error;
    const exr_result_t rv = exr_start_read(&m_ctx, path.c_str(), &init);
    if (rv != EXR_ERR_SUCCESS) {
        if (m_error.empty()) m_error = exr_get_default_error_message(rv);
        if (m_ctx) exr_finish(&m_ctx);
        m_ctx = nullptr;
        return false;
    }
    int parts = 0;
    exr_get_count(m_ctx, &parts);
    if (parts != 1) {
        m_error = "a multi-part OpenEXR file";
        return false;
    }
    return true;
}

bool ExrCoreReader::tiled() const {
    exr_storage_t s = EXR_STORAGE_LAST_TYPE;
    return exr_get_storage(m_ctx, 0, &s) == 0 && s == EXR_STORAGE_TILED;
}

bool ExrCoreReader::tile_mode(exr_tile_level_mode_t* mode,
                              exr_tile_round_mode_t* round) const {
    uint32_t tw = 0, th = 0;
    return tiled() && exr_get_tile_descriptor(m_ctx, 0, &tw, &th, mode, round) == 0;
}

int ExrCoreReader::levels_x() const {
    int32_t n = 1;
    if (tiled()) exr_get_tile_levels(m_ctx, 0, &n, nullptr);
    return n;
}

int ExrCoreReader::levels_y() const {
    int32_t n = 1;
    if (tiled()) exr_get_tile_levels(m_ctx, 0, nullptr, &n);
    return n;
}

bool ExrCoreReader::level_size(int lx, int ly, int* w, int* h) const {
    if (tiled()) return exr_get_level_sizes(m_ctx, 0, lx, ly, w, h) == 0;
    exr_attr_box2i_t dw{};
    if (lx != 0 || ly != 0 || exr_get_data_window(m_ctx, 0, &dw) != 0) return false;
    *w = dw.max.x - dw.min.x + 1;
    *h = dw.max.y - dw.min.y + 1;
    return true;
}

std::vector<std::string> ExrCoreReader::channel_names() const {
    const exr_attr_chlist_t* list = nullptr;
    std::vector<std::string> names;
    if (exr_get_channels(m_ctx, 0, &list) != 0 || !list) return names;
    for (int i = 0; i < list->num_channels; ++i)
        names.emplace_back(list->entries[i].name.str, size_t(list->entries[i].name.length));
    return names;
}

exr_pixel_type_t ExrCoreReader::channel_type(const std::string& name) const {
    const exr_attr_chlist_t* list = nullptr;
    if (exr_get_channels(m_ctx, 0, &list) != 0 || !list) return EXR_PIXEL_LAST_TYPE;
    for (int i = 0; i < list->num_channels; ++i)
        if (name ==
            std::string(list->entries[i].name.str, size_t(list->entries[i].name.length)))
            return list->entries[i].pixel_type;
    return EXR_PIXEL_LAST_TYPE;
}

const char* ExrCoreReader::string_attr(const char* name) const {
    const exr_attribute_t* a = nullptr;
    if (exr_get_attribute_by_name(m_ctx, 0, name, &a) != 0 || !a ||
        a->type != EXR_ATTR_STRING || !a->string)
        return nullptr;
    return a->string->str ? a->string->str : "";
}

bool ExrCoreReader::int_attr(const char* name, int* v) const {
    const exr_attribute_t* a = nullptr;
    if (exr_get_attribute_by_name(m_ctx, 0, name, &a) != 0 || !a || a->type != EXR_ATTR_INT)
        return false;
    *v = a->i;
    return true;
}

namespace {

// One sample of the raw chunk (little endian) as the destination type.
template <class T>
T sample(const uint8_t* p, exr_pixel_type_t t) {
    if (t == EXR_PIXEL_HALF) {
        uint16_t b;
        std::memcpy(&b, p, 2);
        Imath::half h;
        h.setBits(b);
        return T(float(h));
    }
    if (t == EXR_PIXEL_FLOAT) {
        float f;
        std::memcpy(&f, p, 4);
        return T(f);
    }
    uint32_t u;
    std::memcpy(&u, p, 4);
    return T(u);
}

// A decompressed chunk (per line, each file channel's run) at (x0, y0) of a level W
// wide into dst: file channel k to destination channel dest[k] of C (skipped: -1).
template <class T>
void unpack_chunk(const uint8_t* raw, const exr_chunk_info_t& ci, int x0, int y0, int W,
                  const std::vector<exr_pixel_type_t>& types, const std::vector<int>& dest,
                  size_t C, T* dst) {
    for (int y = 0; y < ci.height; ++y)
        for (size_t k = 0; k < types.size(); ++k) {
            const size_t e = type_bytes(types[k]);
            if (dest[k] >= 0) {
                T* out =
                    dst + (size_t(y0 + y) * size_t(W) + size_t(x0)) * C + size_t(dest[k]);
                for (int x = 0; x < ci.width; ++x)
                    out[size_t(x) * C] = sample<T>(raw + size_t(x) * e, types[k]);
            }
            raw += e * size_t(ci.width);
        }
}

}  // namespace

template <class T>
bool ExrCoreReader::read_level_as(int lx, int ly, const std::vector<std::string>& names,
                                  T* dst, const Executor& exec) {
    int W = 0, H = 0;
    if (!level_size(lx, ly, &W, &H)) {
        m_error = "no such level";
        return false;
    }
    // File channel k (sorted) goes to destination channel dest[k] (or nowhere: -1).
    const std::vector<std::string> file = channel_names();
    std::vector<int> dest(file.size(), -1);
    std::vector<exr_pixel_type_t> types(file.size());
    for (size_t k = 0; k < file.size(); ++k) {
        types[k] = channel_type(file[k]);
        const auto it = std::find(names.begin(), names.end(), file[k]);
        if (it != names.end()) dest[k] = int(it - names.begin());
    }
    const bool is_tiled = tiled();
    exr_attr_box2i_t dw{};
    exr_get_data_window(m_ctx, 0, &dw);
    int32_t cw = W, ch = 1;
    if (is_tiled)
        exr_get_tile_sizes(m_ctx, 0, lx, ly, &cw, &ch);
    else
        exr_get_scanlines_per_chunk(m_ctx, 0, &ch);
    const int nx = (W + cw - 1) / cw, ny = (H + ch - 1) / ch;
    const size_t C = names.size();
    std::vector<std::string> errors(size_t(nx) * size_t(ny));
    exec.parallel_for(0, errors.size(), 1, [&](size_t i0, size_t i1) {
        for (size_t i = i0; i < i1; ++i) {
            const int tx = int(i % size_t(nx)), ty = int(i / size_t(nx));
            exr_chunk_info_t ci{};
            exr_result_t rv =
                is_tiled ? exr_read_tile_chunk_info(m_ctx, 0, tx, ty, lx, ly, &ci)
                         : exr_read_scanline_chunk_info(m_ctx, 0, dw.min.y + ty * ch, &ci);
            exr_decode_pipeline_t dec{};  // EXR_DECODE_PIPELINE_INITIALIZER: all zero
            if (rv == EXR_ERR_SUCCESS) rv = exr_decoding_initialize(m_ctx, 0, &ci, &dec);
            if (rv == EXR_ERR_SUCCESS)
                rv = exr_decoding_choose_default_routines(m_ctx, 0, &dec);
            if (rv == EXR_ERR_SUCCESS) {
                dec.unpack_and_convert_fn = nullptr;  // read and decompress only
                rv = exr_decoding_run(m_ctx, 0, &dec);
            }
            const auto* raw = static_cast<const uint8_t*>(dec.unpacked_buffer);
            size_t need = 0;
            for (exr_pixel_type_t t : types) need += type_bytes(t);
            need *= size_t(ci.width) * size_t(ci.height);
            if (rv == EXR_ERR_SUCCESS && (!raw || size_t(ci.unpacked_size) < need))
                rv = EXR_ERR_CORRUPT_CHUNK;
            if (rv != EXR_ERR_SUCCESS) {
                errors[i] = std::string("chunk ") + std::to_string(tx) + "," +
                            std::to_string(ty) + ": " + exr_get_default_error_message(rv);
            } else {
                unpack_chunk(raw, ci, tx * cw, ty * ch, W, types, dest, C, dst);
            }
            exr_decoding_destroy(m_ctx, &dec);
        }
    });
    for (const std::string& e : errors)
        if (!e.empty()) {
            m_error = e;
            return false;
        }
    return true;
}

bool ExrCoreReader::read_level(int lx, int ly, const std::vector<std::string>& names,
                               float* dst, const Executor& exec) {
    return read_level_as(lx, ly, names, dst, exec);
}

bool ExrCoreReader::read_level(int lx, int ly, const std::vector<std::string>& names,
                               uint32_t* dst, const Executor& exec) {
    return read_level_as(lx, ly, names, dst, exec);
}

}  // namespace texkit::detail
