// texkit_oiio: every OpenImageIO call of texkit, built as the runtime-loaded module
// libtexkit_oiio.so (see oiio_module.h for why and for the rules of the boundary).
// A thin translation between OIIO's ImageInput/ImageOutput/ImageSpec and the plain
// data of oiio_module.h; it links OIIO and the standard library, never libtexkit.
#include "io/oiio_module.h"

#include <OpenImageIO/imageio.h>

namespace OIIO = OIIO_NAMESPACE;

namespace {

using namespace texkit::oiio_module;

OIIO::TypeDesc to_oiio(BaseType t) {
    switch (t) {
    case BaseType::UInt8: return OIIO::TypeDesc::UINT8;
    case BaseType::Int8: return OIIO::TypeDesc::INT8;
    case BaseType::UInt16: return OIIO::TypeDesc::UINT16;
    case BaseType::Int16: return OIIO::TypeDesc::INT16;
    case BaseType::Half: return OIIO::TypeDesc::HALF;
    case BaseType::UInt32: return OIIO::TypeDesc::UINT32;
    case BaseType::Int32: return OIIO::TypeDesc::INT32;
    case BaseType::Double: return OIIO::TypeDesc::DOUBLE;
    case BaseType::Float:
    case BaseType::Other: return OIIO::TypeDesc::FLOAT;
    }
    return OIIO::TypeDesc::FLOAT;
}

BaseType from_oiio(OIIO::TypeDesc t) {
    switch (t.basetype) {
    case OIIO::TypeDesc::UINT8: return BaseType::UInt8;
    case OIIO::TypeDesc::INT8: return BaseType::Int8;
    case OIIO::TypeDesc::UINT16: return BaseType::UInt16;
    case OIIO::TypeDesc::INT16: return BaseType::Int16;
    case OIIO::TypeDesc::HALF: return BaseType::Half;
    case OIIO::TypeDesc::UINT32: return BaseType::UInt32;
    case OIIO::TypeDesc::INT32: return BaseType::Int32;
    case OIIO::TypeDesc::FLOAT: return BaseType::Float;
    case OIIO::TypeDesc::DOUBLE: return BaseType::Double;
    default: return BaseType::Other;
    }
}

Spec to_plain(const OIIO::ImageSpec& s) {
    Spec p;
    p.x = s.x;
    p.y = s.y;
    p.z = s.z;
    p.width = s.width;
    p.height = s.height;
    p.depth = s.depth;
    p.nchannels = s.nchannels;
    p.tile_width = s.tile_width;
    p.tile_height = s.tile_height;
    p.format = from_oiio(s.format);
    p.deep = s.deep;
    p.channel_names = s.channelnames;
    p.alpha_channel = s.alpha_channel;
    for (const auto& a : s.extra_attribs) {
        Attribute out;
        out.name = a.name().string();
        if (a.type() == OIIO::TypeDesc::STRING) {
            out.kind = Attribute::Kind::String;
            out.s = a.get_string();
        } else if (a.type() == OIIO::TypeDesc::INT) {
            out.kind = Attribute::Kind::Int;
            out.i = a.get_int();
        } else if (a.type() == OIIO::TypeDesc::FLOAT) {
            out.kind = Attribute::Kind::Float;
            out.f = a.get_float();
        } else {
            continue;
        }
        p.attributes.push_back(std::move(out));
    }
    return p;
}

OIIO::ImageSpec from_plain(const Spec& p) {
    OIIO::ImageSpec s(p.width, p.height, p.nchannels, to_oiio(p.format));
    s.channelnames = p.channel_names;
    s.alpha_channel = p.alpha_channel;
    s.tile_width = p.tile_width;
    s.tile_height = p.tile_height;
    for (const Attribute& a : p.attributes) {
        switch (a.kind) {
        case Attribute::Kind::String: s.attribute(a.name, a.s); break;
        case Attribute::Kind::Int: s.attribute(a.name, a.i); break;
        case Attribute::Kind::Float: s.attribute(a.name, a.f); break;
        }
    }
    return s;
}

class OiioInput final : public Input {
public:
    explicit OiioInput(std::unique_ptr<OIIO::ImageInput> in) : m_in(std::move(in)) {}
    const char* format_name() const override { return m_in->format_name(); }
    bool seek_subimage(int s, int m) override { return m_in->seek_subimage(s, m); }
    Spec spec() const override { return to_plain(m_in->spec()); }
    bool read_scanlines(int s, int m, int y0, int y1, int n, BaseType t, void* data,
                        int64_t xs, int64_t ys) override {
        return m_in->read_scanlines(s, m, y0, y1, 0, 0, n, to_oiio(t), data, xs, ys);
    }
    bool read_tiles(int s, int m, int x0, int x1, int y0, int y1, int z0, int z1, int n,
                    BaseType t, void* data) override {
        return m_in->read_tiles(s, m, x0, x1, y0, y1, z0, z1, 0, n, to_oiio(t), data);
    }
    bool has_error() const override { return m_in->has_error(); }
    std::string geterror() override { return m_in->geterror(); }

private:
    std::unique_ptr<OIIO::ImageInput> m_in;
};

class OiioOutput final : public Output {
public:
    explicit OiioOutput(std::unique_ptr<OIIO::ImageOutput> out) : m_out(std::move(out)) {}
    const char* format_name() const override { return m_out->format_name(); }
    bool supports(const char* feature) const override { return m_out->supports(feature); }
    bool open(const std::string& path, const std::vector<Spec>& specs, Mode mode) override {
        std::vector<OIIO::ImageSpec> s;
        for (const Spec& p : specs) s.push_back(from_plain(p));
        if (s.empty()) return false;
        switch (mode) {
        case Mode::Create:
            return s.size() > 1 ? m_out->open(path, int(s.size()), s.data())
                                : m_out->open(path, s[0]);
        case Mode::AppendSubimage:
            return m_out->open(path, s[0], OIIO::ImageOutput::AppendSubimage);
        case Mode::AppendMIPLevel:
            return m_out->open(path, s[0], OIIO::ImageOutput::AppendMIPLevel);
        }
        return false;
    }
    bool write_image(const float* data, int64_t xs, int64_t ys) override {
        return m_out->write_image(OIIO::TypeDesc::FLOAT, data, xs, ys);
    }
    bool write_tiles(int x0, int x1, int y0, int y1, const float* data, int64_t xs,
                     int64_t ys) override {
        return m_out->write_tiles(x0, x1, y0, y1, 0, 1, OIIO::TypeDesc::FLOAT, data, xs,
                                  ys);
    }
    bool close() override { return m_out->close(); }
    std::string geterror() override { return m_out->geterror(); }

private:
    std::unique_ptr<OIIO::ImageOutput> m_out;
};

class OiioModule final : public Module {
public:
    int abi_version() const override { return kAbiVersion; }
    std::unique_ptr<Input> open_input(const std::string& path, const std::string& format,
                                      std::string* error) override {
        OIIO::ImageSpec config;
        config.attribute("oiio:UnassociatedAlpha", 1);  // straight alpha as stored
        // The plugin for `format` only: create() without opening does not fall back
        // to other plugins; open() on the instance reports that plugin's own error.
        auto in = OIIO::ImageInput::create(format, false, &config);
        OIIO::ImageSpec opened;
        if (!in || !in->open(path, opened, config)) {
            *error = in ? in->geterror() : std::string();
            if (error->empty()) *error = OIIO::geterror();
            return nullptr;
        }
        return std::make_unique<OiioInput>(std::move(in));
    }
    std::unique_ptr<Output> create_output(const std::string& path) override {
        auto out = OIIO::ImageOutput::create(path);
        if (!out) return nullptr;
        return std::make_unique<OiioOutput>(std::move(out));
    }
    std::string global_error() override { return OIIO::geterror(); }
};

}  // namespace

extern "C" __attribute__((visibility("default"))) texkit::oiio_module::Module*
texkit_oiio_module() {
    static OiioModule module;
    return &module;
}
