// The text syntax of texgen noise's --ramp: "0:#000000,0.5:#ff8000,1:#ffffff", stops
// without positions evenly spaced ("#000000,#ffffff"), or a named preset
// (grey|terrain|fire). The library takes the parsed stops (texkit::RampStop,
// texkit/noise/noise.h); the syntax is the CLI's.
#pragma once

#include <string_view>
#include <vector>

#include "texkit/core/result.h"
#include "texkit/noise/noise.h"

namespace texkit_cli {

// Colours are taken as written (hex / 255, no colour conversion); positions must be
// in [0,1] and increase. InvalidArgument naming --ramp and the bad part otherwise.
texkit::Result<std::vector<texkit::RampStop>> parse_ramp(std::string_view text);

}  // namespace texkit_cli
