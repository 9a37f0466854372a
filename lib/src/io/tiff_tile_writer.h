// Private: the streaming tiled TIFF mip writer (tiff_tile_writer.cpp), created through
// StreamingMipWriter::create for .tif/.tiff paths with zip or no compression.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "texkit/core/exec.h"
#include "texkit/io/io.h"

namespace texkit::detail {

// True when the writer below takes these options: compression "", zip, deflate or none,
// and tile sides that are multiples of 16 (TIFF's rule).
bool tiff_streaming_supported(const TextureWriteOptions& options);

// TIFF keeps no string attribute of its own: the texkit:* tags and oiio:ColorSpace of a
// TIFF output go into its ImageDescription, one "key=value" line each after the
// caller's own description (see image_io.cpp's reader, which takes them back). Returns
// the ImageDescription to write ("" when there is nothing to say).
std::string tiff_description_with_tags(
    std::string description, const std::vector<std::pair<std::string, std::string>>& tags);

Result<std::unique_ptr<StreamingMipWriter>> create_tiff_mip_writer(
    const std::string& path, int width, int height, int channels,
    const TextureWriteOptions& options, const Executor& exec);

}  // namespace texkit::detail
