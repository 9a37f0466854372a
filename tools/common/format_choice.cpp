#include "common/format_choice.h"

#include <cmath>

namespace texkit_cli {

void add_auto_format_options(CLI::App& app, AutoFormatBounds* b, bool normal_maps) {
    app.add_option("--min-psnr", b->min_psnr,
                   "--format auto|auto-astc: the fewest bits per texel whose level 0 "
                   "reaches this PSNR (dB, over the stored values; HDR: tone-mapped)")
        ->check(CLI::PositiveNumber);
    app.add_option("--max-error", b->max_error,
                   "--format auto|auto-astc: the fewest bits per texel whose level 0 "
                   "has at most this RMSE (8-bit steps of the stored values; HDR: "
                   "tone-mapped x/(1+x) units)")
        ->check(CLI::PositiveNumber);
    if (normal_maps)
        app.add_option("--max-angle", b->max_angle,
                       "--format auto|auto-astc with --normal-map: the fewest bits whose "
                       "level 0 has at most this mean angular error (degrees)")
            ->check(CLI::PositiveNumber);
    else  // accepted only to be refused with the reason (max_angle_refusal)
        app.add_option("--max-angle", b->max_angle,
                       "Refused: these outputs hold colour, not normals (use --min-psnr "
                       "or --max-error)")
            ->check(CLI::PositiveNumber);
}

std::string max_angle_refusal(const AutoFormatBounds& b) {
    if (b.max_angle == 0) return "";
    return "--max-angle: texconv's outputs are environment maps (colour), not normal "
           "maps, so there is no angle to bound; use --min-psnr or --max-error "
           "(texgen mipmap --normal-map takes --max-angle)";
}

nlohmann::json format_choice_json(const std::string& family_name, const AutoFormatBounds& b,
                                  const std::string& chosen,
                                  const std::vector<texkit::FormatTrialReport>& trials,
                                  bool normal_map) {
    nlohmann::json bound = nlohmann::json::object();
    if (b.min_psnr > 0) bound["min_psnr"] = b.min_psnr;
    if (b.max_error > 0) bound["max_error"] = b.max_error;
    if (b.max_angle > 0) bound["max_angle_deg"] = b.max_angle;
    nlohmann::json list = nlohmann::json::array();
    bool met = false;
    for (const auto& t : trials) {
        nlohmann::json j = {{"format", t.format},
                            {"bits_per_texel", t.bits_per_texel},
                            {"rmse", t.rmse},
                            {"max_error", t.max_error},
                            {"meets", t.meets}};
        // PSNR of an exact level is infinite: JSON null.
        j["psnr"] = std::isinf(t.psnr) ? nlohmann::json() : nlohmann::json(t.psnr);
        if (normal_map) j["mean_angle_deg"] = t.mean_angle_deg;
        met = met || (t.meets && t.format == chosen);
        list.push_back(j);
    }
    return {{"family", family_name == "auto-astc" ? "astc" : "bc"},
            {"bound", bound},
            {"chosen", chosen},
            {"met", met},
            {"trials", list}};
}

}  // namespace texkit_cli
