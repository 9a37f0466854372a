#!/usr/bin/env bash
# End-to-end cost of `texgen normal` / `texgen ao` on an 8192^2 16-bit height file,
# against plain copies of the same file (cp, and oiiotool read + write, which decodes and
# encodes the same bytes without any maths). Reports wall time, user time and peak RSS
# (GNU time). Usage: bench/compare_normalmap.sh BUILD_DIR [SIZE]
set -euo pipefail
build=${1:?usage: $0 BUILD_DIR [SIZE]}
size=${2:-8192}
texgen="$build/tools/texgen"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
command -v oiiotool >/dev/null || { echo "oiiotool not found" >&2; exit 1; }
[ -x /usr/bin/time ] || { echo "GNU time (/usr/bin/time) not found" >&2; exit 1; }

h="$tmp/height.tif"
oiiotool --pattern noise:type=uniform:min=0:max=1 "${size}x${size}" 1 -d uint16 \
    --compression none -o "$h"
echo "input: $h (${size}x${size}, 1 channel uint16, uncompressed TIFF, $(du -h "$h" | cut -f1))"

run() {
    local label=$1
    shift
    /usr/bin/time -f "$label: %e s wall, %U s user, %M KiB peak RSS" "$@" >/dev/null
}
run "cp (same bytes)" cp "$h" "$tmp/copy.tif"
run "oiiotool read + write uint16 (same bytes, decoded)" \
    oiiotool "$h" --compression none -o "$tmp/copy2.tif"
for k in forward central sobel scharr sobel5; do
    run "texgen normal --kernel $k -> uint16 RGB TIFF" \
        "$texgen" normal "$h" -o "$tmp/n_$k.tif" --kernel "$k" --height-scale 4 \
        --compression none -q
done
run "texgen normal -> uint8 RGB TIFF (--dither)" \
    "$texgen" normal "$h" -o "$tmp/n8.tif" --type uint8 --dither --height-scale 4 \
    --compression none -q
run "texgen normal --mipmap --variance toksvig -> half EXR" \
    "$texgen" normal "$h" -o "$tmp/nm.exr" --mipmap --variance toksvig --height-scale 4 -q
if [ "$size" -le 2048 ]; then
    run "texgen ao (16 directions, radius 16)" \
        "$texgen" ao "$h" -o "$tmp/ao.tif" --height-scale 16 --compression none -q
fi
