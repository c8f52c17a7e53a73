#!/usr/bin/env bash
# ctest minimal_build (docs/library.md, "Build options"): configures and builds
# the wavamr executable with WAVAMR_WITH_VTK=OFF, WAVAMR_WITH_OPENVDB=OFF and
# WAVAMR_USE_CGAL=OFF (no tests, no Python, no MPI), then checks that
#  1. neither the executable nor any library it loads is VTK, OpenVDB or CGAL
#     (ldd), and `--version` lists no optional part;
#  2. what needs none of them works and gives the same bytes as the full
#     build (FULL_BUILD's wavamr): encode, convert to Chombo .hdf5, .vtkhdf
#     and a WABBIT file's .htg from its blocks, render;
#  3. each format that needs a left-out library is refused before any work
#     with exit status 2, a message naming the option, and no output file:
#     .vtu, .vtk, .vdb, the field's .htg, --cells delaunay; `check` (our own
#     mesh readers) gives the full build's report.
# Usage: minimal_test.sh FULL_BUILD_DIR SOURCE_DIR WORK_DIR
set -euo pipefail
full=$1 src=$2 work=$3
rm -rf "$work"
mkdir -p "$work"
jobs="${WAVAMR_JOBS:-$(nproc)}"
# The main build's compiler cache (scripts/build keeps it in BUILD/ccache):
# only what the options change (pipeline, converter, tetra) is compiled again.
launcher=()
if command -v ccache >/dev/null; then
  [ -z "${CCACHE_DIR:-}" ] && [ -d "$full/ccache" ] && export CCACHE_DIR="$full/ccache"
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
SECONDS=0
cmake -S "$src" -B "$work/build" -DCMAKE_BUILD_TYPE=Release -DWAVAMR_WITH_VTK=OFF -DWAVAMR_WITH_OPENVDB=OFF -DWAVAMR_USE_CGAL=OFF \
  -DWAVAMR_BUILD_TESTS=OFF -DWAVAMR_WITH_PYTHON=OFF -DWAVAMR_WITH_MPI=OFF "${launcher[@]}" >"$work/configure.log" 2>&1 ||
  { cat "$work/configure.log"; exit 1; }
cmake --build "$work/build" -j "$jobs" --target wavamr >"$work/build.log" 2>&1 || { tail -40 "$work/build.log"; exit 1; }
echo "minimal build: ${SECONDS} s (configure and build of wavamr, ${jobs} jobs${launcher:+, ccache in ${CCACHE_DIR:-its default folder}})"
min="$work/build/converter/wavamr"
ref="$full/converter/wavamr"
cd "$work"

echo "== 1. no VTK, OpenVDB or CGAL loaded"
loaded=$(ldd "$min")
if echo "$loaded" | grep -Eiq 'vtk|openvdb|cgal|mpfr'; then
  echo "FAIL: the minimal wavamr loads VTK, OpenVDB or CGAL"; echo "$loaded"; exit 1
fi
echo "$loaded" | grep -c '=>' | sed 's/^/libraries loaded: /'
"$min" --version | tee version.txt
grep -qx 'wavamr 0.1.0 (built with: none)' version.txt
"$ref" --version | grep -q 'built with: vtk openvdb' || { echo "FAIL: the full build's --version"; "$ref" --version; exit 1; }

echo "== 2. the same bytes as the full build"
"$ref" sample hydrogen --n 33 -o h.npy >/dev/null
"$ref" sample wabbit-shell --level 3 -o shell.h5 >/dev/null
for b in min ref; do
  exe=$min; [ $b = ref ] && exe=$ref
  "$exe" encode h.npy -o $b.wlt.h5 --eps 1e-3 >/dev/null
  "$exe" convert h.npy -o $b.hdf5 --eps 1e-2 >/dev/null
  "$exe" convert h.npy -o $b.vtkhdf --eps 1e-2 --cells conforming >/dev/null
  "$exe" convert shell.h5 -o $b.htg >/dev/null
  "$exe" render $b.wlt.h5 -o $b.png --size 64x48 >/dev/null
  "$exe" render $b.wlt.h5 -o $b.amr.png --method amr --size 64x48 >/dev/null
done
for f in wlt.h5 hdf5 vtkhdf htg png amr.png; do
  cmp min.$f ref.$f
  echo "  .$f: same $(stat -c %s min.$f) bytes"
done

echo "== 3. what needs a left-out library is refused (exit 2, no output)"
refuse() {  # refuse OPTION OUTPUT ARGS...: the command must exit 2, name OPTION, leave OUTPUT absent
  local opt=$1 out=$2; shift 2
  local rc=0
  "$min" "$@" >out.txt 2>err.txt || rc=$?
  if [ $rc -ne 2 ] || ! grep -q -- "$opt" err.txt || [ -e "$out" ]; then
    echo "FAIL: wavamr $* gave exit $rc (want 2), stderr:"; cat err.txt; [ -e "$out" ] && echo "and left $out"; exit 1
  fi
  echo "  wavamr $*: $(head -1 err.txt)"
}
refuse WAVAMR_WITH_VTK x.vtu convert h.npy -o x.vtu
refuse WAVAMR_WITH_VTK x.vtk convert h.npy -o x.vtk
refuse WAVAMR_WITH_OPENVDB x.vdb convert h.npy -o x.vdb
refuse WAVAMR_WITH_OPENVDB y.vdb convert shell.h5 -o y.vdb
refuse WAVAMR_WITH_VTK x.htg convert h.npy -o x.htg
refuse WAVAMR_USE_CGAL x.vtkhdf convert h.npy -o x.vtkhdf --cells delaunay
# check reads meshes with our own readers (wavamr::io): the same report as the full build's.
"$ref" convert h.npy -o mesh.vtu --eps 1e-2 --cells conforming >/dev/null
"$min" check mesh.vtu --json >min.check
"$ref" check mesh.vtu --json >ref.check
/usr/bin/python3 - min.check ref.check <<'PY'
import json, sys
a, b = (json.loads(open(p).read().strip().splitlines()[-1]) for p in sys.argv[1:])
for k in list(a):
    if "seconds" in k or "rss" in k:
        a.pop(k); b.pop(k, None)
assert a == b, (a, b)
assert a["unmatched_interior_faces"] == 0 and a["cells"] > 0, a
print("  wavamr check mesh.vtu: the full build's report (%d cells, conforming)" % a["cells"])
PY
echo "minimal build test passed"
