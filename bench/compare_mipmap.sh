#!/usr/bin/env bash
# texgen mipmap against maketx and libvips on the same inputs, in the same run
# (issue 16's table). Usage: bench/compare_mipmap.sh [WORKDIR] [SIZES...]
# Default sizes: 256 4096 8192 (256^2 measures start-up). A size of 16384 runs texgen
# (PNG -> TIFF and PNG -> EXR) and vips only, for the peak-RSS figure (maketx takes
# minutes there); make in16384.png beforehand (e.g. `vips resize in4096.png
# in16384.png 4`: oiiotool would hold it as float, 4 GiB).
# Needs: build/tools/texgen, maketx and oiiotool (openimageio-tools), vips
# (libvips-tools), GNU time: `bash scripts/install-deps.sh --bench`.
# Prints one line per run: tool, case, seconds (wall), CPU seconds (user + system:
# less sensitive to other load than wall time), peak RSS MiB, output KiB; then
# the peers' time over texgen's per case (above 1: texgen is faster) and the load.
# Other processes on the machine change every figure: report `uptime` with them.
# TEXGEN_BASE=path/to/an/older/texgen adds it as tool "base" (before/after, same run).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
texgen=${TEXGEN:-$root/build/tools/texgen}
base=${TEXGEN_BASE:-}
work=${1:-/tmp/texkit-bench}
shift || true
sizes=${*:-256 4096 8192}
mkdir -p "$work"
cd "$work"
: >results.txt

measure() {  # tool, case, output file, command...
    local tool=$1 case=$2 out=$3
    shift 3
    rm -f "$out"
    /usr/bin/time -f "%e %M %U %S" -o time.txt "$@" >/dev/null 2>err.txt || {
        echo "$tool $case FAILED: $(tail -1 err.txt)"
        return
    }
    read -r secs kib usr sys <time.txt
    local size=$(( $(stat -c %s "$out") / 1024 ))
    local cpu=$(awk "BEGIN{print $usr + $sys}")
    printf '%-7s %-30s %7.2f s %7.2f s CPU %6d MiB %8d KiB\n' "$tool" "$case" "$secs" "$cpu" \
        $((kib / 1024)) "$size"
    echo "$tool|$case|$secs" >>results.txt
}

echo "load before: $(uptime)"
for n in $sizes; do
    # RGBA noise upscaled (smooth detail) plus a checker: not a flat colour.
    [ -f "in$n.png" ] || oiiotool --pattern noise:type=uniform:min=0:max=1 $((n / 4))x$((n / 4)) 4 \
        --resize ${n}x$n --pattern checker:width=64:height=64 ${n}x$n 4 --add --mulc 0.5 \
        -d uint8 -o "in$n.png"
    [ -f "in$n.exr" ] || [ "$n" -ge 16384 ] || oiiotool "in$n.png" --colorconvert sRGB linear -d half -o "in$n.exr"
    big=$([ "$n" -ge 16384 ] && echo 1 || echo 0)
    # 8-bit PNG -> tiled TIFF, box, zip/deflate, 64x64 tiles.
    measure texgen "png->tif box $n" t.tif "$texgen" mipmap "in$n.png" -o t.tif -q --compression zip
    [ -z "$base" ] || measure base "png->tif box $n" t.tif "$base" mipmap "in$n.png" -o t.tif -q --compression zip
    [ "$big" = 1 ] && measure texgen "png->exr box $n" t.exr "$texgen" mipmap "in$n.png" -o t.exr -q
    [ "$big" = 1 ] || measure maketx "png->tif box $n" m.tif maketx --filter box "in$n.png" -o m.tif --compression zip
    measure vips "png->tif box $n" v.tif vips tiffsave "in$n.png" v.tif --tile --pyramid \
        --compression deflate --tile-width 64 --tile-height 64
    # half EXR -> tiled EXR, box and lanczos3, zip.
    [ "$big" = 1 ] && continue  # (no 16384^2 EXR input: oiiotool would need 2 GiB)
    measure texgen "exr->exr box $n" t.exr "$texgen" mipmap "in$n.exr" -o t.exr -q
    [ -z "$base" ] || measure base "exr->exr box $n" t.exr "$base" mipmap "in$n.exr" -o t.exr -q
    measure maketx "exr->exr box $n" m.exr maketx --filter box "in$n.exr" -o m.exr
    measure texgen "exr->exr lanczos3 $n" t.exr "$texgen" mipmap "in$n.exr" -o t.exr -q --filter lanczos3
    [ -z "$base" ] || measure base "exr->exr lanczos3 $n" t.exr "$base" mipmap "in$n.exr" -o t.exr -q --filter lanczos3
    measure maketx "exr->exr lanczos3 $n" m.exr maketx --filter lanczos3 "in$n.exr" -o m.exr
    [ "$n" -le 512 ] && measure texgen "--version" time.txt "$texgen" --version
done
echo "peer time / texgen time:"
awk -F'|' '$1=="texgen"{t[$2]=$3} $1!="texgen"{p[$1"|"$2]=$3}
    END{for(k in p){split(k,a,"|"); if(a[2] in t && t[a[2]]>0)
        printf "  %-7s %-30s %5.2fx\n", a[1], a[2], p[k]/t[a[2]]}}' results.txt | sort -k2
echo "load after: $(uptime)"
rm -f t.tif m.tif v.tif t.exr m.exr time.txt err.txt
