// Private: the narrow interface between libtexkit and texkit_oiio, the runtime-loaded
// module that holds every OpenImageIO call (oiio_module.cpp, built as
// libtexkit_oiio.so). Why a module: Debian's OIIO pulls ~260 shared libraries (FFmpeg,
// cairo, LibRaw, DCMTK, OpenVDB, ...) that cost every process ~0.3 s and ~130 MiB in
// the dynamic loader before main; glibc cannot defer a DT_NEEDED library, so libtexkit
// does not link OIIO and dlopen()s the module on the first file that needs it
// (oiio_loader.h). PNG, JPEG, OpenEXR and the written formats never load it.
//
// Rules of the boundary: this header is self-contained (standard library only, all
// inline), so the module needs none of libtexkit's out-of-line symbols and never links
// it (a process would otherwise hold two copies of texkit). Across the boundary go
// plain data (Spec, Attribute) and the abstract Input/Output classes, whose objects the
// module allocates and deletes (virtual destructors). Both sides are built from the
// same tree with the same compiler and standard library; kAbiVersion guards against
// a stale module.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace texkit::oiio_module {

inline constexpr int kAbiVersion = 1;

// OIIO::TypeDesc base types texkit meets; Other for anything else (read as float).
enum class BaseType : int {
    UInt8,
    Int8,
    UInt16,
    Int16,
    Half,
    UInt32,
    Int32,
    Float,
    Double,
    Other
};

// One ImageSpec::attribute() call. Outputs replay them in order (OIIO replaces a name
// already set in place), so file bytes match a direct OIIO caller's; inputs list the
// string, int and float attributes of the file in OIIO's order.
struct Attribute {
    enum class Kind : int { String, Int, Float } kind = Kind::String;
    std::string name;
    std::string s;
    int i = 0;
    float f = 0;
};

// The parts of an OIIO ImageSpec texkit uses. Outputs: x, y, deep and depth ignored;
// a constructed ImageSpec(width, height, nchannels, format), then tiles, names, alpha,
// attributes.
struct Spec {
    int x = 0, y = 0, z = 0, width = 0, height = 0, depth = 1, nchannels = 0;
    int tile_width = 0, tile_height = 0;
    BaseType format = BaseType::Float;
    bool deep = false;
    std::vector<std::string> channel_names;
    int alpha_channel = -1;
    std::vector<Attribute> attributes;
};

// An open OIIO ImageInput. Strides in bytes; `type` is what the caller's buffer holds.
class Input {
public:
    virtual ~Input() = default;
    virtual const char* format_name() const = 0;
    virtual bool seek_subimage(int subimage, int miplevel) = 0;
    virtual Spec spec() const = 0;  // of the current subimage / level
    virtual bool read_scanlines(int subimage, int miplevel, int y0, int y1, int nchannels,
                                BaseType type, void* data, int64_t xstride,
                                int64_t ystride) = 0;
    virtual bool read_tiles(int subimage, int miplevel, int x0, int x1, int y0, int y1,
                            int z0, int z1, int nchannels, BaseType type, void* data) = 0;
    virtual bool has_error() const = 0;
    virtual std::string geterror() = 0;  // clears it
};

// An OIIO ImageOutput (from the file name's extension). Pixels given as float.
class Output {
public:
    enum class Mode : int { Create, AppendSubimage, AppendMIPLevel };
    virtual ~Output() = default;
    virtual const char* format_name() const = 0;
    virtual bool supports(const char* feature) const = 0;
    // Mode::Create with several specs declares that many subimages up front.
    virtual bool open(const std::string& path, const std::vector<Spec>& specs,
                      Mode mode) = 0;
    virtual bool write_image(const float* data, int64_t xstride, int64_t ystride) = 0;
    virtual bool write_tiles(int x0, int x1, int y0, int y1, const float* data,
                             int64_t xstride, int64_t ystride) = 0;
    virtual bool close() = 0;
    virtual std::string geterror() = 0;
};

class Module {
public:
    virtual int abi_version() const = 0;
    // Opens `path` with the plugin of `format` only (no fallback to other plugins),
    // asking for straight alpha as stored. nullptr with *error set on failure.
    virtual std::unique_ptr<Input> open_input(const std::string& path,
                                              const std::string& format,
                                              std::string* error) = 0;
    // The writer for `path`'s extension; nullptr when OIIO has none.
    virtual std::unique_ptr<Output> create_output(const std::string& path) = 0;
    virtual std::string global_error() = 0;  // OIIO::geterror(), clears it

protected:
    ~Module() = default;  // a static object of the module
};

}  // namespace texkit::oiio_module

// The module's one exported symbol.
extern "C" {
using texkit_oiio_module_fn = texkit::oiio_module::Module* (*)();
texkit::oiio_module::Module* texkit_oiio_module();
}
