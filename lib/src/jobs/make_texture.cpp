// make_mipmap_file: the streaming file pipeline described in texkit/jobs/texture.h.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <sstream>

#include "core/util.h"
#include "io/image_io_detail.h"
#include "io/streaming_writer.h"
#include "jobs/input_detect.h"
#include "mip/finish_level.h"
#include "mip/mip_stream.h"
#include "texkit/compress/compress.h"
#include "texkit/core/color.h"
#include "texkit/core/pixel_stats.h"
#include "texkit/io/containers.h"
#include "texkit/jobs/input.h"
#include "texkit/jobs/texture.h"
#include "texkit/version.h"

namespace texkit {
namespace {

namespace fs = std::filesystem;

bool is_exr_path(const std::string& p) {
    return detail::ends_with_ci(p, ".exr");
}

bool is_tiff_path(const std::string& p) {
    return detail::ends_with_ci(p, ".tif") || detail::ends_with_ci(p, ".tiff") ||
           detail::ends_with_ci(p, ".tx");
}

// The canonical text of every option that changes the output bytes.
std::string options_key(const MakeTextureOptions& o, const std::string& in_cs,
                        const std::string& out_cs, PixelType type, int alpha) {
    std::string k;
    k += "texkit=" TEXKIT_VERSION_STRING;
    k += ";filter=" + std::string(to_string(o.mip.filter));
    k += ";wrap=" + std::string(to_string(o.mip.wrap_s)) + "," +
         std::string(to_string(o.mip.wrap_t));
    k += ";cs=" + in_cs + ">" + out_cs;
    k += ";type=" + std::string(to_string(type));
    k += ";compression=" + o.compression;
    k += ";tile=" + std::to_string(o.tile_width) + "x" + std::to_string(o.tile_height);
    k += ";alpha=" + std::to_string(alpha) + (o.mip.premultiply ? "p" : "s");
    k += ";coverage=" + std::to_string(o.mip.alpha_coverage_cutoff);
    k += ";normal=" + std::to_string(int(o.mip.normal_map));
    k += ";nan=" + std::string(to_string(o.nan));
    k += ";levels=" + std::to_string(o.mip.max_levels);
    k += ";files=" + std::to_string(int(o.levels_as_files));
    if (o.constant_color_detect || o.opaque_detect || o.monochrome_detect)
        k += ";detect=" + std::to_string(int(o.constant_color_detect)) +
             std::to_string(int(o.opaque_detect)) +
             std::to_string(int(o.monochrome_detect));
    return k;
}

// Everything decided from the input's header and the options.
struct Plan {
    ImageInfo info;
    std::vector<std::string> warnings;
    std::string in_cs, out_cs;
    int alpha = -1;
    bool in_premult = false, out_premult = false;
    PixelType type = PixelType::Half;
    bool mipfile = true;
    int levels = 1;
    std::string key;
};

Result<Plan> make_plan(const ImageInfo& info, const std::string& output,
                       const MakeTextureOptions& o) {
    Plan p;
    p.info = info;
    InputOptions io;
    io.colorspace = o.colorspace;
    io.alpha_channel = o.alpha_channel;
    io.normal_map = o.mip.normal_map;
    auto decided = decide_input(info, io);
    if (!decided) return decided.error();
    p.alpha = decided->alpha_channel;
    p.in_premult = decided->premultiplied;
    p.in_cs = decided->colorspace;
    if (o.mip.normal_map) {
        p.out_cs = "data";
    } else {
        // OpenEXR holds linear light by definition (OIIO tags every EXR it reads as
        // linear and cannot store another space there), so EXR output is linear; other
        // formats keep the input's space unless asked.
        const std::string asked =
            o.output_colorspace.empty() ? "" : canonical_colorspace(o.output_colorspace);
        if (is_linear_format(output) && !asked.empty() && asked != "linear" &&
            !is_data_colorspace(asked))
            return Error{ErrorCode::InvalidArgument,
                         output + ": OpenEXR holds linear values only, not " + asked +
                             "; write a .tif (or .png level files) for " + asked +
                             " output",
                         "output_colorspace"};
        const std::string natural = is_linear_format(output) ? "linear" : p.in_cs;
        p.out_cs = asked.empty() ? natural : asked;
    }
    p.type = o.type == PixelType::Auto ? info.type : o.type;
    if (is_exr_path(output) && (p.type == PixelType::UInt8 || p.type == PixelType::UInt16))
        p.type = o.type == PixelType::Auto ? PixelType::Half : p.type;
    if (is_exr_path(output) && (p.type == PixelType::UInt8 || p.type == PixelType::UInt16))
        return Error{ErrorCode::InvalidArgument,
                     output + ": OpenEXR stores half, float or uint32, not " +
                         std::string(to_string(p.type))};
    // OIIO's TIFF writer stores half as 32-bit float: report (and hash) what is stored.
    if (p.type == PixelType::Half && is_tiff_path(output)) {
        if (o.type == PixelType::Half)
            p.warnings.push_back(output + ": TIFF cannot hold half; writing float");
        p.type = PixelType::Float;
    }
    // OpenEXR colour is premultiplied by definition; other formats keep the input's form.
    p.out_premult = p.alpha >= 0 && (is_exr_path(output) || p.in_premult);
    p.mipfile = !o.levels_as_files;
    if (p.mipfile && !format_supports_mipmaps(output))
        return Error{ErrorCode::InvalidArgument,
                     output +
                         ": this format cannot hold a mip chain; use .exr or .tif, or "
                         "one file per level",
                     "levels_as_files"};
    p.levels = mip_level_count(info.width, info.height);
    if (o.mip.max_levels < 0)
        return Error{ErrorCode::InvalidArgument,
                     "max_levels must be 0 (the whole chain) or more, not " +
                         std::to_string(o.mip.max_levels),
                     "max_levels"};
    if (o.mip.max_levels > 0 && o.mip.max_levels < p.levels && p.mipfile &&
        is_exr_path(output))
        // OpenEXR's MIPMAP_LEVELS mode declares every level down to 1x1; a shorter
        // chain would be a file whose last levels are missing.
        return Error{ErrorCode::InvalidArgument,
                     output + ": a mip-mapped OpenEXR holds the whole chain (" +
                         std::to_string(p.levels) + " levels for " +
                         std::to_string(info.width) + "x" + std::to_string(info.height) +
                         "), not " + std::to_string(o.mip.max_levels) +
                         "; use .tif or one file per level for a shorter chain",
                     "max_levels"};
    if (o.mip.max_levels > 0) p.levels = std::min(p.levels, o.mip.max_levels);
    if (o.tile_width < 1 || o.tile_height < 1 || o.tile_width > 8192 ||
        o.tile_height > 8192)
        return Error{ErrorCode::InvalidArgument, "tile size must be 1..8192"};
    p.key = options_key(o, p.in_cs, p.out_cs, p.type, p.alpha);
    return p;
}

// Linear-light decode of a strip in place: table lookup for 8/16-bit data when the
// conversion is per channel, the converter otherwise.
class Decoder {
public:
    Decoder(const ColorConverter& cc, const ImageInfo& info, bool normal_map, int alpha)
        : m_cc(cc),
          m_normal(normal_map),
          m_color(color_channel_count(info.channels, alpha)) {
        if (!cc.is_identity() && !info.is_float &&
            (info.bits_per_sample == 8 || info.bits_per_sample == 16)) {
            m_levels = info.bits_per_sample == 8 ? 256 : 65536;
            m_table = cc.table(m_levels);
        }
    }
    void apply(ImageView rows, const Executor& exec) const {
        const int C = rows.channels;
        exec.parallel_for(0, size_t(rows.height), Executor::row_grain(size_t(rows.width)),
                          [&](size_t y0, size_t y1) {
                              for (size_t y = y0; y < y1; ++y)
                                  apply_row(rows.row(int(y)), rows.width, C);
                          });
    }

private:
    void apply_row(float* r, int width, int C) const {
        if (m_normal) {
            for (int x = 0; x < width; ++x)
                for (int c = 0; c < 3; ++c)
                    r[size_t(x) * C + c] = 2.f * r[size_t(x) * C + c] - 1.f;
        } else if (!m_table.empty()) {
            const float scale = float(m_levels - 1);
            for (int x = 0; x < width; ++x)
                for (int c = 0; c < m_color; ++c) {
                    float& v = r[size_t(x) * C + c];
                    const int i = std::clamp(int(std::lrint(v * scale)), 0, m_levels - 1);
                    v = m_table[size_t(i)];
                }
        } else {
            m_cc.apply(r, size_t(width), C, m_color);
        }
    }
    const ColorConverter& m_cc;
    bool m_normal;
    int m_color;  // channels before alpha: the ones decoded
    int m_levels = 0;
    std::vector<float> m_table;
};

void premultiply_rows(ImageView rows, int alpha, int color) {
    for (int y = 0; y < rows.height; ++y) {
        float* r = rows.row(y);
        for (int x = 0; x < rows.width; ++x) {
            float* p = r + size_t(x) * rows.channels;
            for (int c = 0; c < color; ++c) p[c] *= p[alpha];
        }
    }
}

// Storage form -> output encoding, in place: linear -> output space, normals -> 0.5n+0.5.
void encode_level(ImageView img, const ColorConverter& to_out, bool normal_map, int alpha,
                  const Executor& exec) {
    if (normal_map) {
        for (int y = 0; y < img.height; ++y) {
            float* r = img.row(y);
            for (int x = 0; x < img.width; ++x)
                for (int c = 0; c < 3; ++c) {
                    float& v = r[size_t(x) * img.channels + c];
                    v = 0.5f * v + 0.5f;
                }
        }
        return;
    }
    to_out.apply(img, color_channel_count(img.channels, alpha), exec);
}

}  // namespace

std::string level_file_name(const std::string& output, int level) {
    const fs::path p(output);
    const std::string name =
        p.stem().string() + ".mip" + std::to_string(level) + p.extension().string();
    return (p.parent_path() / name).string();
}

Result<std::string> texture_hash(const std::string& input, const std::string& output,
                                 const MakeTextureOptions& o) {
    auto reader = ImageReader::open(input, o.limits);
    if (!reader) return reader.error();
    auto plan = make_plan(reader.value()->info(), output, o);
    if (!plan) return plan.error();
    return hash_file(input, plan->key);
}

namespace {
// KTX2/DDS: the options by name, then the in-memory container job.
Result<MakeTextureReport> make_container_job(const std::string& input,
                                             const std::string& output,
                                             const MakeTextureOptions& o,
                                             const Executor& exec) {
    ContainerTextureOptions copts;
    if (o.container_format == "auto") copts.auto_family = compress::FormatFamily::BC;
    if (o.container_format == "auto-astc") copts.auto_family = compress::FormatFamily::ASTC;
    copts.bound = {o.min_psnr, o.max_error, o.max_angle_deg};
    copts.zstd_level = o.zstd_level;
    copts.measure_error = o.measure_error;
    const auto effort = compress::parse_effort(o.effort);
    if (!effort)
        return Error{ErrorCode::InvalidArgument,
                     "unknown effort '" + o.effort + "' (fast|normal|max)"};
    copts.effort = *effort;
    if (o.zstd_level != 0 && container_kind_for_path(output) != ContainerKind::KTX2)
        return Error{ErrorCode::InvalidArgument,
                     output + ": Zstandard supercompression applies to .ktx2 outputs only"};
    if (!o.container_format.empty() && !copts.auto_family) {
        copts.format = parse_container_format(o.container_format);
        if (!copts.format)
            return Error{ErrorCode::InvalidArgument,
                         "unknown container format '" + o.container_format + "' (" +
                             container_format_names() + ")",
                         "container_format"};
    }
    const auto header = parse_dds_header(o.dds_header);
    if (!header)
        return Error{ErrorCode::InvalidArgument,
                     "unknown DDS header style '" + o.dds_header + "' (auto|dx10|legacy)",
                     "dds_header"};
    copts.dds_header = *header;
    if (o.constant_color_detect || o.opaque_detect || o.monochrome_detect)
        return Error{ErrorCode::InvalidArgument,
                     output +
                         ": constant-colour, opaque and monochrome detection apply to "
                         ".exr, .tif and level-file outputs, not KTX2/DDS",
                     o.constant_color_detect ? "constant_color_detect"
                     : o.opaque_detect       ? "opaque_detect"
                                             : "monochrome_detect"};
    if (o.update)
        return Error{ErrorCode::InvalidArgument,
                     output +
                         ": updating needs an output that records texkit:hash "
                         "(.exr, .tif, level files); KTX2/DDS files cannot",
                     "update"};
    return make_container_file(input, output, o, copts, exec);
}

Result<MakeTextureReport> make_tiled_texture(const std::string& input,
                                             const std::string& output,
                                             const MakeTextureOptions& o,
                                             const Executor& exec,
                                             const ProgressCallback& progress);
}  // namespace

Result<MakeTextureReport> make_mipmap_file(const std::string& input,
                                           const std::string& output,
                                           const MakeTextureOptions& o,
                                           const Executor& exec,
                                           const ProgressCallback& progress) {
    if (container_kind_for_path(output)) return make_container_job(input, output, o, exec);
    if (!o.container_format.empty())
        return Error{ErrorCode::InvalidArgument,
                     "a container format applies to .ktx2 and .dds outputs only",
                     "container_format"};
    return make_tiled_texture(input, output, o, exec, progress);
}

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The report's fields known from the plan, before any pixel is read.
MakeTextureReport start_report(const Plan& p, const std::string& input) {
    MakeTextureReport report;
    report.input_colorspace = p.in_cs;
    report.output_colorspace = p.out_cs;
    report.type = p.type;
    report.warnings = p.warnings;
    report.alpha_channel = p.alpha;
    report.output_premultiplied = p.out_premult;
    for (int l = 0; l < p.levels; ++l)
        report.levels.push_back(mip_level_size(p.info.width, p.info.height, l));
    if (p.info.subimages > 1)
        report.warnings.push_back(input + " has " + std::to_string(p.info.subimages) +
                                  " subimages; only the first is used");
    return report;
}

// The input's own metadata a user expects to keep (maketx keeps these too): author,
// copyright, date and description. A description's texkit tag lines (a TIFF written by
// texkit, docs/conventions.md) are the input's, not the output's, and are dropped.
void carry_input_metadata(const ImageInfo& info,
                          std::vector<std::pair<std::string, std::string>>& attrs) {
    for (const char* key : {"Artist", "Copyright", "DateTime", "DocumentName"}) {
        const std::string v = info.attribute(key);
        if (!v.empty()) attrs.emplace_back(key, v);
    }
    std::string description, line;
    for (std::istringstream in(info.attribute("ImageDescription")); std::getline(in, line);)
        if (line.rfind("texkit:", 0) != 0 && line.rfind("oiio:ColorSpace=", 0) != 0 &&
            line.rfind("oiio:AverageColor=", 0) != 0 &&
            line.rfind("oiio:ConstantColor=", 0) != 0)
            description += (description.empty() ? "" : "\n") + line;
    if (!description.empty()) attrs.emplace_back("ImageDescription", description);
}

// --update: the existing output records the same texkit:hash.
bool up_to_date(const std::string& existing_output, const std::string& hash) {
    if (!fs::exists(existing_output)) return false;
    auto existing = ImageReader::open(existing_output);
    return existing && existing.value()->info().attribute("texkit:hash") == hash;
}

using Attributes = std::vector<std::pair<std::string, std::string>>;

// What every file of the job carries: the tags, then the input's own metadata.
struct OutputMeta {
    OutputTags tags;
    Attributes carried;
    Attributes all() const {
        Attributes a = output_attributes(tags);
        a.insert(a.end(), carried.begin(), carried.end());
        return a;
    }
};

// One --levels-as-files level file through the one output path (texture_output.h);
// level 0's stored type goes into the report.
Status write_level_file(const std::string& name, ConstImageView level, const Plan& p,
                        const MakeTextureOptions& o, const OutputMeta& meta,
                        MakeTextureReport& report) {
    TextureOutputOptions to;
    to.tags = meta.tags;
    to.write.type = p.type;
    to.write.compression = o.compression == "zip" ? "" : o.compression;
    to.write.channel_names = p.info.channel_names;
    to.write.alpha_channel = p.alpha;
    to.write.alpha_premultiplied = p.out_premult;
    to.write.attributes = meta.carried;
    auto w = write_texture(name, {level}, to);
    if (!w) return w.status();
    if (report.outputs.empty()) report.type = w->type;
    report.outputs.push_back(name);
    return {};
}

// The one-file chain is written into a temporary of the one atomic writer
// (texture_output.h): once the chain writer has closed it, it gets maketx's colour
// statistics of level 0 as stored (`level0`: its header was written before level 0 was
// read), its header must declare every level written, and only then is it renamed into
// place; the report gets the type it stores.
Status publish_chain(AtomicFile& file, const Plan& p, const PixelStats& level0,
                     MakeTextureReport& report) {
    if (Status s = add_color_stats_to_file(file.temp_path(), level0); !s) return s;
    auto w = check_written_texture(file.temp_path(), p.levels, p.info.width, p.info.height);
    if (!w) return w.status();
    if (Status s = file.commit(); !s) return s;
    report.type = w->type;
    report.outputs.push_back(file.path());
    return {};
}

// The writers of a one-file chain: the streaming OpenEXR writer (stream_all), or the
// tiled writer that takes level 0 in strips and coarser levels whole.
struct ChainWriters {
    std::unique_ptr<TiledTextureWriter> tiled;
    std::unique_ptr<StreamingMipWriter> stream;
};
Result<ChainWriters> open_chain_writers(const std::string& output, const Plan& p,
                                        const TextureWriteOptions& wo, bool stream_all,
                                        const Executor& exec) {
    const int W = p.info.width, H = p.info.height, C = p.info.channels;
    ChainWriters w;
    if (stream_all) {
        auto s = detail::create_streaming_mip_writer(output, W, H, C, wo, exec);
        if (!s) return s.error();
        w.stream = std::move(s.value());
    } else {
        auto t = TiledTextureWriter::create(output, W, H, C, wo);
        if (!t) return t.error();
        w.tiled = std::move(t.value());
    }
    return w;
}

// Levels 1.. in memory (not streamed): level 1 from the strip downsampler, each next
// one resampled from the previous, put in storage form, encoded and appended to the
// tiled writer or written as level files. Progress runs from 0.7 to 1.
Status write_coarse_levels(detail::StreamingDownsampler& down, const Plan& p,
                           const MakeTextureOptions& o, const MipmapOptions& fin,
                           double coverage_target, const ColorConverter& from_linear,
                           TiledTextureWriter* writer, const std::string& output,
                           const OutputMeta& meta, MakeTextureReport& report,
                           const Executor& exec, const ProgressCallback& progress) {
    const int W = p.info.width, H = p.info.height, C = p.info.channels;
    Image filtered;
    for (int l = 1; l < p.levels; ++l) {
        const LevelSize sz = mip_level_size(W, H, l);
        if (l == 1) {
            filtered = down.take();
        } else {
            Image next(sz.width, sz.height, C);
            resample(filtered.cview(), next.view(), o.mip.filter, o.mip.wrap_s,
                     o.mip.wrap_t, exec);
            filtered = std::move(next);
        }
        Image stored(sz.width, sz.height, C);
        finish_level(filtered.cview(), stored.view(), fin, coverage_target, exec);
        encode_level(stored.view(), from_linear, o.mip.normal_map, p.alpha, exec);
        if (writer) {
            if (Status s = writer->append_level(stored.cview()); !s) return s;
        } else {
            if (Status s = write_level_file(level_file_name(output, l), stored.cview(), p,
                                            o, meta, report);
                !s)
                return s;
        }
        if (progress && !progress(0.7f + 0.3f * float(l) / float(p.levels)))
            return Error{ErrorCode::Cancelled, "cancelled"};
    }
    return {};
}

// maketx's detection flags (jobs/input_detect.h): one pass over the input may replace
// `reader` by a reader of the reduced image (no alpha, one channel, a constant tile);
// the plan and the report then follow the reduced image, and the texkit:hash stays the
// input's (texture_hash's: computed before, so --update never pays for the pass).
Status apply_detection(std::unique_ptr<ImageReader>& reader, Plan& plan,
                       const std::string& output, const MakeTextureOptions& o,
                       const Executor& exec, MakeTextureReport& report) {
    detail::DetectRequest req;
    req.constant = o.constant_color_detect;
    req.opaque = o.opaque_detect;
    req.monochrome = o.monochrome_detect;
    if (!req.any()) return {};
    if (o.monochrome_detect && o.mip.normal_map)
        return Error{ErrorCode::InvalidArgument,
                     "monochrome detection does not apply to a normal map (its channels "
                     "are vector components)",
                     "monochrome_detect"};
    req.alpha = plan.alpha;
    req.tile_width = o.tile_width;
    req.tile_height = o.tile_height;
    detail::Detection found;
    auto r = detail::detect_reductions(std::move(reader), req, exec, &found);
    if (!r) return r.status();
    reader = std::move(r.value());
    if (!found.any()) return {};
    MakeTextureOptions reduced = o;
    if (found.opaque) reduced.alpha_channel = -1;
    auto replanned = make_plan(reader->info(), output, reduced);
    if (!replanned) return replanned.status();
    replanned->key = plan.key;
    plan = std::move(replanned.value());
    report.levels.clear();
    for (int l = 0; l < plan.levels; ++l)
        report.levels.push_back(mip_level_size(plan.info.width, plan.info.height, l));
    report.alpha_channel = plan.alpha;
    report.output_premultiplied = plan.out_premult;
    report.constant_color = found.constant;
    report.dropped_alpha = found.opaque;
    report.monochrome = found.monochrome;
    return {};
}

// The tiled job of make_mipmap_file. Level 0 is read one strip (tile row) at a time,
// the next strip decoded while this one is processed. With stream_all, every level's
// finished rows feed the next level and are written a tile row at a time, so no level is
// ever held whole; otherwise level 1 is kept whole and the coarser levels are resampled
// in memory (write_coarse_levels). One object per run, not movable (the downsamplers'
// row sinks point back at it); run() calls the steps in order.
class TiledChainJob {
public:
    TiledChainJob(const std::string& input, const std::string& output,
                  const MakeTextureOptions& o, const Executor& exec,
                  const ProgressCallback& progress)
        : m_input(input), m_output(output), m_o(o), m_exec(exec), m_progress(progress) {}
    TiledChainJob(const TiledChainJob&) = delete;
    TiledChainJob& operator=(const TiledChainJob&) = delete;

    // *temp gets the one-file chain's temporary name as soon as it exists.
    Result<MakeTextureReport> run(std::string* temp);

private:
    const Plan& plan() const { return *m_plan; }
    Status open_input();
    Status prepare_conversions();
    void describe_output();
    Status open_outputs(std::string* temp);
    void make_downsamplers();
    void on_level_row(int l, int k, const float* row);
    Status allocate_strips();
    Status read_strip(int y0, int slot);
    void screen_nonfinite(ImageView rows, int y0);
    ConstImageView level0_as_stored(ConstImageView raw, ConstImageView lin,
                                    Image& enc) const;
    Status store_level0_rows(int y0, ConstImageView rows);
    Status process_strip(int y0, int slot);
    Status read_level0();
    Status finish_level0();
    Status write_coarser_levels_and_commit();

    const std::string& m_input;
    const std::string& m_output;
    const MakeTextureOptions& m_o;
    const Executor& m_exec;
    const ProgressCallback& m_progress;
    std::chrono::steady_clock::time_point m_start = std::chrono::steady_clock::now();

    std::unique_ptr<ImageReader> m_reader;
    std::optional<Plan> m_plan;
    MakeTextureReport m_report;
    std::string m_first_out;  // the chain file, or level 0's file

    std::optional<ColorConverter> m_to_linear, m_from_linear;
    std::optional<Decoder> m_decoder;
    int m_color = 0;  // channels before alpha
    bool m_premultiply_in = false;
    bool m_level0_passthrough = false;  // level 0 goes out as read

    OutputMeta m_meta;  // what every output file carries
    TextureWriteOptions m_wo;
    bool m_coverage_on = false;
    size_t m_coverage_above = 0;
    bool m_stream_all = false;
    MipmapOptions m_fin;  // storage form of levels 1..

    std::unique_ptr<TiledTextureWriter> m_writer;
    std::unique_ptr<StreamingMipWriter> m_stream_writer;
    std::unique_ptr<AtomicFile> m_chain_file;  // the one-file chain's checked temporary
    Image m_level0_copy;  // only with --levels-as-files (no streaming writer for those)

    // m_downs[l] builds level l from level l-1 (only l = 1 without stream_all).
    std::vector<std::unique_ptr<detail::StreamingDownsampler>> m_downs;
    struct TileRows {
        std::vector<std::unique_ptr<Image>> buf;  // per tile row of the level
        std::vector<int> filled;
        // The last tile row's buffer, for the next one: allocating and zeroing a fresh
        // one per tile row was 7% of a 4096^2 PNG -> TIFF job (page faults, memset).
        std::unique_ptr<Image> spare;
    };
    std::vector<TileRows> m_tiles;
    bool m_encode_8bit = false;  // 8-bit levels 1..: encoded straight to the stored codes
    Status m_stream_status;

    Image m_raw[2];  // raw strips: one processed while the next is decoded
    Image m_lin;     // the linear, premultiplied working copy of a strip
    NonFiniteStats m_nonfinite;
    bool m_count_clip = false;
    size_t m_clipped = 0;
    std::optional<PixelStats> m_level0_stats;  // level 0 as stored: the chain's statistics
};

Result<MakeTextureReport> TiledChainJob::run(std::string* temp) {
    if (Status s = open_input(); !s) return s;
    if (m_o.update && up_to_date(m_first_out, m_report.hash)) {
        m_report.skipped = true;
        m_report.outputs.push_back(m_first_out);
        m_report.seconds = seconds_since(m_start);
        return m_report;
    }
    if (Status s = apply_detection(m_reader, *m_plan, m_output, m_o, m_exec, m_report); !s)
        return s;
    if (Status s = prepare_conversions(); !s) return s;
    describe_output();
    if (Status s = open_outputs(temp); !s) return s;
    make_downsamplers();
    if (Status s = allocate_strips(); !s) return s;
    if (Status s = read_level0(); !s) return s;
    if (Status s = finish_level0(); !s) return s;
    if (Status s = write_coarser_levels_and_commit(); !s) return s;
    if (m_progress) m_progress(1.f);
    m_report.seconds = seconds_since(m_start);
    return m_report;
}

// The output path is checked, the input opened, the plan made and the input hashed.
Status TiledChainJob::open_input() {
    if (Status s = check_output_path(
            m_o.levels_as_files ? level_file_name(m_output, 0) : m_output, m_input);
        !s)
        return s;
    auto opened = detail::open_image_reader(m_input, m_o.limits, &m_exec);
    if (!opened) return opened.error();
    m_reader = std::move(opened.value());
    auto planned = make_plan(m_reader->info(), m_output, m_o);
    if (!planned) return planned.error();
    m_plan = std::move(planned.value());
    m_report = start_report(plan(), m_input);
    auto hash = hash_file(m_input, plan().key);
    if (!hash) return hash.error();
    m_report.hash = hash.value();
    m_first_out = plan().mipfile ? m_output : level_file_name(m_output, 0);
    return {};
}

Status TiledChainJob::prepare_conversions() {
    const Plan& p = plan();
    auto to_linear = ColorConverter::create(p.in_cs, "linear");
    if (!to_linear) return to_linear.error();
    m_to_linear = std::move(to_linear.value());
    auto from_linear = ColorConverter::create("linear", p.out_cs);
    if (!from_linear) return from_linear.error();
    m_from_linear = std::move(from_linear.value());
    m_decoder.emplace(*m_to_linear, p.info, m_o.mip.normal_map, p.alpha);
    m_color = color_channel_count(p.info.channels, p.alpha);
    m_premultiply_in = p.alpha >= 0 && !p.in_premult;
    // Level 0 goes out unchanged unless its encoding or alpha form must change.
    m_level0_passthrough =
        (p.in_cs == p.out_cs || m_o.mip.normal_map) && (p.in_premult == p.out_premult);
    return {};
}

// The tags and write options of every output, and whether every level streams.
void TiledChainJob::describe_output() {
    const Plan& p = plan();
    m_meta.tags.colorspace = p.out_cs;
    m_meta.tags.filter = std::string(to_string(m_o.mip.filter));
    m_meta.tags.hash = m_report.hash;
    m_meta.tags.wrapmodes = std::string(to_oiio_name(m_o.mip.wrap_s)) + "," +
                            std::string(to_oiio_name(m_o.mip.wrap_t));
    m_meta.tags.normal_map = m_o.mip.normal_map;
    carry_input_metadata(p.info, m_meta.carried);

    m_coverage_on = m_o.mip.alpha_coverage_cutoff > 0.f && p.alpha >= 0;
    m_wo.type = p.type;
    m_wo.compression = m_o.compression;
    m_wo.tile_width = m_o.tile_width;
    m_wo.tile_height = m_o.tile_height;
    m_wo.mipmapped = true;
    m_wo.channel_names = p.info.channel_names;
    m_wo.alpha_channel = p.alpha;
    m_wo.alpha_premultiplied = p.out_premult;
    m_wo.attributes = m_meta.all();
    m_wo.threads = m_exec.threads();
    // Every level streamed when the output takes tiles of any level in any order
    // (OpenEXR, zip/none TIFF) and no level needs a whole-level pass (coverage
    // scaling does).
    m_stream_all =
        p.mipfile && detail::streaming_mips_supported(m_output, m_wo) && !m_coverage_on;

    m_encode_8bit =
        p.type == PixelType::UInt8 && !m_o.mip.normal_map && !m_from_linear->is_identity();
    m_fin = m_o.mip;
    m_fin.alpha_channel = p.alpha;
    m_fin.premultiply = !p.out_premult;  // un-premultiply for straight-alpha outputs
}

Status TiledChainJob::open_outputs(std::string* temp) {
    const Plan& p = plan();
    if (!p.mipfile) {
        auto img = Image::create(p.info.width, p.info.height, p.info.channels);
        if (!img) return img.error();
        m_level0_copy = std::move(img.value());
        return {};
    }
    m_chain_file = std::make_unique<AtomicFile>(m_output);
    *temp = m_chain_file->temp_path();
    auto w = open_chain_writers(m_chain_file->temp_path(), p, m_wo, m_stream_all, m_exec);
    if (!w) return w.error();
    m_writer = std::move(w->tiled);
    m_stream_writer = std::move(w->stream);
    return {};
}

void TiledChainJob::make_downsamplers() {
    const Plan& p = plan();
    const int W = p.info.width, H = p.info.height, C = p.info.channels;
    m_downs.resize(size_t(p.levels));
    m_tiles.resize(size_t(p.levels));
    for (int l = 1; l < p.levels && (l == 1 || m_stream_all); ++l) {
        const LevelSize prev = mip_level_size(W, H, l - 1), sz = mip_level_size(W, H, l);
        detail::StreamingDownsampler::RowSink sink;
        if (m_stream_all) {
            sink = [this, l](int k, const float* row) { on_level_row(l, k, row); };
            const int ntiles = (sz.height + m_o.tile_height - 1) / m_o.tile_height;
            m_tiles[size_t(l)].buf.resize(size_t(ntiles));
            m_tiles[size_t(l)].filled.assign(size_t(ntiles), 0);
        }
        m_downs[size_t(l)] = std::make_unique<detail::StreamingDownsampler>(
            prev.width, prev.height, C, sz.width, sz.height, m_o.mip.filter, m_o.mip.wrap_s,
            m_o.mip.wrap_t, sink);
    }
}

// Row k of level l (stream_all): fed to level l+1, gathered into its tile row, and the
// tile row put in storage form, encoded and written once it is complete.
void TiledChainJob::on_level_row(int l, int k, const float* row) {
    if (!m_stream_status.ok()) return;
    const Plan& p = plan();
    const int C = p.info.channels;
    const LevelSize sz = mip_level_size(p.info.width, p.info.height, l);
    if (l + 1 < p.levels) m_downs[size_t(l + 1)]->push_row(k, row);
    const int th = m_o.tile_height, t = k / th;
    TileRows& tr = m_tiles[size_t(l)];
    const int rows_here = std::min(th, sz.height - t * th);
    if (!tr.buf[size_t(t)]) {
        if (tr.spare && tr.spare->height() == rows_here)
            tr.buf[size_t(t)] = std::move(tr.spare);  // every row is overwritten
        else
            tr.buf[size_t(t)] =
                std::make_unique<Image>(Image::uninitialized(sz.width, rows_here, C));
    }
    Image& b = *tr.buf[size_t(t)];
    std::copy(row, row + size_t(sz.width) * C, b.view().row(k - t * th));
    if (++tr.filled[size_t(t)] < rows_here) return;
    finish_level(b.cview(), b.view(), m_fin, -1.0, m_exec);
    if (m_encode_8bit)  // (the same bytes as encode_level, without pow per texel)
        m_from_linear->apply_8bit(b.view(), m_color, m_exec);
    else
        encode_level(b.view(), *m_from_linear, m_o.mip.normal_map, p.alpha, m_exec);
    m_stream_status = m_stream_writer->write_rows(l, t * th, b.cview());
    tr.spare = std::move(tr.buf[size_t(t)]);
}

Status TiledChainJob::allocate_strips() {
    const ImageInfo& info = plan().info;
    const int rows = std::min(m_o.tile_height, info.height);
    for (auto& r : m_raw) {
        auto alloc = Image::create(info.width, rows, info.channels);
        if (!alloc) return alloc.error();
        r = std::move(alloc.value());
    }
    m_lin = Image(info.width, rows, info.channels);
    // Level 0 of float input into an 8/16-bit output: values outside [0, 1] are clipped
    // by the writer; counted so the report can say how many (coarser levels only
    // average them, and filter ringing there is not the input's range).
    m_count_clip = is_integer_pixel_type(plan().type) && info.is_float;
    m_level0_stats.emplace(info.channels);
    return {};
}

Status TiledChainJob::read_strip(int y0, int slot) {
    const int y1 = std::min(plan().info.height, y0 + m_o.tile_height);
    return m_reader->read_rows(y0, y1, m_raw[slot].view().rows(0, y1 - y0));
}

// Counts the strip's non-finite values (rows from y0) and repairs them unless the
// policy refuses them.
void TiledChainJob::screen_nonfinite(ImageView rows, int y0) {
    NonFiniteStats s = find_nonfinite(rows, m_exec);
    if (!s.count) return;
    if (m_nonfinite.count == 0) {
        m_nonfinite = s;
        m_nonfinite.first_y += y0;
    } else {
        m_nonfinite.count += s.count;
    }
    if (m_o.nan != NanPolicy::Refuse) repair_nonfinite(rows, m_o.nan, m_exec);
}

// Level 0's rows as stored: the raw rows when they pass through, else the linear rows
// put in the output's alpha form and encoding (into enc).
ConstImageView TiledChainJob::level0_as_stored(ConstImageView raw, ConstImageView lin,
                                               Image& enc) const {
    if (m_level0_passthrough) return raw;
    enc = Image::copy_of(lin);
    MipmapOptions fin = m_o.mip;
    fin.alpha_channel = plan().alpha;
    fin.premultiply = !plan().out_premult;
    fin.alpha_coverage_cutoff = 0.f;
    fin.normal_map = false;  // level 0 keeps the input's vectors
    finish_level(enc.cview(), enc.view(), fin, -1.0, m_exec);
    encode_level(enc.view(), *m_from_linear, m_o.mip.normal_map, plan().alpha, m_exec);
    return enc.cview();
}

Status TiledChainJob::store_level0_rows(int y0, ConstImageView rows) {
    if (m_stream_writer) {
        if (Status s = m_stream_writer->write_rows(0, y0, rows); !s) return s;
        return m_stream_status;
    }
    if (m_writer) return m_writer->write_level0_rows(y0, rows);
    const size_t n = size_t(rows.width) * size_t(rows.channels);
    for (int y = 0; y < rows.height; ++y)
        std::copy(rows.row(y), rows.row(y) + n, m_level0_copy.view().row(y0 + y));
    return {};
}

// One strip of level 0 (its raw rows in m_raw[slot]): NaN policy, linearise, feed
// level 1, write level 0 as stored.
Status TiledChainJob::process_strip(int y0, int slot) {
    const Plan& p = plan();
    const int W = p.info.width, H = p.info.height;
    const int y1 = std::min(H, y0 + m_o.tile_height);
    ImageView rv = m_raw[slot].view().rows(0, y1 - y0);
    if (p.info.is_float) screen_nonfinite(rv, y0);
    if (m_nonfinite.count && m_o.nan == NanPolicy::Refuse) return {};  // count them all
    if (m_coverage_on)
        for (int y = 0; y < rv.height; ++y)
            for (int x = 0; x < W; ++x)
                if (rv.at(x, y, p.alpha) > m_o.mip.alpha_coverage_cutoff)
                    ++m_coverage_above;
    ImageView lv = m_lin.view().rows(0, y1 - y0);
    std::copy(rv.data, rv.data + size_t(rv.height) * rv.row_stride, lv.data);
    m_decoder->apply(lv, m_exec);
    if (m_premultiply_in) premultiply_rows(lv, p.alpha, m_color);
    if (p.levels > 1) m_downs[1]->push(lv, m_exec);
    Image enc;
    const ConstImageView out0 = level0_as_stored(rv, lv, enc);
    if (m_count_clip) m_clipped += count_clipped(out0, m_exec);
    if (m_chain_file) m_level0_stats->add(out0, m_exec);
    if (Status s = store_level0_rows(y0, out0); !s) return s;
    if (m_progress && !m_progress(0.7f * float(y1) / float(H)))
        return Error{ErrorCode::Cancelled, "cancelled"};
    return {};
}

// Every strip of level 0. The read of the next strip and the processing of this one
// are two chunks of one parallel_for of the Executor (with one thread they run one
// after the other): the overlap is pure I/O pipelining and changes no value.
Status TiledChainJob::read_level0() {
    const int H = plan().info.height, strip = m_o.tile_height;
    if (Status s = read_strip(0, 0); !s) return s;
    for (int y0 = 0, slot = 0; y0 < H; y0 += strip, slot ^= 1) {
        const int next = y0 + strip;
        Status read_status, strip_status;
        m_exec.parallel_for(0, 2, 1, [&](size_t task, size_t) {
            if (task == 0 && next < H) read_status = read_strip(next, slot ^ 1);
            if (task == 1) strip_status = process_strip(y0, slot);
        });
        if (!strip_status) return strip_status;
        if (!read_status) return read_status;
    }
    return {};
}

// Level 0's verdicts (non-finite values, clipping) and, with level files, its file.
Status TiledChainJob::finish_level0() {
    if (m_nonfinite.count && m_o.nan == NanPolicy::Refuse)
        return nonfinite_error(m_input, m_nonfinite);
    if (m_clipped) m_report.warnings.push_back(clipped_warning(m_clipped, plan().type));
    m_report.nonfinite_repaired = m_nonfinite.count;
    if (m_nonfinite.count)
        m_report.warnings.push_back(nonfinite_repaired_warning(m_nonfinite.count, m_o.nan));
    if (plan().mipfile) return {};
    if (Status s = write_level_file(m_first_out, m_level0_copy.cview(), plan(), m_o, m_meta,
                                    m_report);
        !s)
        return s;
    m_level0_copy = Image();
    return {};
}

Status TiledChainJob::write_coarser_levels_and_commit() {
    const Plan& p = plan();
    if (!m_stream_all && p.levels > 1) {
        const double coverage_target =
            m_coverage_on ? double(m_coverage_above) /
                                double(size_t(p.info.width) * size_t(p.info.height))
                          : -1.0;
        if (Status s = write_coarse_levels(*m_downs[1], p, m_o, m_fin, coverage_target,
                                           *m_from_linear, m_writer.get(), m_output, m_meta,
                                           m_report, m_exec, m_progress);
            !s)
            return s;
    }
    if (m_stream_writer) {
        if (!m_stream_status.ok()) return m_stream_status;
        for (int l = 1; l < p.levels; ++l)
            if (!m_downs[size_t(l)]->done())
                return Error{ErrorCode::Internal,
                             "level " + std::to_string(l) + " incomplete"};
        if (Status s = m_stream_writer->commit(); !s) return s;
    }
    if (m_writer)
        if (Status s = m_writer->commit(); !s) return s;
    if (m_chain_file)
        if (Status s = publish_chain(*m_chain_file, p, *m_level0_stats, m_report); !s)
            return s;
    return {};
}

Result<MakeTextureReport> tiled_texture_job(
    const std::string& input, const std::string& output, const MakeTextureOptions& o,
    const Executor& exec, const ProgressCallback& progress, std::string* temp) {
    TiledChainJob job(input, output, o, exec, progress);
    return job.run(temp);
}

// The chain writers' messages name the temporary; the user knows the output's name.
Result<MakeTextureReport> make_tiled_texture(const std::string& input,
                                             const std::string& output,
                                             const MakeTextureOptions& o,
                                             const Executor& exec,
                                             const ProgressCallback& progress) {
    std::string temp;
    auto r = tiled_texture_job(input, output, o, exec, progress, &temp);
    if (r || temp.empty()) return r;
    std::string msg = r.error().message;
    for (size_t at = msg.find(temp); at != std::string::npos; at = msg.find(temp))
        msg.replace(at, temp.size(), output);
    return Error{r.error().code, msg};
}

}  // namespace

}  // namespace texkit
