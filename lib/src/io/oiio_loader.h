// Private: finds and dlopen()s texkit_oiio, the module that holds every OpenImageIO
// call (oiio_module.h), once per process, on the first call that needs OIIO.
#pragma once

#include <string>

#include "io/oiio_module.h"
#include "texkit/core/result.h"

namespace texkit::detail {

// The loaded module, or nullptr when it cannot be loaded; then *why (if given) is one
// line naming every path tried, the loader's error and the formats texkit still reads
// and writes without it. Thread-safe (std::call_once); the first call costs the
// dynamic loading of OIIO and its dependencies (~0.3 s, ~100 MiB on Debian 12), later
// calls nothing. Search order (module_loader.h): $TEXKIT_OIIO_MODULE alone when set;
// else libtexkit_oiio.so in DIR/texkit/ then DIR/, DIR holding libtexkit; then the
// build tree's path compiled in.
oiio_module::Module* oiio_module_or_null(std::string* why = nullptr);

// The module, or `code` (InputUnreadable for a reader, OutputError for a writer) with
// "PATH: " and the loader's line.
Result<oiio_module::Module*> need_oiio_module(const std::string& path, ErrorCode code);

}  // namespace texkit::detail
