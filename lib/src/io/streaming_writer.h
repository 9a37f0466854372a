// Private: the streaming mip writers with the caller's Executor (make_texture.cpp).
// The public StreamingMipWriter::create (texkit/io/io.h) compresses on one thread;
// these compress each tile row's tiles in parallel on `exec`, which must outlive the
// writer. The file's bytes do not depend on exec's thread count.
#pragma once

#include <memory>
#include <string>

#include "texkit/core/exec.h"
#include "texkit/io/io.h"

namespace texkit::detail {

// OpenEXR (every codec; zip/zips through our codec stage, none/rle/piz/pxr24 through
// the Core API's, b44/dwa through the C++ API) or tiled TIFF through
// libtiff (zip or none, tile sides multiples of 16): level 0 goes into the file, the
// compressed tiles of levels 1.. into a temporary beside it until commit() writes
// their directories in order.
Result<std::unique_ptr<StreamingMipWriter>> create_streaming_mip_writer(
    const std::string& path, int width, int height, int channels,
    const TextureWriteOptions& options, const Executor& exec);

// True when create_streaming_mip_writer takes `path` (by extension) with these options.
bool streaming_mips_supported(const std::string& path, const TextureWriteOptions& options);

}  // namespace texkit::detail
