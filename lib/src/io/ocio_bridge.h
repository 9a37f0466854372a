// Private bridge to OpenColorIO (implemented in ocio_color.cpp, the only file that
// includes OCIO headers). Colour spaces here are names in the $OCIO config; "linear"
// stands for the config's scene_linear role.
#pragma once

#include <cstddef>
#include <memory>
#include <string>

#include "texkit/core/result.h"

namespace texkit::detail {

struct OcioProcessor;
// Fails with InvalidArgument when $OCIO is unset or a name is not in the config.
Result<std::shared_ptr<const OcioProcessor>> make_ocio_processor(const std::string& from,
                                                                 const std::string& to);
// Converts the first three channels of `count` pixels, `channels` floats apart.
void ocio_apply_rgb(const OcioProcessor& p, float* pixels, size_t count, int channels);
// True if $OCIO names a config that loads and has colour space `name`.
bool ocio_has_colorspace(const std::string& name);

}  // namespace texkit::detail
