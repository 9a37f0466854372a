// The automatic container format (--format auto|auto-astc) in texgen mipmap and
// texconv: the bound flags and the JSON of the choice, shared so both tools speak alike.
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "texkit/jobs/texture.h"

namespace texkit_cli {

// The bounds of the automatic format (texkit::compress::ErrorBound).
struct AutoFormatBounds {
    double min_psnr = 0, max_error = 0, max_angle = 0;
};
// --min-psnr and --max-error on `app`, and --max-angle when `normal_maps` (texgen).
// Without `normal_maps` (texconv: environment maps, colour only) --max-angle is still
// parsed, so that max_angle_refusal can say why it is refused.
void add_auto_format_options(CLI::App& app, AutoFormatBounds* bounds, bool normal_maps);
// The one-line usage error for a --max-angle given to a tool without normal maps, or ""
// when none was given.
std::string max_angle_refusal(const AutoFormatBounds& b);

// {"family", "bound": {...}, "chosen", "met", "trials": [{"format", "bits_per_texel",
// "psnr" (null when exact), "rmse", "max_error", ["mean_angle_deg",] "meets"}]}:
// the candidates tried on level 0, in the order tried. `family_name` is the --format
// value ("auto" or "auto-astc").
nlohmann::json format_choice_json(const std::string& family_name, const AutoFormatBounds& b,
                                  const std::string& chosen,
                                  const std::vector<texkit::FormatTrialReport>& trials,
                                  bool normal_map);

}  // namespace texkit_cli
