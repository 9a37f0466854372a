// Private: the streaming tiled TIFF mip writer (tiff_tile_writer.cpp), created through
// StreamingMipWriter::create for .tif/.tiff paths with zip or no compression.
#pragma once

#include <memory>
#include <string>

#include "texkit/core/exec.h"
#include "texkit/io/io.h"

namespace texkit::detail {

// True when the writer below takes these options: compression "", zip, deflate or none,
// and tile sides that are multiples of 16 (TIFF's rule).
bool tiff_streaming_supported(const TextureWriteOptions& options);

Result<std::unique_ptr<StreamingMipWriter>> create_tiff_mip_writer(
    const std::string& path, int width, int height, int channels,
    const TextureWriteOptions& options, const Executor& exec);

}  // namespace texkit::detail
