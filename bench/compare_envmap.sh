#!/usr/bin/env bash
# texconv against cmft (../shared/anchors/cmft, built from its public source; never part
# of texkit) in one run on the same inputs: lat-long -> cube conversion (--filter none)
# and GGX/Phong radiance prefiltering (cmft --filter radiance, 6 x 256^2, 7 levels, from
# a 1024x512 map), both on 2 threads. Reports wall time, user time and peak RSS (GNU
# time) and the load average. Accuracy is not compared here: cmft addresses texels at
# their corners and its radiance lobe is Phong, not GGX (docs/performance.md,
# docs/envmap.md); tests/unit/test_prefilter.cpp holds texkit's accuracy against brute
# force. Usage: bench/compare_envmap.sh BUILD_DIR [CMFT]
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
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
command -v oiiotool >/dev/null || { echo "oiiotool not found" >&2; exit 1; }
[ -x /usr/bin/time ] || { echo "GNU time (/usr/bin/time) not found" >&2; exit 1; }
have_cmft=1
[ -x "$cmft" ] || { echo "cmft not found at $cmft: its rows are skipped" >&2; have_cmft=0; }

# Smooth analytic-like skies: a vertical gradient plus noise, float RGB, as .hdr (cmft
# reads Radiance HDR) and .exr (texconv reads both).
for w in 1024 4096; do
    h=$((w / 2))
    oiiotool --pattern fill:top=1.0,0.9,0.8:bottom=0.1,0.15,0.2 "${w}x${h}" 3 \
        --pattern noise:type=gaussian:mean=0:stddev=0.05 "${w}x${h}" 3 --add \
        -d float -o "$tmp/sky$w.hdr"
done
echo "load before: $(uptime)"

run() {
    local label=$1
    shift
    /usr/bin/time -f "$label: %e s wall, %U s user, %M KiB peak RSS" "$@" >/dev/null 2>"$tmp/err" ||
        { echo "$label: FAILED: $(tail -1 "$tmp/err")"; return 0; }
    grep -E "s wall" "$tmp/err" || true
}
for w in 1024 4096; do
    n=$((w / 4))
    run "texconv lat-long ${w}x$((w / 2)) -> 6 x ${n}^2 rgba32f DDS (2 threads)" \
        "$texconv" "$tmp/sky$w.hdr" --to cube --face-size "$n" --format rgba32f \
        -o "$tmp/t$w.dds" --threads 2 -q
    [ "$have_cmft" = 1 ] && run "cmft --filter none ${w}x$((w / 2)) -> 6 x ${n}^2 (2 threads)" \
        "$cmft" --input "$tmp/sky$w.hdr" --filter none --dstFaceSize "$n" \
        --numCpuProcessingThreads 2 --useOpenCL false --output0 "$tmp/c$w" \
        --output0params dds,rgba32f,cubemap
done
run "texconv --prefilter radiance 1024x512 -> 6 x 256^2, 7 levels, rgba32f (2 threads)" \
    "$texconv" "$tmp/sky1024.hdr" --prefilter radiance --face-size 256 --levels 7 \
    --format rgba32f -o "$tmp/rad.dds" --threads 2 -q
run "texconv --prefilter irradiance 1024x512 -> 6 x 32^2 (2 threads)" \
    "$texconv" "$tmp/sky1024.hdr" --prefilter irradiance -o "$tmp/irr.dds" --threads 2 -q
if [ "$have_cmft" = 1 ]; then
    # cmft's defaults (glossScale 10, glossBias 1, phongbrdf): specular power per level
    # 2^(10 g + 1), g = 1 - i/(L-1).
    run "cmft --filter radiance 1024x512 -> 6 x 256^2, 7 levels (2 threads)" \
        "$cmft" --input "$tmp/sky1024.hdr" --filter radiance --srcFaceSize 256 \
        --dstFaceSize 256 --mipCount 7 --excludeBase false --glossScale 10 --glossBias 1 \
        --lightingModel phongbrdf --numCpuProcessingThreads 2 --useOpenCL false \
        --generateMipChain false --output0 "$tmp/cmft_rad" --output0params dds,rgba32f,cubemap
    run "cmft --filter irradiance 1024x512 -> 6 x 32^2 (1 thread)" \
        "$cmft" --input "$tmp/sky1024.hdr" --filter irradiance --dstFaceSize 32 \
        --useOpenCL false --output0 "$tmp/cmft_irr" --output0params dds,rgba32f,cubemap
fi
echo "load after: $(uptime)"
