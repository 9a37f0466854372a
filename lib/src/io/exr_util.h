// Private helpers shared by the files that write OpenEXR through the OpenEXR API
// (exr_mip_writer.cpp, texture_files.cpp, envmap_io.cpp).
#pragma once

#include <OpenEXR/ImfCompression.h>

#include <optional>
#include <string>

#include "util.h"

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

inline const char* exr_compression_names() {
    return "none, rle, zips, zip, piz, pxr24, b44, b44a, dwaa, dwab";
}

}  // namespace texkit::detail
