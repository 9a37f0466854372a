// Environment maps on disk: layout detection, the six-file faces layout, multi-subimage
// cube files, OpenEXR lat-long files with the `envmap` attribute, and the whole
// conversion job behind texconv (texkit/jobs/envmap_io.h).
#include "texkit/jobs/envmap_io.h"

#include <Imath/half.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "core/util.h"
#include "io/exr_core.h"
#include "io/exr_util.h"
#include "texkit/core/color.h"
#include "texkit/io/texture_output.h"

namespace fs = std::filesystem;

namespace texkit {
namespace {

Error input_error(ErrorCode code, const std::string& path, const std::string& what) {
    return Error{code, path + ": " + what};
}

// Splits "DIR/NAME.EXT" into "DIR/NAME" and ".EXT".
void split_ext(const std::string& path, std::string* stem, std::string* ext) {
    const fs::path p(path);
    *ext = p.extension().string();
    *stem = path.substr(0, path.size() - ext->size());
}

// If path names one face file ("sky_px.exr", "sky-nz.hdr", "sky.py.exr"), the
// pattern with "{face}" in place of the suffix.
std::optional<std::string> face_pattern_of(const std::string& path) {
    std::string stem, ext;
    split_ext(path, &stem, &ext);
    const std::string name = fs::path(stem).filename().string();
    if (name.size() < 3) return std::nullopt;
    const std::string suf = detail::lower(name.substr(name.size() - 2));
    const char sep = name[name.size() - 3];
    if (sep != '_' && sep != '-' && sep != '.') return std::nullopt;
    for (int f = 0; f < 6; ++f)
        if (suf == face_suffix(f)) return stem.substr(0, stem.size() - 2) + "{face}" + ext;
    return std::nullopt;
}

std::string apply_pattern(const std::string& pattern, int face) {
    std::string r = pattern;
    const size_t at = r.find("{face}");
    if (at != std::string::npos) r.replace(at, 6, std::string(face_suffix(face)));
    return r;
}

bool file_exists(const std::string& p) {
    std::error_code ec;
    return fs::is_regular_file(fs::path(p), ec);
}

Result<EnvImage> read_faces(const std::string& pattern, EnvFileInfo* info,
                            const ReadLimits& limits) {
    EnvImage env;
    env.projection = EnvProjection::Cube;
    std::vector<std::string> paths;
    for (int f = 0; f < 6; ++f) {
        const std::string p = apply_pattern(pattern, f);
        if (!file_exists(p))
            return input_error(
                ErrorCode::InputNotFound, p,
                "missing cube face file (face " + std::string(face_suffix(f)) + ")");
        paths.push_back(p);
    }
    for (int f = 0; f < 6; ++f) {
        ImageInfo ii;
        auto img = read_image(paths[f], &ii, limits);
        if (!img) return img.error();
        if (f == 0 && info) info->info = ii;
        if (img->width() != img->height())
            return input_error(ErrorCode::UnsupportedInput, paths[f],
                               "cube face is not square (" + std::to_string(img->width()) +
                                   "x" + std::to_string(img->height()) + ")");
        if (f > 0 && (img->width() != env.planes[0].width() ||
                      img->channels() != env.planes[0].channels()))
            return input_error(ErrorCode::UnsupportedInput, paths[f],
                               "cube face is " + std::to_string(img->width()) + "x" +
                                   std::to_string(img->height()) + "x" +
                                   std::to_string(img->channels()) + " but " + paths[0] +
                                   " is " + std::to_string(env.planes[0].width()) + "x" +
                                   std::to_string(env.planes[0].height()) + "x" +
                                   std::to_string(env.planes[0].channels()));
        env.planes.push_back(std::move(img.value()));
    }
    if (info) {
        info->layout = EnvLayout::Faces;
        info->paths = paths;
    }
    return env;
}

std::vector<std::pair<std::string, std::string>> env_attributes(EnvLayout layout,
                                                                int face = -1) {
    std::vector<std::pair<std::string, std::string>> a;
    a.emplace_back("texkit:envlayout", std::string(to_string(layout)));
    a.emplace_back("oiio:updirection", "y");
    if (face >= 0) a.emplace_back("texkit:cubeface", std::string(face_suffix(face)));
    return a;
}

bool is_exr(const std::string& path) {
    return detail::ends_with_ci(path, ".exr");
}

std::vector<std::string> default_channel_names(int channels, int alpha) {
    std::vector<std::string> n;
    if (channels == 1) return {"Y"};
    if (channels == 2) return {"Y", "A"};
    static const char* rgba[4] = {"R", "G", "B", "A"};
    for (int c = 0; c < channels; ++c)
        n.push_back(c < 4 ? std::string(rgba[c]) : "channel" + std::to_string(c));
    if (alpha >= 0 && alpha < channels) n[alpha] = "A";
    return n;
}

// A scanline lat-long OpenEXR written through OpenEXR's Core API (io/exr_core.h), so that
// the `envmap` attribute (which OIIO writes only into mip-mapped textures) can be set: the
// one writer beside write_texture (texkit/io/texture_output.h), with its tags and its
// header check before the rename. Atomic.
Status write_latlong_exr(const std::string& path, ConstImageView img,
                         const WriteOptions& opt, const OutputTags& tags,
                         const std::vector<std::pair<std::string, std::string>>& own) {
    auto attrs = output_attributes(tags);
    attrs.insert(attrs.end(), own.begin(), own.end());
    if (Status s = check_output_path(path); !s) return s;
    const auto comp = detail::exr_compression(opt.compression);
    if (!comp)
        return {ErrorCode::InvalidArgument,
                path + ": unknown OpenEXR compression '" + opt.compression + "'"};
    const bool full = opt.type == PixelType::Float;
    if (opt.type != PixelType::Auto && opt.type != PixelType::Half && !full)
        return {ErrorCode::InvalidArgument, path + ": OpenEXR holds half or float, not " +
                                                std::string(to_string(opt.type))};
    std::vector<std::string> names = opt.channel_names;
    if (names.size() != size_t(img.channels))
        names = default_channel_names(img.channels, opt.alpha_channel);
    AtomicFile file(path);
    // OpenEXR 3.1.5's Core API has no DWA compressor and its B44 one writes wrong
    // pixels: those codecs go through OpenEXR's C++ library.
    if (*comp == EXR_COMPRESSION_B44 || *comp == EXR_COMPRESSION_B44A ||
        *comp == EXR_COMPRESSION_DWAA || *comp == EXR_COMPRESSION_DWAB) {
        auto all = attrs;
        all.insert(all.end(), opt.attributes.begin(), opt.attributes.end());
        if (Status s = detail::write_latlong_exr_cpp(file.temp_path(), img, names, full,
                                                     *comp, all);
            !s)
            return {s.code(), path + ": " + s.message()};
    } else {
        detail::ExrCoreWriter w;
        detail::ExrCoreWriter::Layout L;
        L.width = img.width;
        L.height = img.height;
        L.compression = *comp;
        L.type = full ? EXR_PIXEL_FLOAT : EXR_PIXEL_HALF;
        Status s = w.open(file.temp_path(), path, L, names);
        if (s) s = w.set_envmap(EXR_ENVMAP_LATLONG);
        for (const auto& [k, v] : attrs)
            if (s) s = w.set_string(k.c_str(), v);
        for (const auto& [k, v] : opt.attributes)
            if (s) s = w.set_string(k.c_str(), v);
        if (s) s = w.write_header();
        if (s)
            s = detail::write_level(w, img.data, img.row_stride, img.width, img.height, 0,
                                    0, Executor(1));
        if (s) s = w.finish();
        if (!s) return s;
    }
    if (auto w = check_written_texture(file.temp_path(), 1, img.width, img.height); !w)
        return {w.error().code, path + ": " + w.error().message};
    return file.commit();
}

// One image file of the environment (level 0, then the coarser `levels` of a
// mip-mapped face): a lat-long OpenEXR through write_latlong_exr, everything else
// through the one output path, write_texture.
Status write_one(const std::string& path, std::vector<ConstImageView> levels,
                 const EnvWriteOptions& options, bool latlong,
                 const std::vector<std::pair<std::string, std::string>>& env_attrs) {
    std::vector<std::pair<std::string, std::string>> own = options.write.attributes;
    own.insert(own.end(), env_attrs.begin(), env_attrs.end());
    if (latlong && is_exr(path) && levels.size() == 1)
        return write_latlong_exr(path, levels[0], options.write, options.tags, own);
    TextureOutputOptions o;
    o.tags = options.tags;
    o.write = options.write;
    o.write.attributes = own;
    auto w = write_texture(path, levels, o);
    return w ? Status{} : w.status();
}

std::vector<ConstImageView> face_levels(const EnvImage& cube,
                                        const std::vector<EnvImage>& levels, int face) {
    std::vector<ConstImageView> v{cube.planes[size_t(face)].cview()};
    for (const EnvImage& l : levels) v.push_back(l.planes[size_t(face)].cview());
    return v;
}

}  // namespace

std::string face_file_path(const std::string& path, int face) {
    if (path.find("{face}") != std::string::npos) return apply_pattern(path, face);
    std::string stem, ext;
    split_ext(path, &stem, &ext);
    return stem + "_" + std::string(face_suffix(face)) + ext;
}

namespace {

// The faces layout when `path` names one (a {face} pattern, a face file's name, or
// NAME.EXT with NAME_px.EXT beside it), or the error of a path that is no file to
// open; nullopt: `path` is one file, to be opened.
std::optional<Result<EnvImage>> read_env_faces(const std::string& path,
                                               std::optional<EnvLayout> layout,
                                               EnvFileInfo* fi, const ReadLimits& limits) {
    if (path.find("{face}") != std::string::npos) {
        if (layout && *layout != EnvLayout::Faces)
            return input_error(ErrorCode::UnsupportedInput, path,
                               "a {face} pattern is the faces layout, not " +
                                   std::string(to_string(*layout)));
        return read_faces(path, fi, limits);
    }
    const bool exists = file_exists(path);
    if (!layout || *layout == EnvLayout::Faces) {
        if (auto pat = face_pattern_of(path); pat && (exists || layout)) {
            return read_faces(*pat, fi, limits);
        }
        if (!exists) {
            const std::string pat = face_file_path(path, 0);
            std::string stem, ext;
            split_ext(path, &stem, &ext);
            if (file_exists(pat) || layout)
                return read_faces(stem + "_{face}" + ext, fi, limits);
        }
    }
    if (!exists) {
        std::error_code ec;
        if (fs::is_directory(fs::path(path), ec))
            return input_error(ErrorCode::InputNotFound, path, "is a directory");
        return input_error(ErrorCode::InputNotFound, path, "no such file");
    }
    if (layout && *layout == EnvLayout::Faces)
        return input_error(ErrorCode::UnsupportedInput, path,
                           "the faces layout needs six face files (NAME_px.EXT ...)");
    return std::nullopt;
}

// A file of six equal square subimages (`first` describes subimage 0) as a cube;
// nullopt when it is not one and no layout was asked for (other layouts are tried).
std::optional<Result<EnvImage>> read_cube_subimages(const std::string& path,
                                                    const ImageInfo& first,
                                                    std::optional<EnvLayout> layout,
                                                    EnvFileInfo* fi,
                                                    const ReadLimits& limits) {
    bool six = first.subimages == 6 && first.width == first.height;
    if (six && (!layout || *layout == EnvLayout::Subimages)) {
        EnvImage env;
        env.projection = EnvProjection::Cube;
        for (int f = 0; f < 6; ++f) {
            auto img = read_image(path, nullptr, limits, f);
            if (!img) return img.error();
            if (img->width() != first.width || img->height() != first.height ||
                img->channels() != first.channels) {
                six = false;
                break;
            }
            env.planes.push_back(std::move(img.value()));
        }
        if (six) {
            fi->layout = EnvLayout::Subimages;
            return env;
        }
        if (layout)
            return input_error(
                ErrorCode::UnsupportedInput, path,
                "subimages differ in size or channels; a cube file needs six "
                "equal square subimages");
    } else if (layout && *layout == EnvLayout::Subimages) {
        return input_error(ErrorCode::UnsupportedInput, path,
                           "has " + std::to_string(first.subimages) + " subimage(s) of " +
                               std::to_string(first.width) + "x" +
                               std::to_string(first.height) +
                               "; a cube file needs six equal square subimages");
    }
    return std::nullopt;
}

// One image in layout `lay` (lat-long, strip, cross, probe, ...).
Result<EnvImage> read_env_image(const std::string& path, EnvLayout lay, EnvFileInfo* fi,
                                const ReadLimits& limits) {
    auto img = read_image(path, nullptr, limits);
    if (!img) return img.error();
    fi->layout = lay;
    EnvImage env;
    env.projection = projection_of(lay);
    if (env.projection == EnvProjection::Cube) {
        auto cube = unpack_cube(img->cview(), lay);
        if (!cube)
            return input_error(ErrorCode::UnsupportedInput, path, cube.error().message);
        return cube;
    }
    env.planes.push_back(std::move(img.value()));
    if (Status s = env.validate(); !s)
        return input_error(ErrorCode::UnsupportedInput, path,
                           s.message() + " (layout " + std::string(to_string(lay)) + ")");
    return env;
}

}  // namespace

Result<EnvImage> read_env(const std::string& path, std::optional<EnvLayout> layout,
                          EnvFileInfo* info, const ReadLimits& limits) {
    EnvFileInfo local;
    EnvFileInfo* fi = info ? info : &local;
    if (auto faces = read_env_faces(path, layout, fi, limits)) return std::move(*faces);
    auto reader = ImageReader::open(path, limits);
    if (!reader) return reader.error();
    const ImageInfo first = reader.value()->info();
    fi->info = first;
    fi->paths = {path};
    if (auto cube = read_cube_subimages(path, first, layout, fi, limits))
        return std::move(*cube);
    const std::optional<EnvLayout> lay =
        layout ? layout : detect_layout(first.width, first.height);
    if (!lay)
        return Error{
            ErrorCode::UnsupportedInput,
            path + ": cannot tell the environment layout of a " +
                std::to_string(first.width) + "x" + std::to_string(first.height) +
                " image (lat-long is 2:1, strips 6:1 or 1:6, crosses 4:3 or 3:4; "
                "square maps may be lightprobe, mirrorball or octahedral): give the "
                "input layout",
            "from_layout"};
    return read_env_image(path, *lay, fi, limits);
}

Result<std::vector<std::string>> write_env(const std::string& path, const EnvImage& env,
                                           const EnvWriteOptions& options,
                                           const Executor& exec) {
    if (Status s = env.validate(); !s) return s;
    const EnvLayout layout = options.layout;
    if (projection_of(layout) != env.projection)
        return Error{ErrorCode::InvalidArgument,
                     "layout " + std::string(to_string(layout)) + " cannot hold a " +
                         std::string(to_string(env.projection)) + " map"};
    if (options.mipmap && layout != EnvLayout::Faces)
        return Error{ErrorCode::InvalidArgument,
                     "a mip-mapped output is supported for the faces layout only"};
    const bool latlong = env.projection == EnvProjection::LatLong;
    if (layout == EnvLayout::Faces) {
        std::vector<std::string> finals;
        for (int f = 0; f < 6; ++f) {
            finals.push_back(face_file_path(path, f));
            if (Status s = check_output_path(finals.back()); !s) return s;
        }
        std::vector<EnvImage> levels;
        if (options.mipmap) {
            if (!format_supports_mipmaps(finals[0]))
                return Error{
                    ErrorCode::InvalidArgument,
                    finals[0] + ": format cannot hold mip levels (use .exr or .tif)"};
            auto chain = build_cube_mip_chain(env, exec);
            if (!chain) return chain.error();
            levels = std::move(chain.value());
        }
        // All six go to AtomicFile temporaries (registered for interrupt cleanup, ending
        // in the extension), and are renamed into place only when all six are written.
        std::vector<std::unique_ptr<AtomicFile>> staged;
        for (int f = 0; f < 6; ++f) {
            staged.push_back(std::make_unique<AtomicFile>(finals[f]));
            const std::string& tmp = staged.back()->temp_path();
            Status s = write_one(tmp, face_levels(env, levels, f), options, false,
                                 env_attributes(layout, f));
            if (!s) {
                // Name the final file, not the temporary.
                std::string msg = s.message();
                const size_t at = msg.find(tmp);
                if (at != std::string::npos) msg.replace(at, tmp.size(), finals[f]);
                return Error{s.code(), msg};
            }
        }
        for (auto& file : staged)
            if (Status s = file->commit(); !s) return s;
        return finals;
    }
    if (layout == EnvLayout::Subimages) {
        std::vector<ConstImageView> views;
        for (const Image& p : env.planes) views.push_back(p.cview());
        // Six subimages, not levels: write_subimages, with the same tags.
        WriteOptions o = options.write;
        o.attributes = output_attributes(options.tags);
        o.attributes.insert(o.attributes.end(), options.write.attributes.begin(),
                            options.write.attributes.end());
        for (const auto& a : env_attributes(layout)) o.attributes.push_back(a);
        if (Status s = write_subimages(path, views, o); !s) return s;
        return std::vector<std::string>{path};
    }
    if (env.projection == EnvProjection::Cube) {
        auto packed = pack_cube(env, layout);
        if (!packed) return packed.error();
        if (Status s =
                write_one(path, {packed->cview()}, options, false, env_attributes(layout));
            !s)
            return s;
        return std::vector<std::string>{path};
    }
    if (Status s = write_one(path, {env.planes[0].cview()}, options, latlong,
                             env_attributes(layout));
        !s)
        return s;
    return std::vector<std::string>{path};
}

}  // namespace texkit
