// Private: the narrow interface between libtexkit and texkit_ocio, the runtime-loaded
// module that holds every OpenColorIO call (ocio_module.cpp, built as
// libtexkit_ocio.so). Why a module: OpenColorIO and what it pulls (yaml-cpp, expat,
// pystring) cost every process ~4 ms in the dynamic loader and OCIO's static
// initialisers, and almost no job uses OCIO (the built-in spaces srgb, linear, data and
// gammaN are texkit's own, core/color.cpp). libtexkit dlopen()s the module only when a
// conversion names another colour space and $OCIO is set (ocio_bridge.h).
//
// The rules of oiio_module.h hold: this header is self-contained (standard library
// only), the module never links libtexkit, objects the module makes are deleted by it
// (shared_ptr deleters and virtual destructors), kAbiVersion guards against a stale
// module.
#pragma once

#include <cstddef>
#include <memory>
#include <string>

namespace texkit::ocio_module {

inline constexpr int kAbiVersion = 1;

// An OCIO CPU processor (float RGB in, float RGB out). Thread-safe.
class Processor {
public:
    virtual ~Processor() = default;
    // Converts the first three channels of `count` pixels, `channels` floats apart.
    virtual void apply_rgb(float* pixels, size_t count, int channels) const = 0;
};

class Module {
public:
    virtual int abi_version() const = 0;
    // Loads the config file `config` (cached: the last path loaded is kept). False with
    // *error = "cannot load the $OCIO config: <OCIO's message>".
    virtual bool load_config(const std::string& config, std::string* error) = 0;
    // A processor of the config `config` from colour space `from` to `to` ("linear"
    // stands for the config's scene_linear role); nullptr with *error = OCIO's message.
    virtual std::shared_ptr<const Processor> make_processor(const std::string& config,
                                                            const std::string& from,
                                                            const std::string& to,
                                                            std::string* error) = 0;

protected:
    ~Module() = default;  // a static object of the module
};

}  // namespace texkit::ocio_module

// The module's one exported symbol.
extern "C" {
using texkit_ocio_module_fn = texkit::ocio_module::Module* (*)();
texkit::ocio_module::Module* texkit_ocio_module();
}
