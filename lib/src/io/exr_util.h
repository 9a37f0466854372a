// Private helpers shared by the files that write OpenEXR through OpenEXR's Core API
// (exr_mip_writer.cpp, texture_files.cpp, envmap_io.cpp; io/exr_core.h).
#pragma once

#include <OpenEXR/openexr.h>

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/util.h"
#include "texkit/core/image.h"
#include "texkit/core/result.h"
#include "texkit/io/io.h"

namespace texkit::detail {

// OpenEXR compression by the names OIIO and maketx use ("" means zip).
inline std::optional<exr_compression_t> exr_compression(const std::string& name) {
    const std::string n = lower(name);
    if (n.empty() || n == "zip") return EXR_COMPRESSION_ZIP;
    if (n == "none") return EXR_COMPRESSION_NONE;
    if (n == "rle") return EXR_COMPRESSION_RLE;
    if (n == "zips") return EXR_COMPRESSION_ZIPS;
    if (n == "piz") return EXR_COMPRESSION_PIZ;
    if (n == "pxr24") return EXR_COMPRESSION_PXR24;
    if (n == "b44") return EXR_COMPRESSION_B44;
    if (n == "b44a") return EXR_COMPRESSION_B44A;
    if (n == "dwaa") return EXR_COMPRESSION_DWAA;
    if (n == "dwab") return EXR_COMPRESSION_DWAB;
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
// exr_mip_writer.cpp. Only the files still written through OpenEXR's C++ library use
// it (rip-maps, b44/dwa chains); the Core API writers compress on the job's Executor.
int exr_threads(int threads);

// A scanline lat-long OpenEXR (the `envmap` attribute set to latlong) written through
// OpenEXR's C++ library into `file`, for the codecs OpenEXR 3.1.5's Core API cannot
// write (b44 and b44a give wrong pixels there; dwaa and dwab are not implemented):
// envmap_io.cpp writes every other codec through the Core API. `names` in the image's
// channel order; half unless `full`; attrs as string attributes. OutputError with
// OpenEXR's message. Defined in exr_mip_writer.cpp (the other C++ API writer).
Status write_latlong_exr_cpp(const std::string& file, ConstImageView img,
                             const std::vector<std::string>& names, bool full,
                             exr_compression_t compression,
                             const std::vector<std::pair<std::string, std::string>>& attrs);

inline const char* exr_compression_names() {
    return "none, rle, zips, zip, piz, pxr24, b44, b44a, dwaa, dwab";
}

}  // namespace texkit::detail
