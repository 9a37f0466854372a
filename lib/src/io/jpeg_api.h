// Private: libjpeg-turbo's TurboJPEG API, opened with dlopen() on the first JPEG texkit
// reads natively (jpeg_reader.h), not linked: linking it cost every process ~1.1 ms of
// start-up, and only JPEG inputs use it. The calls go through this table of
// TurboJPEG's own functions and types (turbojpeg.h is only included).
#pragma once

#include <turbojpeg.h>

#include <string>

namespace texkit::detail {

struct JpegApi {
    decltype(&::tjInitDecompress) InitDecompress;
    decltype(&::tjDecompressHeader3) DecompressHeader3;
    decltype(&::tjDecompress2) Decompress2;
    decltype(&::tjGetErrorStr2) GetErrorStr2;
    decltype(&::tjDestroy) Destroy;
};

// The table, loaded once per process (shared_library.h): TEXKIT_TURBOJPEG_SONAME
// (libturbojpeg.so.0 on Debian 12). nullptr with *why = "cannot load libturbojpeg
// (dlerror)" when it cannot be loaded or lacks a function.
const JpegApi* jpeg_api(std::string* why);

}  // namespace texkit::detail
