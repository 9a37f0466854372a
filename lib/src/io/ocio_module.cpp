// texkit_ocio: every OpenColorIO call, in the module libtexkit opens on the first
// conversion that needs a colour space of an $OCIO config (ocio_module.h). Links OCIO
// and nothing of texkit.
#include "io/ocio_module.h"

#include <OpenColorIO/OpenColorIO.h>

#include <mutex>

namespace OCIO = OCIO_NAMESPACE;

namespace {

using texkit::ocio_module::Module;
using texkit::ocio_module::Processor;

class OcioProcessor final : public Processor {
public:
    explicit OcioProcessor(OCIO::ConstCPUProcessorRcPtr cpu) : m_cpu(std::move(cpu)) {}
    void apply_rgb(float* pixels, size_t count, int channels) const override {
        if (count == 0) return;
        const ptrdiff_t xstride = ptrdiff_t(channels) * ptrdiff_t(sizeof(float));
        OCIO::PackedImageDesc desc(pixels, long(count), 1, 3, OCIO::BIT_DEPTH_F32,
                                   ptrdiff_t(sizeof(float)), xstride,
                                   xstride * ptrdiff_t(count));
        m_cpu->apply(desc);
    }

private:
    OCIO::ConstCPUProcessorRcPtr m_cpu;
};

std::string resolve(const std::string& name) {
    if (name == "linear") return OCIO::ROLE_SCENE_LINEAR;
    return name;
}

class OcioModule final : public Module {
public:
    int abi_version() const override { return texkit::ocio_module::kAbiVersion; }

    bool load_config(const std::string& path, std::string* error) override {
        std::lock_guard<std::mutex> lock(m_mutex);
        return config_locked(path, error) != nullptr;
    }

    std::shared_ptr<const Processor> make_processor(const std::string& path,
                                                    const std::string& from,
                                                    const std::string& to,
                                                    std::string* error) override {
        std::lock_guard<std::mutex> lock(m_mutex);
        OCIO::ConstConfigRcPtr config = config_locked(path, error);
        if (!config) return nullptr;
        try {
            auto proc = config->getProcessor(resolve(from).c_str(), resolve(to).c_str());
            return std::make_shared<OcioProcessor>(proc->getOptimizedCPUProcessor(
                OCIO::BIT_DEPTH_F32, OCIO::BIT_DEPTH_F32, OCIO::OPTIMIZATION_DEFAULT));
        } catch (const OCIO::Exception& e) {
            if (error) *error = e.what();
            return nullptr;
        }
    }

private:
    // The config of `path`, loaded once per distinct path (the last one is kept).
    OCIO::ConstConfigRcPtr config_locked(const std::string& path, std::string* error) {
        if (!m_loaded || path != m_path) {
            m_loaded = true;
            m_path = path;
            m_config.reset();
            m_error.clear();
            try {
                m_config = OCIO::Config::CreateFromFile(path.c_str());
            } catch (const OCIO::Exception& e) {
                m_error = std::string("cannot load the $OCIO config: ") + e.what();
            }
        }
        if (!m_config && error) *error = m_error;
        return m_config;
    }

    std::mutex m_mutex;
    bool m_loaded = false;
    std::string m_path, m_error;
    OCIO::ConstConfigRcPtr m_config;
};

}  // namespace

extern "C" __attribute__((visibility("default"))) texkit::ocio_module::Module*
texkit_ocio_module() {
    static OcioModule module;
    return &module;
}
