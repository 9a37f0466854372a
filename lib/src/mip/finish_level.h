// Private: the per-level storage-form fix-ups shared by build_mip_chain, the rip-map
// builder and the streaming file writer. Not part of the installed API.
#pragma once

#include "texkit/core/exec.h"
#include "texkit/core/image.h"
#include "texkit/mip/mipmap.h"

namespace texkit {

// Un-premultiply, coverage scaling, renormalisation of one level. `filtered` holds
// premultiplied, unnormalised filter output; `out` receives the storage form (it may
// be the same image). coverage_target < 0 disables coverage scaling.
void finish_level(ConstImageView filtered, ImageView out, const MipmapOptions& options,
                  double coverage_target, const Executor& exec);

}  // namespace texkit
