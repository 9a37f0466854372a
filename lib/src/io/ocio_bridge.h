// Private bridge to OpenColorIO for core/color.cpp (implemented in ocio_bridge.cpp
// over texkit_ocio, the runtime-loaded module that holds every OCIO call:
// ocio_module.h). Colour spaces here are names in the $OCIO config; "linear" stands
// for the config's scene_linear role. The module is loaded on the first
// make_ocio_processor call with $OCIO set (once per process, thread-safe); the
// built-in spaces never load it.
#pragma once

#include <cstddef>
#include <memory>
#include <string>

#include "io/ocio_module.h"
#include "texkit/core/result.h"

namespace texkit::detail {

using OcioProcessor = ocio_module::Processor;
// Fails with InvalidArgument when $OCIO is unset, its config does not load, a name is
// not in the config, or the module cannot be loaded (one line naming every path tried
// and the loader's error; the built-in spaces still work without it).
Result<std::shared_ptr<const OcioProcessor>> make_ocio_processor(const std::string& from,
                                                                 const std::string& to);
// Converts the first three channels of `count` pixels, `channels` floats apart.
inline void ocio_apply_rgb(const OcioProcessor& p, float* pixels, size_t count,
                           int channels) {
    p.apply_rgb(pixels, count, channels);
}

}  // namespace texkit::detail
