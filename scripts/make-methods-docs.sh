#!/usr/bin/env bash
# Regenerates the images, charts and tables docs/methods.md shows (docs/methods/) from
# the committed scenes, with `texbench chart`. Usage, from the repository root:
#   bash scripts/make-methods-docs.sh [BUILD_DIR]      (default: build)
# It builds texbench if needed, runs the plane and sphere charts at 256x256 into
# out/methods-*/ (the full report pages, not committed), and copies a small selection
# into docs/methods/ (~1 MB). Timings in the copied tables depend on the machine and
# its load; the errors do not (every method is deterministic).
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${1:-$ROOT/build}"
cd "$ROOT"

if [ ! -x "$BUILD/tools/texbench" ]; then
  cmake -S "$ROOT" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release
  ninja -C "$BUILD" texbench
fi
TEXBENCH="$BUILD/tools/texbench"

# The sphere scene's lat-long map (committed; recreated only when missing): a 32-texel
# checker over a vertical sky gradient, 1024x512 half-float OpenEXR.
ENV=samples/scenes/latlong_checker.exr
if [ ! -f "$ENV" ]; then
  oiiotool --pattern checker:width=32:height=32:color1=0.85,0.8,0.7:color2=0.15,0.2,0.3 \
    1024x512 3 --pattern fill:top=1.2,1.1,1.0:bottom=0.25,0.2,0.15 1024x512 3 --mul \
    -d half --compression zip -o "$ENV"
fi

"$TEXBENCH" chart samples/scenes/plane.json -o out/methods-plane --size 256x256 --repeats 3
"$TEXBENCH" chart samples/scenes/sphere.json -o out/methods-sphere --size 192x192 --repeats 3

DOCS=docs/methods
rm -rf "$DOCS"
mkdir -p "$DOCS/plane" "$DOCS/sphere"
for d in plane sphere; do
  cp "out/methods-$d/chart.svg" "out/methods-$d/chart.png" "out/methods-$d/results.csv" \
     "out/methods-$d/reference.png" "out/methods-$d/mip_level_continuous.png" \
     "out/methods-$d/mip_level_rounded.png" "$DOCS/$d/"
done
for m in point bilinear bicubic_catmull-rom supersample_4 mip-nearest trilinear aniso_8 \
         ripmap sat ewa_16 auto; do
  cp "out/methods-plane/img_$m.png" "out/methods-plane/err_$m.png" "$DOCS/plane/"
done
for m in bilinear trilinear aniso_8 ewa_16; do
  cp "out/methods-sphere/img_$m.png" "out/methods-sphere/err_$m.png" "$DOCS/sphere/"
done
du -sh "$DOCS"
echo "docs/methods regenerated; full pages: out/methods-plane/index.html, out/methods-sphere/index.html"
