#!/usr/bin/env bash
# Installs everything texkit needs to build and test, from Debian 12 packages only.
# Idempotent: packages already present are left alone. Run as root (or with sudo).
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config git
  libopenimageio-dev openimageio-tools
  libopenexr-dev libimath-dev libopencolorio-dev
  # The codec stage: parallel deflate, raw TIFF tile writes, PNG and JPEG decode
  # without OpenImageIO (lib/src/io/).
  libdeflate-dev libtiff-dev libspng-dev libturbojpeg0-dev
  libglm-dev libcli11-dev libfmt-dev libtbb-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev libxxhash-dev libtomlplusplus-dev
  clang-format
  # Fuzz targets and the sanitizer build (libFuzzer, ASan, UBSan runtimes).
  clang libclang-rt-14-dev
  # The bad-input catalogue writes a CMYK JPEG through libjpeg (tests/badinput/).
  libjpeg-dev
  # texbench's report page is checked in a real browser (headless).
  chromium fonts-dejavu-core
  # Block-compressed containers: KTX2 Zstandard supercompression, ASTC through ARM's
  # encoder; the interop tests decode with astcenc and NVTT's nvdecompress.
  libzstd-dev libastcenc-dev astcenc libnvtt-bin
  # texbench chart draws its chart (SVG and PNG) with cairo.
  libcairo2-dev
  # The batch runner's integration test starts a one-node Slurm on localhost.
  slurmctld slurmd slurm-client munge
)
# Only for the cross-tool comparisons in bench/ (not needed to build or test):
# `scripts/install-deps.sh --bench` adds them.
BENCH_PACKAGES=(libvips-tools libnoise-dev python3-noise time openexr libtiff-tools)
if [ "${1:-}" = "--bench" ]; then PACKAGES+=("${BENCH_PACKAGES[@]}"); fi

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -q
  $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi
