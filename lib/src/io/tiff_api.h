// Private: libtiff, opened with dlopen() on the first TIFF texkit writes or reads back,
// not linked. libtiff and what Debian's build of it pulls (webp, lzma, Lerc, jbig,
// libjpeg) cost every process ~1.8 ms of start-up, and only TIFF outputs use it (TIFF
// input goes through OIIO). The calls go through this table of libtiff's own
// functions, with libtiff's own types (tiffio.h is only included, never linked).
#pragma once

#include <tiffio.h>

#include <string>

namespace texkit::detail {

struct TiffApi {
    decltype(&::TIFFOpen) Open;
    decltype(&::TIFFOpenExt) OpenExt;
    decltype(&::TIFFOpenOptionsAlloc) OpenOptionsAlloc;
    decltype(&::TIFFOpenOptionsFree) OpenOptionsFree;
    decltype(&::TIFFOpenOptionsSetErrorHandlerExtR) OpenOptionsSetErrorHandlerExtR;
    decltype(&::TIFFOpenOptionsSetWarningHandlerExtR) OpenOptionsSetWarningHandlerExtR;
    decltype(&::TIFFClose) Close;
    decltype(&::TIFFSetField) SetField;
    decltype(&::TIFFGetField) GetField;
    decltype(&::TIFFGetFieldDefaulted) GetFieldDefaulted;
    decltype(&::TIFFNumberOfDirectories) NumberOfDirectories;
    decltype(&::TIFFCreateDirectory) CreateDirectory;
    decltype(&::TIFFCreateEXIFDirectory) CreateEXIFDirectory;
    decltype(&::TIFFWriteCustomDirectory) WriteCustomDirectory;
    decltype(&::TIFFWriteDirectory) WriteDirectory;
    decltype(&::TIFFRewriteDirectory) RewriteDirectory;
    decltype(&::TIFFWriteRawTile) WriteRawTile;
};

// The table, loaded once per process (thread-safe; RTLD_NOW | RTLD_LOCAL, never
// unloaded): the soname the build found (TEXKIT_LIBTIFF_SONAME, libtiff.so.6 on
// Debian 12). nullptr with *why = "cannot load libtiff (SONAME: dlerror)" when it
// cannot be loaded or lacks a function.
const TiffApi* tiff_api(std::string* why);

}  // namespace texkit::detail
