// texgen's subcommands register through the shared registry (common/subcommand.h).
#pragma once

#include "common/subcommand.h"

namespace texgen {
using texkit_cli::register_subcommand;
using texkit_cli::SubcommandDef;
}  // namespace texgen
