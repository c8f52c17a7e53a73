#!/usr/bin/env bash
# docs/tetra_isosurface.png: one isosurface of the hydrogen sample (64^3,
# eps 1e-3) contoured by VTK on the conforming mesh and on the six-tetra
# split, open edges inside the domain (cracks) in red
# (tests/interop/isosurface_check.py --png).
# Usage: bench/tetra_isosurface.sh BUILD/converter/wavamr
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
W="${1:-$root/build/converter/wavamr}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
"$W" sample hydrogen --n 64 -o "$tmp/h.npy" >/dev/null
"$W" encode "$tmp/h.npy" -o "$tmp/h.wlt.h5" --eps 1e-3 >/dev/null
"$W" convert "$tmp/h.wlt.h5" -o "$tmp/conforming.vtu" --cells conforming >/dev/null
"$W" convert "$tmp/h.wlt.h5" -o "$tmp/six-tetra.vtu" --cells tetra >/dev/null
xvfb-run -a /usr/bin/python3 "$root/tests/interop/isosurface_check.py" --png "$root/docs/tetra_isosurface.png" \
  "$tmp/conforming.vtu" crackfree "$tmp/six-tetra.vtu" cracked
