#!/usr/bin/env bash
# texconv against cmft (../shared/anchors/cmft, built from its public source; never part
# of texkit) in one run on the same inputs, both on 2 threads:
# - conversions (cmft --filter none): lat-long 4096x2048 -> 6 x 1024^2, lat-long
#   1024x512 -> 6 x 256^2 and 6 x 1024^2 -> lat-long 4096x2048, on the analytic map of
#   bench/envmap_truth.cpp (smooth terms and a 6-degree Gaussian lobe), float in and
#   float out (texconv: uncompressed float OpenEXR in, rgba32f DDS or uncompressed float
#   OpenEXR out; cmft: rgba32f DDS in and out, its lat-long u mirrored to its own
#   convention so that both see the same environment). Max and RMS error against the
#   analytic function at every output texel centre (envmap_truth error);
# - GGX/Phong radiance prefiltering (cmft --filter radiance, 6 x 256^2, 7 levels) and
#   irradiance, on a smooth noisy sky (accuracy: tests/unit/test_prefilter.cpp).
# Reports wall time, CPU time (user + system) and peak RSS (GNU time) and the load
# average. Usage: bench/compare_envmap.sh BUILD_DIR [CMFT]
# (BUILD_DIR needs texconv and envmap_truth: cmake --build BUILD_DIR --target texconv
# envmap_truth.)
set -euo pipefail
build=${1:?usage: $0 BUILD_DIR [CMFT]}
here=$(cd "$(dirname "$0")" && pwd)
# The anchors live at ../shared/anchors beside the repository (or beside a worktree's
# parent directory).
cmft=${2:-}
for c in "$here/../../shared/anchors/cmft" "$here/../../../shared/anchors/cmft"; do
    [ -z "$cmft" ] && [ -x "$c" ] && cmft=$c
done
cmft=${cmft:-$here/../../shared/anchors/cmft}
texconv="$build/tools/texconv"
truth="$build/bench/envmap_truth"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
command -v oiiotool >/dev/null || { echo "oiiotool not found" >&2; exit 1; }
[ -x /usr/bin/time ] || { echo "GNU time (/usr/bin/time) not found" >&2; exit 1; }
[ -x "$truth" ] || { echo "$truth not built (--target envmap_truth)" >&2; exit 1; }
have_cmft=1
[ -x "$cmft" ] || { echo "cmft not found at $cmft: its rows are skipped" >&2; have_cmft=0; }

"$truth" latlong 4096 "$tmp/ll4096.exr" "$tmp/ll4096.dds"
"$truth" latlong 1024 "$tmp/ll1024.exr" "$tmp/ll1024.dds"
"$truth" cube 1024 "$tmp/cube1024.exr" "$tmp/cube1024.dds"
# A smooth noisy sky for the prefilters, as Radiance HDR (cmft reads it).
oiiotool --pattern fill:top=1.0,0.9,0.8:bottom=0.1,0.15,0.2 1024x512 3 \
    --pattern noise:type=gaussian:mean=0:stddev=0.05 1024x512 3 --add \
    -d float -o "$tmp/sky1024.hdr"
echo "load before: $(uptime)"

# run LABEL OUTPUT [--mirror-u] -- COMMAND...: one row, with the error of OUTPUT
# against the analytic map unless OUTPUT is "-".
run() {
    local label=$1 out=$2 mirror=""
    shift 2
    [ "$1" = "--mirror-u" ] && { mirror=--mirror-u; shift; }
    [ "$1" = "--" ] && shift
    /usr/bin/time -f "%e %U %S %M" -o "$tmp/time" "$@" >/dev/null 2>"$tmp/err" ||
        { echo "$label: FAILED: $(tail -1 "$tmp/err")"; return 0; }
    read -r wall user sys rss <"$tmp/time"
    local err=""
    [ "$out" != "-" ] && err=", $("$truth" error "$out" $mirror)"
    printf '%s: %s s wall, %.2f s CPU, %d MiB peak RSS%s\n' "$label" "$wall" \
        "$(echo "$user + $sys" | bc)" $((rss / 1024)) "$err"
}
for w in 4096 1024; do
    n=$((w / 4))
    run "texconv lat-long ${w}x$((w / 2)) -> 6 x ${n}^2 rgba32f DDS (2 threads)" "$tmp/t$w.dds" -- \
        "$texconv" "$tmp/ll$w.exr" --to cube --face-size "$n" --format rgba32f \
        -o "$tmp/t$w.dds" --threads 2 -q
    [ "$have_cmft" = 1 ] && run "cmft --filter none ${w}x$((w / 2)) -> 6 x ${n}^2 (2 threads)" \
        "$tmp/c$w.dds" -- "$cmft" --input "$tmp/ll$w.dds" --filter none --dstFaceSize "$n" \
        --numCpuProcessingThreads 2 --useOpenCL false --output0 "$tmp/c$w" \
        --output0params dds,rgba32f,cubemap
done
run "texconv 6 x 1024^2 -> lat-long 4096x2048 float EXR (2 threads)" "$tmp/tll.exr" -- \
    "$texconv" "$tmp/cube1024.exr" --to latlong --width 4096 --type float \
    --compression none -o "$tmp/tll.exr" --threads 2 -q
[ "$have_cmft" = 1 ] && run "cmft --filter none 6 x 1024^2 -> lat-long 4096x2048 (2 threads)" \
    "$tmp/cll.dds" --mirror-u -- "$cmft" --input "$tmp/cube1024.dds" --filter none \
    --dstFaceSize 1024 --numCpuProcessingThreads 2 --useOpenCL false \
    --output0 "$tmp/cll" --output0params dds,rgba32f,latlong
run "texconv --prefilter radiance 1024x512 -> 6 x 256^2, 7 levels, rgba32f (2 threads)" - -- \
    "$texconv" "$tmp/sky1024.hdr" --prefilter radiance --face-size 256 --levels 7 \
    --format rgba32f -o "$tmp/rad.dds" --threads 2 -q
run "texconv --prefilter radiance --sample-error 0.01 (the issue's 1% RMS), same sizes" - -- \
    "$texconv" "$tmp/sky1024.hdr" --prefilter radiance --face-size 256 --levels 7 \
    --sample-error 0.01 --format rgba32f -o "$tmp/rad1.dds" --threads 2 -q
run "texconv --prefilter irradiance 1024x512 -> 6 x 32^2 (2 threads)" - -- \
    "$texconv" "$tmp/sky1024.hdr" --prefilter irradiance -o "$tmp/irr.dds" --threads 2 -q
if [ "$have_cmft" = 1 ]; then
    # cmft's defaults (glossScale 10, glossBias 1, phongbrdf): specular power per level
    # 2^(10 g + 1), g = 1 - i/(L-1).
    run "cmft --filter radiance 1024x512 -> 6 x 256^2, 7 levels (2 threads)" - -- \
        "$cmft" --input "$tmp/sky1024.hdr" --filter radiance --srcFaceSize 256 \
        --dstFaceSize 256 --mipCount 7 --excludeBase false --glossScale 10 --glossBias 1 \
        --lightingModel phongbrdf --numCpuProcessingThreads 2 --useOpenCL false \
        --generateMipChain false --output0 "$tmp/cmft_rad" --output0params dds,rgba32f,cubemap
    run "cmft --filter irradiance 1024x512 -> 6 x 32^2 (1 thread)" - -- \
        "$cmft" --input "$tmp/sky1024.hdr" --filter irradiance --dstFaceSize 32 \
        --useOpenCL false --output0 "$tmp/cmft_irr" --output0params dds,rgba32f,cubemap
fi
# Radiance accuracy against brute-force GGX quadrature of the same sky (envmap_truth
# radiance-error: 200 texel centres per level, relative RMS). texconv's levels hold GGX
# at r_i = i/6. cmft's hold a Phong lobe of power n_i = 2^(10 g + 1), g = 1 - i/6: it
# is compared with the GGX lobe of the same width, alpha^2 = 1 / (2 n + 1) (Blinn-Phong
# n_b = 2/alpha^2 - 2 with the reflection lobe's n = n_b / 4), so its figure includes
# the lobes' difference in shape; cmft sees the lat-long with u reversed (--mirror-u).
echo "texconv radiance vs GGX brute force: $("$truth" radiance-error "$tmp/sky1024.hdr" \
    "$tmp/rad.dds" "$(awk 'BEGIN { for (i = 0; i < 7; i++) printf "%s%.6f", i ? "," : "", i / 6 }')")"
echo "texconv radiance at --sample-error 0.01 vs GGX brute force: $("$truth" radiance-error \
    "$tmp/sky1024.hdr" "$tmp/rad1.dds" "$(awk 'BEGIN { for (i = 0; i < 7; i++) printf "%s%.6f", i ? "," : "", i / 6 }')")"
[ "$have_cmft" = 1 ] && [ -f "$tmp/cmft_rad.dds" ] &&
    echo "cmft radiance vs GGX brute force (matched width): $("$truth" radiance-error \
    "$tmp/sky1024.hdr" "$tmp/cmft_rad.dds" "$(awk 'BEGIN { for (i = 0; i < 7; i++) {
        n = 2 ^ (10 * (1 - i / 6) + 1); printf "%s%.6f", i ? "," : "", sqrt(1 / sqrt(2 * n + 1)) } }')" \
    --mirror-u)"
echo "load after: $(uptime)"
