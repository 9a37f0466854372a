// add_color_stats_to_file (texkit/io/texture_output.h): attributes added to the header of
// a finished tiled OpenEXR or TIFF, for writers whose header went out before level 0's
// pixels were seen.
#include <OpenEXR/openexr.h>
#include <tiffio.h>

#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <vector>

#include "io/tiff_api.h"
#include "texkit/io/texture_output.h"

namespace texkit {
namespace {

void exr_error(exr_const_context_t ctxt, exr_result_t code, const char* msg) {
    void* user = nullptr;
    if (exr_get_user_data(ctxt, &user) == EXR_ERR_SUCCESS && user)
        *static_cast<std::string*>(user) =
            std::string(exr_get_error_code_as_string(code)) + ": " + msg;
}

// Copies every chunk of `in` (a single-part tiled file), still compressed, into `out`
// whose header is `in`'s plus `attrs`. The chunk order is `in`'s level/tile order; the
// new file's line order attribute is `in`'s (tiles are addressed, not positional).
bool copy_exr_chunks(exr_context_t in, exr_context_t out,
                     const std::vector<std::pair<std::string, std::string>>& attrs) {
    int part = 0;
    exr_storage_t storage;
    if (exr_get_storage(in, 0, &storage) != 0 || storage != EXR_STORAGE_TILED ||
        exr_add_part(out, nullptr, EXR_STORAGE_TILED, &part) != 0 ||
        exr_copy_unset_attributes(out, 0, in, 0) != 0)
        return false;
    for (const auto& [k, v] : attrs)
        if (exr_attr_set_string(out, 0, k.c_str(), v.c_str()) != 0) return false;
    int32_t nx = 0, ny = 0;
    if (exr_write_header(out) != 0 || exr_get_tile_levels(in, 0, &nx, &ny) != 0)
        return false;
    std::vector<uint8_t> buf;
    uint32_t xs = 0, ys = 0;
    exr_tile_level_mode_t mode;
    exr_tile_round_mode_t round;
    if (exr_get_tile_descriptor(in, 0, &xs, &ys, &mode, &round) != 0) return false;
    for (int lx = 0; lx < nx; ++lx)
        for (int ly = 0; ly < ny; ++ly) {
            // One-level and mip-mapped files hold the diagonal only (lx == ly).
            if (mode != EXR_TILE_RIPMAP_LEVELS && lx != ly) continue;
            int32_t lw = 0, lh = 0, tw = 0, th = 0;
            if (exr_get_level_sizes(in, 0, lx, ly, &lw, &lh) != 0 ||
                exr_get_tile_sizes(in, 0, lx, ly, &tw, &th) != 0)
                continue;
            const int32_t cx = (lw + tw - 1) / tw, cy = (lh + th - 1) / th;
            for (int ty = 0; ty < cy; ++ty)
                for (int tx = 0; tx < cx; ++tx) {
                    exr_chunk_info_t ci;
                    if (exr_read_tile_chunk_info(in, 0, tx, ty, lx, ly, &ci) != 0)
                        return false;
                    buf.resize(size_t(ci.packed_size));
                    if (exr_read_chunk(in, 0, &ci, buf.data()) != 0 ||
                        exr_write_tile_chunk(out, 0, tx, ty, lx, ly, buf.data(),
                                             ci.packed_size) != 0)
                        return false;
                }
        }
    return true;
}

Status add_to_exr(const std::string& path,
                  const std::vector<std::pair<std::string, std::string>>& attrs) {
    std::string error;
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = exr_error;
    init.user_data = &error;
    AtomicFile copy(path);  // beside the file; replaces it only when complete
    exr_context_t in = nullptr, out = nullptr;
    bool ok = exr_start_read(&in, path.c_str(), &init) == EXR_ERR_SUCCESS &&
              exr_start_write(&out, copy.temp_path().c_str(), EXR_WRITE_FILE_DIRECTLY,
                              &init) == EXR_ERR_SUCCESS &&
              copy_exr_chunks(in, out, attrs);
    if (out) ok = exr_finish(&out) == EXR_ERR_SUCCESS && ok;
    if (in) exr_finish(&in);
    if (!ok)
        return {ErrorCode::OutputError, path + ": cannot add the colour statistics" +
                                            (error.empty() ? "" : ": " + error)};
    return copy.commit();
}

int tiff_error(TIFF*, void* user, const char* module, const char* fmt, va_list ap) {
    char buf[512];
    std::vsnprintf(buf, sizeof buf, fmt, ap);
    *static_cast<std::string*>(user) =
        std::string(module ? module : "libtiff") + ": " + buf;
    return 1;
}
int tiff_quiet(TIFF*, void*, const char*, const char*, va_list) {
    return 1;
}

// Directory 0's ImageDescription gets the "key=value" lines (OIIO's TIFF reader turns
// them back into attributes, as maketx writes them); TIFFRewriteDirectory writes the
// directory anew at the end of the file and relinks it, leaving the tiles in place.
Status add_to_tiff(const std::string& path,
                   const std::vector<std::pair<std::string, std::string>>& attrs) {
    std::string error;
    const detail::TiffApi* t = detail::tiff_api(&error);
    if (!t) return {ErrorCode::OutputError, path + ": " + error};
    TIFFOpenOptions* o = t->OpenOptionsAlloc();
    t->OpenOptionsSetErrorHandlerExtR(o, tiff_error, &error);
    t->OpenOptionsSetWarningHandlerExtR(o, tiff_quiet, nullptr);
    TIFF* tif = t->OpenExt(path.c_str(), "r+", o);
    t->OpenOptionsFree(o);
    if (!tif) return {ErrorCode::OutputError, path + ": cannot reopen: " + error};
    char* old = nullptr;
    std::string description;
    if (t->GetField(tif, TIFFTAG_IMAGEDESCRIPTION, &old) && old) description = old;
    for (const auto& [k, v] : attrs)
        description += (description.empty() ? "" : "\n") + k + "=" + v;
    const bool ok = t->SetField(tif, TIFFTAG_IMAGEDESCRIPTION, description.c_str()) &&
                    t->RewriteDirectory(tif);
    t->Close(tif);
    if (!ok)
        return {ErrorCode::OutputError,
                path + ": cannot add the colour statistics: " + error};
    return {};
}

}  // namespace

Status add_color_stats_to_file(const std::string& path, const PixelStats& stats) {
    const auto attrs = color_stat_attributes(stats);
    if (attrs.empty()) return {};
    unsigned char magic[4] = {};
    if (std::FILE* f = std::fopen(path.c_str(), "rb")) {
        const size_t n = std::fread(magic, 1, 4, f);
        std::fclose(f);
        if (n != 4) return {ErrorCode::OutputError, path + ": cannot read its header"};
    } else {
        return {ErrorCode::OutputError, path + ": cannot open"};
    }
    static const unsigned char kExr[4] = {0x76, 0x2f, 0x31, 0x01};
    if (std::memcmp(magic, kExr, 4) == 0) return add_to_exr(path, attrs);
    if ((magic[0] == 'I' && magic[1] == 'I') || (magic[0] == 'M' && magic[1] == 'M'))
        return add_to_tiff(path, attrs);
    return {ErrorCode::InvalidArgument,
            path + ": colour statistics are added to OpenEXR and TIFF files only"};
}

}  // namespace texkit
