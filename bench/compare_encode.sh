#!/usr/bin/env bash
# BC1/BC4/BC5 quality and speed: texkit's encoders against rgbcx (bc7enc -1/-4/-5 from
# ../shared/anchors/, see its README) and Debian's nvcompress, on the same input in the
# same run. Quality: every DDS is decoded by NVTT's nvdecompress (an independent
# decoder) and compared with the 8-bit input by oiiotool --diff (PSNR over R,G,B).
# Usage: bench/compare_encode.sh [IMAGE] [BUILD_DIR]   (level 0 only, both cores)
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
IN=${1:-/root/.rustup/toolchains/stable-x86_64-unknown-linux-gnu/share/doc/rust/html/embedded-book/assets/f3.jpg}
BUILD=${2:-$ROOT/build}
TEXGEN=$BUILD/tools/texgen
ANCHOR=$ROOT/../shared/anchors/bc7enc
[ -x "$ANCHOR" ] || ANCHOR=/work/shared/anchors/bc7enc
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
oiiotool "$IN" --ch R,G,B -d uint8 -o "$W/ref.png"
echo "input: $IN ($(oiiotool --info "$W/ref.png" | awk -F: '{print $2}' | xargs))"
echo "load: $(uptime | sed 's/.*load average: //')"

seconds() { local t0 t1; t0=$(date +%s.%N); "$@" >/dev/null 2>&1; t1=$(date +%s.%N); echo "$t1 - $t0" | bc; }
psnr() {  # DDS -> PSNR of its nvdecompress decoding against ref.png
    (cd "$W" && nvdecompress "$1" >/dev/null 2>&1)
    oiiotool "$W/ref.png" "${1%.dds}.tga" --ch R,G,B --diff 2>&1 | awk '/Peak SNR/ {print $NF; exit}'
}
row() { printf "%-28s %8s dB %8s s\n" "$1" "$2" "$3"; }

printf "%-28s %11s %10s\n" encoder PSNR wall
for e in fast normal max; do
    t=$(seconds "$TEXGEN" mipmap "$W/ref.png" -o "$W/tk_$e.dds" --format bc1 --colorspace data --max-levels 1 --effort $e -q)
    row "texkit bc1 --effort $e" "$(psnr "$W/tk_$e.dds")" "$t"
done
if [ -x "$ANCHOR" ]; then
    for L in 8 18; do
        t=$(cd "$W" && seconds "$ANCHOR" -1 -L$L -g -q ref.png "rgbcx_$L.dds")
        row "rgbcx bc7enc -1 -L$L" "$(psnr "$W/rgbcx_$L.dds")" "$t"
    done
else
    echo "rgbcx: $ANCHOR not found, row skipped"
fi
if command -v nvcompress >/dev/null; then
    t=$(seconds nvcompress -bc1 -nomips "$W/ref.png" "$W/nv.dds")
    row "nvcompress -bc1" "$(psnr "$W/nv.dds")" "$t"
fi

# BC4 on the photograph's luminance (a gloss/height-like grey map) and BC5 on a normal
# map baked from it (texgen normal, height scale 8): PSNR over R, and over R,G.
oiiotool "$W/ref.png" --chsum:weight=.2126,.7152,.0722 -d uint8 -o "$W/grey.png"
"$BUILD/tools/texgen" normal "$W/grey.png" -o "$W/normal.png" --height-scale 8 -q 2>/dev/null ||
    "$BUILD/tools/texgen" normal "$W/grey.png" -o "$W/normal.png" --height-scale 8
oiiotool "$W/grey.png" --ch 0,0,0 -o "$W/grey3.png"  # rgbcx reads RGB(A)
psnr_ch() {  # DDS, channels -> PSNR against the reference image
    (cd "$W" && nvdecompress "$1" >/dev/null 2>&1)
    oiiotool "$2" --ch "$3" "${1%.dds}.tga" --ch "$3" --diff 2>&1 | awk '/Peak SNR/ {print $NF; exit}'
}
for e in fast normal max; do
    t=$(seconds "$TEXGEN" mipmap "$W/grey.png" -o "$W/tk4_$e.dds" --format bc4 --colorspace data --max-levels 1 --effort $e -q)
    row "texkit bc4 --effort $e" "$(psnr_ch "$W/tk4_$e.dds" "$W/grey.png" 0)" "$t"
done
if [ -x "$ANCHOR" ]; then
    t=$(cd "$W" && seconds "$ANCHOR" -4 -g -q grey3.png "rgbcx4.dds")
    row "rgbcx bc7enc -4" "$(psnr_ch "$W/rgbcx4.dds" "$W/grey.png" 0)" "$t"
fi
for e in fast normal max; do
    t=$(seconds "$TEXGEN" mipmap "$W/normal.png" -o "$W/tk5_$e.dds" --format bc5 --normal-map --max-levels 1 --effort $e -q)
    row "texkit bc5 --effort $e" "$(psnr_ch "$W/tk5_$e.dds" "$W/normal.png" 0,1)" "$t"
done
if [ -x "$ANCHOR" ]; then
    t=$(cd "$W" && seconds "$ANCHOR" -5 -g -q normal.png "rgbcx5.dds")
    row "rgbcx bc7enc -5" "$(psnr_ch "$W/rgbcx5.dds" "$W/normal.png" 0,1)" "$t"
fi
