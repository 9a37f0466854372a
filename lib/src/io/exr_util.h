// Private helpers shared by the files that write OpenEXR through the OpenEXR API
// (exr_mip_writer.cpp, texture_files.cpp, envmap_io.cpp).
#pragma once

#include <OpenEXR/ImfCompression.h>

#include <optional>
#include <string>

#include "core/util.h"
#include "texkit/core/result.h"
#include "texkit/io/io.h"

namespace texkit::detail {

// OpenEXR compression by the names OIIO and maketx use ("" means zip).
inline std::optional<Imf::Compression> exr_compression(const std::string& name) {
    const std::string n = lower(name);
    if (n.empty() || n == "zip") return Imf::ZIP_COMPRESSION;
    if (n == "none") return Imf::NO_COMPRESSION;
    if (n == "rle") return Imf::RLE_COMPRESSION;
    if (n == "zips") return Imf::ZIPS_COMPRESSION;
    if (n == "piz") return Imf::PIZ_COMPRESSION;
    if (n == "pxr24") return Imf::PXR24_COMPRESSION;
    if (n == "b44") return Imf::B44_COMPRESSION;
    if (n == "b44a") return Imf::B44A_COMPRESSION;
    if (n == "dwaa") return Imf::DWAA_COMPRESSION;
    if (n == "dwab") return Imf::DWAB_COMPRESSION;
    return std::nullopt;
}

// Refuses (ResourceLimit) a file whose OpenEXR or TIFF header, read from its first 64
// KiB without any codec, declares more than limits.max_pixels pixels or a side over
// kMaxImageDimension. Call it before opening an EXR with the OpenEXR API or OIIO: both
// allocate offset tables from the declared size while opening. Other formats, and
// headers it cannot find, pass (the checks after opening apply). Defined in image_io.cpp.
Status check_declared_size(const std::string& path, const ReadLimits& limits);

// The one thread rule for OpenEXR's (process-wide) compression pool, as Executor's:
// threads <= 0 means one per core, 1 means none (compress inline). Grows the global
// pool to at least that size (never shrinks it: another writer may be using it) and
// returns the numThreads to give an Imf output file (0 for inline). Defined in
// exr_mip_writer.cpp.
int exr_threads(int threads);

inline const char* exr_compression_names() {
    return "none, rle, zips, zip, piz, pxr24, b44, b44a, dwaa, dwab";
}

}  // namespace texkit::detail
