#!/bin/sh
# BC7 and BC6H against the peers, side by side in one run (docs/performance.md):
#   BC7:  bc7enc -C (../shared/anchors/bc7enc; modes 1/5/6/7) vs texkit fast|normal|max,
#         RGB PSNR of both decoded by texkit's decoder (bit-exact with OIIO's, see
#         tests/unit/test_bc7.cpp); peer time is bc7enc's wall and user time, texkit's
#         the CPU time of its 2 encoding threads.
#   BC6H: astcenc -ch 4x4 -medium (Debian; same 8 bits per texel) vs texkit
#         fast|normal|max, tone-mapped PSNR (x / (1 + x) per channel).
# Usage: [ANCHORS=DIR] bench/compare_bc7.sh BUILD_DIR [LDR_PNG ...] [-- HDR_EXR ...]
set -eu
build=$1; shift
bench=$build/bench/bench_bc7
# The anchors live in ../shared/anchors beside the repository (a worktree may sit
# deeper: ANCHORS overrides).
anchors=${ANCHORS:-$(cd "$(dirname "$0")/../.." && pwd)/shared/anchors}
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
echo "load: $(uptime)"
hdr=0
for img in "$@"; do
    if [ "$img" = "--" ]; then hdr=1; continue; fi
    if [ $hdr = 0 ]; then
        if [ -x "$anchors/bc7enc" ]; then
            /usr/bin/time -f "bc7enc -C: wall %e s, user %U s" \
                "$anchors/bc7enc" -C -g -q "$img" "$work/peer.dds" >/dev/null
            "$bench" --bc7 "$img" "$work/peer.dds"
        else
            echo "bc7enc not found in $anchors: peer row skipped"
            "$bench" --bc7 "$img"
        fi
    else
        if command -v astcenc >/dev/null; then
            /usr/bin/time -f "astcenc -ch 4x4 -medium: wall %e s, user %U s" \
                astcenc -ch "$img" "$work/peer.astc" 4x4 -medium -j 2 -silent
            astcenc -dh "$work/peer.astc" "$work/peer.exr" -silent
            "$bench" --tonemapped-psnr "$img" "$work/peer.exr"
        else
            echo "astcenc not found: peer row skipped"
        fi
        "$bench" --bc6h "$img"
        "$bench" --bc6h "$img" signed
    fi
done
