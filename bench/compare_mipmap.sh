#!/usr/bin/env bash
# texgen mipmap against maketx and libvips on the same inputs, in the same run.
# Usage: bench/compare_mipmap.sh [WORKDIR] [SIZES...]   (default sizes: 2048 4096 8192)
# Needs: build/tools/texgen, maketx (openimageio-tools), vips (libvips-tools), oiiotool,
# GNU time. Prints one line per run: tool, case, seconds (wall), peak RSS MiB.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
texgen=${TEXGEN:-$root/build/tools/texgen}
work=${1:-/tmp/texkit-bench}
shift || true
sizes=${*:-2048 4096 8192}
mkdir -p "$work"
cd "$work"

measure() {  # label, command...
    local label=$1
    shift
    /usr/bin/time -f "%e %M" -o time.txt "$@" >/dev/null 2>err.txt || {
        echo "$label FAILED: $(tail -1 err.txt)"
        return
    }
    read -r secs kib <time.txt
    printf '%-44s %7.2f s %6d MiB\n' "$label" "$secs" $((kib / 1024))
}

for n in $sizes; do
    [ -f "in$n.png" ] || oiiotool --pattern noise:type=uniform:min=0:max=1 $((n / 4))x$((n / 4)) 4 \
        --resize ${n}x$n --pattern checker:width=64:height=64 ${n}x$n 4 --add --mulc 0.5 \
        -d uint8 -o "in$n.png"
    [ -f "in$n.exr" ] || oiiotool "in$n.png" --colorconvert sRGB linear -d half -o "in$n.exr"
    # 8-bit PNG -> tiled TIFF, box, zip.
    measure "texgen  png->tif box   $n" "$texgen" mipmap "in$n.png" -o t.tif -q --compression zip
    measure "maketx  png->tif box   $n" maketx --filter box "in$n.png" -o m.tif --compression zip
    measure "vips    png->tif box   $n (sRGB)" vips tiffsave "in$n.png" v.tif --tile --pyramid \
        --compression deflate --tile-width 64 --tile-height 64
    # half EXR -> tiled EXR, box and lanczos3, zip.
    measure "texgen  exr->exr box   $n" "$texgen" mipmap "in$n.exr" -o t.exr -q
    measure "maketx  exr->exr box   $n" maketx --filter box "in$n.exr" -o m.exr
    measure "texgen  exr->exr lanczos3 $n" "$texgen" mipmap "in$n.exr" -o t.exr -q --filter lanczos3
    measure "maketx  exr->exr lanczos3 $n" maketx --filter lanczos3 "in$n.exr" -o m.exr
done
rm -f t.tif m.tif v.tif t.exr m.exr time.txt err.txt
