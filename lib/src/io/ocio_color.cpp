#include <OpenColorIO/OpenColorIO.h>

#include <cstdlib>
#include <mutex>

#include "io/ocio_bridge.h"

namespace OCIO = OCIO_NAMESPACE;

namespace texkit::detail {

struct OcioProcessor {
    OCIO::ConstCPUProcessorRcPtr cpu;
};

namespace {
// The $OCIO config, loaded once per distinct value of $OCIO; null when $OCIO is unset
// or fails to load (`why` then says which).
OCIO::ConstConfigRcPtr env_config(std::string* why) {
    static std::mutex mutex;
    static std::string loaded_from;
    static bool loaded = false;
    static OCIO::ConstConfigRcPtr config;
    static std::string error;
    std::lock_guard<std::mutex> lock(mutex);
    const char* env = std::getenv("OCIO");
    const std::string path = env ? env : "";
    if (!loaded || path != loaded_from) {
        loaded = true;
        loaded_from = path;
        config.reset();
        error.clear();
        if (path.empty()) {
            error = "no $OCIO config is set";
        } else {
            try {
                config = OCIO::Config::CreateFromFile(path.c_str());
            } catch (const OCIO::Exception& e) {
                error = std::string("cannot load the $OCIO config: ") + e.what();
            }
        }
    }
    if (why) *why = error;
    return config;
}

std::string resolve(const std::string& name) {
    if (name == "linear") return OCIO::ROLE_SCENE_LINEAR;
    return name;
}
}  // namespace

Result<std::shared_ptr<const OcioProcessor>> make_ocio_processor(const std::string& from,
                                                                 const std::string& to) {
    std::string why;
    auto config = env_config(&why);
    if (!config)
        return Error{ErrorCode::InvalidArgument,
                     "unknown colour space '" + (from == "linear" ? to : from) + "' (" +
                         why + "; built-in spaces are srgb, linear, data, gammaN)"};
    try {
        auto proc = config->getProcessor(resolve(from).c_str(), resolve(to).c_str());
        auto p = std::make_shared<OcioProcessor>();
        p->cpu = proc->getOptimizedCPUProcessor(OCIO::BIT_DEPTH_F32, OCIO::BIT_DEPTH_F32,
                                                OCIO::OPTIMIZATION_DEFAULT);
        return std::shared_ptr<const OcioProcessor>(p);
    } catch (const OCIO::Exception& e) {
        return Error{ErrorCode::InvalidArgument, "OpenColorIO cannot convert '" + from +
                                                     "' to '" + to + "': " + e.what()};
    }
}

void ocio_apply_rgb(const OcioProcessor& p, float* pixels, size_t count, int channels) {
    if (count == 0) return;
    const ptrdiff_t xstride = ptrdiff_t(channels) * ptrdiff_t(sizeof(float));
    OCIO::PackedImageDesc desc(pixels, long(count), 1, 3, OCIO::BIT_DEPTH_F32,
                               ptrdiff_t(sizeof(float)), xstride,
                               xstride * ptrdiff_t(count));
    p.cpu->apply(desc);
}

bool ocio_has_colorspace(const std::string& name) {
    auto config = env_config(nullptr);
    return config && config->getColorSpace(name.c_str()) != nullptr;
}

}  // namespace texkit::detail
