// texbench encode: texkit's block encoders, error against time, charted
// (tools/texbench/engine/bench_encode.h).
#include "engine/bench_encode.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "common/spawn.h"
#include "engine/bench_chart.h"
#include "texkit/io/containers.h"
#include "texkit/io/io.h"

namespace texkit {
namespace {

namespace fs = std::filesystem;
using compress::BlockFormat;

// The peers (bench_encode.h): program, format, preset label, arguments before the
// input and output paths, arguments after them, output extension.
struct Peer {
    const char* name;
    BlockFormat format;
    const char* preset;
    std::vector<std::string> before, after;
    const char* ext;
};
std::vector<Peer> peers(int threads, bool hdr) {
    using F = BlockFormat;
    if (hdr)  // Debian's NVTT 2.0.8 has no BC6H (nvcompress lists -bc1..-bc5 only)
        return {{"astcenc",
                 F::ASTC_4x4_HDR,
                 "-medium",
                 {"-ch"},
                 {"4x4", "-medium", "-silent", "-j", std::to_string(threads)},
                 ".astc"}};
    return {{"rgbcx", F::BC1, "-L8", {"-1", "-L8", "-g", "-q"}, {}, ".dds"},
            {"rgbcx", F::BC1, "-L18", {"-1", "-L18", "-g", "-q"}, {}, ".dds"},
            {"bc7enc", F::BC7, "-C", {"-C", "-g", "-q"}, {}, ".dds"},
            {"nvcompress", F::BC1, "-bc1", {"-bc1", "-nomips"}, {}, ".dds"},
            {"astcenc",
             F::ASTC_4x4,
             "-medium",
             {"-cl"},
             {"4x4", "-medium", "-silent", "-j", std::to_string(threads)},
             ".astc"}};
}

// The level-0 blocks of a peer's file: DDS (after the 128-byte header and the DX10
// extension when its FourCC says so) or .astc (after its 16-byte header).
Result<std::vector<uint8_t>> peer_blocks(const std::string& path, BlockFormat f, int w,
                                         int h) {
    std::ifstream in(path, std::ios::binary);
    const std::vector<uint8_t> file{std::istreambuf_iterator<char>(in),
                                    std::istreambuf_iterator<char>()};
    size_t offset = 16;
    if (compress::block_is_astc(f) == false)
        offset =
            file.size() >= 88 && std::memcmp(file.data() + 84, "DX10", 4) == 0 ? 148 : 128;
    const size_t n = compress::level_block_bytes(f, w, h);
    if (file.size() < offset + n)
        return Error{ErrorCode::InputUnreadable,
                     path + ": shorter than a " + std::string(compress::to_string(f)) +
                         " level of " + std::to_string(w) + "x" + std::to_string(h)};
    return std::vector<uint8_t>(file.begin() + std::ptrdiff_t(offset),
                                file.begin() + std::ptrdiff_t(offset + n));
}

// One peer row: run the program on `input` (whole process timed), decode, measure.
EncodeRow run_peer(const Peer& p, const std::string& program, const std::string& image,
                   const std::string& input, ConstImageView img, const std::string& out,
                   const Executor& exec) {
    EncodeRow row;
    row.image = image, row.encoder = p.name, row.effort = p.preset;
    row.format = std::string(compress::to_string(p.format));
    row.bits_per_texel = compress::bits_per_texel(p.format);
    std::vector<std::string> args = p.before;
    args.push_back(input);
    args.push_back(out);
    args.insert(args.end(), p.after.begin(), p.after.end());
    const auto t0 = std::chrono::steady_clock::now();
    const JobOutcome r = texkit_cli::spawn_and_wait(program, args);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
            .count();
    if (r.exit_code != 0) {
        row.skipped = program + " failed: " + r.error;
        return row;
    }
    auto blocks = peer_blocks(out, p.format, img.width, img.height);
    std::error_code ec;
    fs::remove(out, ec);
    if (!blocks) {
        row.skipped = blocks.error().message;
        return row;
    }
    auto dec = compress::decode_level(blocks->data(), blocks->size(), img.width, img.height,
                                      p.format, exec);
    if (!dec) {
        row.skipped = dec.error().message;
        return row;
    }
    row.error = compress::measure_level_error(img, dec->cview(), p.format, false, exec);
    row.ms_per_megapixel = ms / (double(img.width) * img.height * 1e-6);
    return row;
}

// Every peer row for one image: run, or skipped with the reason.
// HDR images go to the HDR peers as an EXR (float), LDR ones as an 8-bit PNG.
Status peer_rows(const std::string& path, ConstImageView img, bool hdr,
                 const EncodeBenchOptions& o, const std::string& work_dir, size_t index,
                 const Executor& exec, std::vector<EncodeRow>* rows) {
    std::string why;
    if (!o.peers || work_dir.empty())
        why = "peers disabled";
    else if (o.normal_map || img.channels != 3)
        why = "peers run on RGB images only (this one has " + std::to_string(img.channels) +
              (o.normal_map ? " channels, a normal map)" : " channels)");
    const std::string input = (fs::path(work_dir) / ("peer_input" + std::to_string(index) +
                                                     (hdr ? ".exr" : ".png")))
                                  .string();
    if (why.empty()) {
        WriteOptions wo;
        wo.type = hdr ? PixelType::Float : PixelType::UInt8;
        if (Status s = write_image(input, img, wo); !s) return s;
    }
    for (const Peer& p : peers(exec.threads(), hdr)) {
        const std::string program =
            std::string(p.name) == "rgbcx" || std::string(p.name) == "bc7enc"
                ? texkit_cli::find_program((fs::path(o.anchors_dir) / "bc7enc").string())
                : texkit_cli::find_program(p.name);
        EncodeRow row;
        if (why.empty() && !program.empty()) {
            const std::string out =
                (fs::path(work_dir) / ("peer_out" + std::string(p.ext))).string();
            row = run_peer(p, program, path, input, img, out, exec);
        } else {
            row.image = path, row.encoder = p.name, row.effort = p.preset;
            row.format = std::string(compress::to_string(p.format));
            row.skipped =
                !why.empty() ? why
                : std::string(p.name) == "rgbcx" || std::string(p.name) == "bc7enc"
                    ? "bc7enc not found in " + o.anchors_dir
                    : std::string(p.name) + " not found on PATH";
        }
        rows->push_back(row);
    }
    std::error_code ec;
    fs::remove(input, ec);
    return {};
}

Result<std::vector<BlockFormat>> parse_formats(const std::vector<std::string>& names) {
    std::vector<BlockFormat> out;
    for (const std::string& n : names) {
        const auto cf = parse_container_format(n);
        const auto bf = cf ? container_block_format(*cf) : std::nullopt;
        if (!bf)
            return Error{ErrorCode::InvalidArgument, "'" + n + "' is not a block format"};
        out.push_back(*bf);
    }
    return out;
}

// HDR formats (BC6H, ASTC HDR) for float images, LDR ones for the others: an LDR
// encoder would clip the HDR range, and an HDR one sees only [0, 1] of an 8-bit image.
Status check_formats_suit(const std::vector<BlockFormat>& formats, const std::string& path,
                          bool hdr) {
    for (BlockFormat f : formats)
        if (compress::block_is_float(f) != hdr)
            return Error{ErrorCode::InvalidArgument,
                         std::string(compress::to_string(f)) + ": " +
                             (hdr ? "an LDR format, and " + path + " is HDR (float)"
                                  : "an HDR format, and " + path +
                                        " is not float (EXR/HDR input needed)")};
    return {};
}

// The error measured on the chart: mean angle for normal maps, else RMSE.
double chart_error(const EncodeRow& r, bool normal_map) {
    return normal_map ? r.error.mean_angle_deg : r.error.rmse;
}

// Marks the Pareto front of rows [b, e) (minimise time and error; ties kept).
void mark_front(std::vector<EncodeRow>& rows, size_t b, size_t e, bool normal_map) {
    for (size_t i = b; i < e; ++i) {
        if (!rows[i].skipped.empty()) continue;
        bool dominated = false;
        for (size_t j = b; j < e && !dominated; ++j) {
            if (j == i || !rows[j].skipped.empty()) continue;
            const double ti = rows[i].ms_per_megapixel, tj = rows[j].ms_per_megapixel;
            const double ei = chart_error(rows[i], normal_map),
                         ej = chart_error(rows[j], normal_map);
            dominated = (tj <= ti && ej < ei) || (tj < ti && ej <= ei);
        }
        rows[i].pareto = !dominated;
    }
}

// One texkit row: encode (timed), decode, measure.
Result<EncodeRow> measure_row(const std::string& path, ConstImageView img, BlockFormat f,
                              compress::Effort effort, const EncodeBenchOptions& o,
                              const Executor& exec) {
    EncodeRow row;
    row.image = path;
    row.encoder = "texkit";
    row.format = std::string(compress::to_string(f));
    row.effort = std::string(compress::to_string(effort));
    row.bits_per_texel = compress::bits_per_texel(f);
    std::vector<uint8_t> bytes;
    double best = 1e300;
    for (int k = 0; k < (o.timing ? o.repeats : 1); ++k) {
        bytes.clear();
        const auto t0 = std::chrono::steady_clock::now();
        if (Status s = compress::encode_level(img, f, effort, o.normal_map, exec, &bytes);
            !s)
            return s;
        best = std::min(best, std::chrono::duration<double, std::milli>(
                                  std::chrono::steady_clock::now() - t0)
                                  .count());
    }
    if (o.timing) row.ms_per_megapixel = best / (double(img.width) * img.height * 1e-6);
    auto dec = compress::decode_level(bytes.data(), bytes.size(), img.width, img.height, f,
                                      o.normal_map, exec);
    if (!dec) return dec.error();
    row.error = compress::measure_level_error(img, dec->cview(), f, o.normal_map, exec);
    return row;
}

}  // namespace

std::vector<BlockFormat> encode_bench_default_formats(int channels, bool normal_map,
                                                      bool hdr) {
    using F = BlockFormat;
    if (hdr)
        return {F::BC6H, F::BC6H_SF, F::ASTC_4x4_HDR, F::ASTC_6x6_HDR, F::ASTC_8x8_HDR};
    const std::vector<F> astc{F::ASTC_4x4, F::ASTC_6x6, F::ASTC_8x8};
    std::vector<F> out;
    if (normal_map)
        out = {F::BC5, F::BC7};
    else if (channels == 1)
        return {F::BC4};
    else if (channels == 2 || channels == 4)
        out = {F::BC1A, F::BC3, F::BC7};
    else
        out = {F::BC1, F::BC7};
    out.insert(out.end(), astc.begin(), astc.end());
    return out;
}

Result<EncodeBenchReport> measure_encode_bench(const std::vector<std::string>& images,
                                               const EncodeBenchOptions& o,
                                               const std::string& work_dir) {
    if (images.empty()) return Error{ErrorCode::InvalidArgument, "no input image"};
    if (o.repeats < 1) return Error{ErrorCode::InvalidArgument, "repeats must be >= 1"};
    auto given = parse_formats(o.formats);
    if (!given) return given.error();
    Executor exec(o.threads);
    EncodeBenchReport rep;
    rep.images = images;
    rep.threads = exec.threads();
    rep.repeats = o.repeats;
    rep.normal_map = o.normal_map;
    rep.timed = o.timing;
    for (const std::string& path : images) {
        ImageInfo info;
        auto img = read_image(path, &info);
        if (!img) return img.error();
        const bool hdr = info.is_float;
        const size_t first = rep.rows.size();
        const auto formats = given->empty() ? encode_bench_default_formats(
                                                  img->channels(), o.normal_map, hdr)
                                            : given.value();
        if (Status s = check_formats_suit(formats, path, hdr); !s) return s;
        rep.hdr = rep.hdr || hdr;
        for (BlockFormat f : formats)
            for (compress::Effort e : o.efforts) {
                auto row = measure_row(path, img->cview(), f, e, o, exec);
                if (!row) return Error{row.error().code, path + ": " + row.error().message};
                rep.rows.push_back(std::move(row.value()));
            }
        if (Status s =
                peer_rows(path, img->cview(), hdr, o, work_dir, first, exec, &rep.rows);
            !s)
            return s;
        mark_front(rep.rows, first, rep.rows.size(), o.normal_map);
    }
    return rep;
}

std::string encode_bench_json(const EncodeBenchReport& rep) {
    auto num = [](double v) {
        return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
    };
    nlohmann::json rows = nlohmann::json::array();
    for (const EncodeRow& r : rep.rows) {
        nlohmann::json j = {{"image", r.image},
                            {"encoder", r.encoder},
                            {"format", r.format},
                            {"effort", r.effort},
                            {"pareto", r.pareto}};
        if (!r.skipped.empty()) {
            j["skipped"] = r.skipped;
        } else {
            j["bits_per_texel"] = r.bits_per_texel;
            j["psnr"] = num(r.error.psnr);
            j["rmse"] = r.error.rmse;
            j["max_error"] = r.error.max_error;
            if (rep.normal_map) {
                j["mean_angle_deg"] = r.error.mean_angle_deg;
                j["max_angle_deg"] = r.error.max_angle_deg;
            }
            j["ms_per_megapixel"] = rep.timed ? num(r.ms_per_megapixel) : nlohmann::json();
        }
        rows.push_back(j);
    }
    return nlohmann::json({{"images", rep.images},
                           {"threads", rep.threads},
                           {"repeats", rep.repeats},
                           {"timed", rep.timed},
                           {"normal_map", rep.normal_map},
                           {"hdr", rep.hdr},
                           {"rows", rows}})
        .dump(2);
}

namespace {

std::string page(const EncodeBenchReport& rep, const std::vector<std::string>& dirs) {
    std::string h =
        "<!doctype html><html><head><meta charset=\"utf-8\"><title>texbench encode</title>"
        "<style>body{font-family:sans-serif}td,th{padding:2px 8px;text-align:right}"
        "td:first-child,td:nth-child(2){text-align:left}.front{color:#d62728}</style>"
        "</head><body><h1>texbench encode</h1><p>Error of the decoded level 0 against "
        "the stored values; time of the encode call alone (minimum of " +
        std::to_string(rep.repeats) + " runs, " + std::to_string(rep.threads) +
        " threads, wall clock: it depends on the machine's load). Red: the Pareto front "
        "of time against error.</p>";
    for (size_t i = 0; i < rep.images.size(); ++i) {
        h += "<h2>" + html_escape(rep.images[i]) + "</h2><img src=\"" + dirs[i] +
             "/chart.svg\" alt=\"chart\"><table><tr><th>encoder</th><th>format</th>"
             "<th>effort</th><th>bits/texel</th><th>PSNR dB</th><th>RMSE</th>" +
             std::string(rep.normal_map ? "<th>mean angle</th>" : "") +
             "<th>ms/MP</th></tr>";
        for (const EncodeRow& r : rep.rows) {
            if (r.image != rep.images[i]) continue;
            h += std::string("<tr") + (r.pareto ? " class=\"front\"" : "") + "><td>" +
                 r.encoder + "</td><td>" + r.format + "</td><td>" + r.effort + "</td>";
            if (!r.skipped.empty()) {
                h += "<td colspan=\"5\">skipped: " + html_escape(r.skipped) + "</td></tr>";
                continue;
            }
            char buf[200];
            std::snprintf(buf, sizeof buf, "<td>%.2f</td><td>%.2f</td><td>%.3f</td>",
                          r.bits_per_texel, r.error.psnr, r.error.rmse);
            h += buf;
            if (rep.normal_map) {
                std::snprintf(buf, sizeof buf, "<td>%.3f</td>", r.error.mean_angle_deg);
                h += buf;
            }
            std::snprintf(buf, sizeof buf, "<td>%.1f</td></tr>", r.ms_per_megapixel);
            h += buf;
        }
        h += "</table>";
    }
    return h + "</body></html>\n";
}

}  // namespace

Result<EncodeBenchReport> run_encode_bench(const std::vector<std::string>& images,
                                           const std::string& out_dir,
                                           const EncodeBenchOptions& o) {
    // Refuse bad requests before creating anything.
    const auto given = parse_formats(o.formats);
    if (!given) return given.error();
    for (const std::string& path : images) {
        if (std::error_code e; !fs::is_regular_file(path, e))
            return Error{ErrorCode::InputNotFound, path + ": no such file"};
        // The header says whether the formats asked for suit the image.
        auto reader = ImageReader::open(path);
        if (!reader) return reader.error();
        if (Status s = check_formats_suit(given.value(), path, (*reader)->info().is_float);
            !s)
            return s;
    }
    const fs::path dir(out_dir);
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) return Error{ErrorCode::OutputError, out_dir + ": " + ec.message()};
    auto rep = measure_encode_bench(images, o, out_dir);
    if (!rep) return rep;
    std::vector<std::string> dirs;
    for (size_t i = 0; i < images.size(); ++i) {
        // STEM, or STEM-k when two inputs share a stem.
        std::string stem = fs::path(images[i]).stem().string();
        if (std::count(dirs.begin(), dirs.end(), stem)) stem += "-" + std::to_string(i);
        dirs.push_back(stem);
        fs::create_directories(dir / stem, ec);
        if (ec)
            return Error{ErrorCode::OutputError,
                         (dir / stem).string() + ": " + ec.message()};
        ChartPlot plot;
        plot.title = "texbench encode: " + fs::path(images[i]).filename().string();
        plot.x_title = "ms per megapixel (log scale; encode call, wall clock)";
        plot.y_title = rep->normal_map ? "mean angular error, degrees (log scale)"
                       : rep->hdr      ? "RMSE, tone-mapped x/(1+x) units (log scale)"
                                       : "RMSE, 8-bit steps (log scale)";
        for (const EncodeRow& r : rep->rows)
            if (r.image == images[i] && r.skipped.empty())
                plot.points.push_back({(r.encoder == "texkit" ? "" : r.encoder + " ") +
                                           r.format + " " + r.effort,
                                       r.ms_per_megapixel, chart_error(r, rep->normal_map),
                                       r.pareto});
        if (Status s = write_chart_plot((dir / stem).string(), plot); !s) return s;
    }
    if (Status s = write_text(dir / "results.json", encode_bench_json(rep.value())); !s)
        return s;
    if (Status s = write_text(dir / "index.html", page(rep.value(), dirs)); !s) return s;
    return rep;
}

}  // namespace texkit
