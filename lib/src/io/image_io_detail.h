// Private: what image_io.cpp shares with the native readers (native_readers.cpp) and
// with the tests of private parts.
#pragma once

#include <memory>
#include <span>
#include <string>
#include <type_traits>

#include "io/oiio_module.h"
#include "texkit/core/exec.h"
#include "texkit/io/io.h"

namespace texkit::detail {

// ImageSpec::attribute() on the plain spec (image_io.cpp, the native readers): the
// last call for a name is its value (OIIO replaces in place); int, float or string.
inline void set_attr(oiio_module::Spec& s, oiio_module::Attribute a) {
    for (oiio_module::Attribute& b : s.attributes)
        if (b.name == a.name) {
            b = std::move(a);
            return;
        }
    s.attributes.push_back(std::move(a));
}
template <class T>
inline void set_attr(oiio_module::Spec& s, const std::string& name, const T& v) {
    oiio_module::Attribute a;
    a.name = name;
    if constexpr (std::is_same_v<T, int>) {
        a.kind = oiio_module::Attribute::Kind::Int;
        a.i = v;
    } else if constexpr (std::is_same_v<T, float>) {
        a.kind = oiio_module::Attribute::Kind::Float;
        a.f = v;
    } else {
        a.s = v;  // a string
    }
    set_attr(s, std::move(a));
}

// ImageInfo from a spec as OIIO describes the file (oiio_module::Spec): the native
// readers fill a Spec the way OIIO's plugin would and go through this same code, so
// both paths describe a file alike (colour space, alpha, tags in ImageDescription).
void fill_image_info(const oiio_module::Spec& spec, const std::string& path,
                     const char* format, ImageInfo& info);

// The ReadLimits and shape checks every reader applies to the header before decoding
// (deep, volume, no pixels, channel count, pixel and float-byte limits).
Status check_spec_limits(const std::string& path, const oiio_module::Spec& spec,
                         const ReadLimits& limits);

// A reader for `path` (of OIIO format name `format`, from the sniffed magic number)
// that needs no OpenImageIO, or a null pointer when the native readers do not cover
// this file (then OIIO reads it); an error when the file is damaged in a way the
// native reader is sure of.
// ImageReader::open with an Executor (may be null; else it must outlive the reader)
// that the readers may decode with in parallel (OpenEXR chunks: io/exr_reader.h); the
// rows are the same for any thread count.
Result<std::unique_ptr<ImageReader>> open_image_reader(const std::string& path,
                                                       const ReadLimits& limits,
                                                       const Executor* exec);

// `exec` (may be null) as in open_image_reader.
Result<std::unique_ptr<ImageReader>> open_native_reader(const std::string& path,
                                                        const std::string& format,
                                                        const ReadLimits& limits,
                                                        const Executor* exec = nullptr);

// The reader OpenImageIO (the module) gives `path`, bypassing the native readers: what
// the native readers must describe alike (tests).
Result<std::unique_ptr<ImageReader>> open_oiio_reader(const std::string& path,
                                                      const ReadLimits& limits = {});

// The readers' common errors: rows [y0, y1) failed to decode (InputUnreadable,
// "PATH: cannot read rows Y0-Y1' (truncated or corrupt file?)[: WHAT]"), and a seek to
// a subimage / level the file does not have (InvalidArgument).
Status rows_error(const std::string& path, int y0, int y1, const std::string& what);
Status no_subimage_error(const std::string& path, int subimage, int miplevel);
// ImageReader::seek of a file with one image (PNG, JPEG, HDR): subimage 0 level 0 is
// fine, anything else no_subimage_error.
Status seek_single_image(const std::string& path, int subimage, int miplevel);

// Bytes of one sample of `type` (Auto: 0).
size_t pixel_type_size(PixelType type);
// n floats stored as `type` (not Auto), as OIIO converts float: u8 / u16 round
// clamp(v, 0, 1) * 255 / 65535 to nearest, half rounds to nearest.
void store_floats_as(PixelType type, const float* v, size_t n, void* out);

// The output formats OpenImageIO writes (see the table in image_io.cpp).
struct OutputFormat {
    const char* name;        // OIIO plugin name
    const char* extensions;  // space-separated, lower case
    bool tiles, mipmap, multiimage;
};
std::span<const OutputFormat> output_formats();
const OutputFormat* output_format_of(const std::string& path);  // nullptr: unknown

}  // namespace texkit::detail
