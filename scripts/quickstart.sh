#!/usr/bin/env bash
# Quick start, step 1: install dependencies, build, and turn the bundled sample into a
# tiled, mip-mapped OpenEXR texture with texgen mipmap.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
mkdir -p out
./build/tools/texgen mipmap samples/checker_gradient.png -o out/checker_gradient.exr
echo "Result: $(pwd)/out/checker_gradient.exr (inspect it with: iinfo -v out/checker_gradient.exr)"
