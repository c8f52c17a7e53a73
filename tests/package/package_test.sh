#!/usr/bin/env bash
# ctest package_install (docs/library.md): installs the build into a prefix,
# moves the prefix (the package must be relocatable), then
#  1. builds and runs the README's C++ quick start against it, exactly as
#     written, and checks that its output is byte-identical to the installed
#     command line's `wavamr convert` of the same input;
#  2. builds a consumer of the wavelet core alone (COMPONENTS wavelet) and
#     checks that it loads neither VTK, OpenVDB, HDF5, CGAL nor libpng, and that its
#     encode/decode meets the error bound; and one of wavamr::io alone (a
#     *.wlt.h5 round trip) that loads HDF5 but neither VTK nor OpenVDB;
#  3. checks that the installed binary finds the installed report scripts
#     (`wavamr report --where`), not the source tree's.
# Usage: package_test.sh BUILD_DIR SOURCE_DIR WORK_DIR
set -euo pipefail
build=$1 src=$2 work=$3
rm -rf "$work"
mkdir -p "$work"
cmake --install "$build" --prefix "$work/staged" >"$work/install.log"
mv "$work/staged" "$work/prefix"
export PREFIX="$work/prefix"
test -f "$PREFIX/lib/cmake/wavamr/wavamrConfig.cmake"
test -f "$PREFIX/include/wavamr/pipeline/convert.h"
test -x "$PREFIX/bin/wavamr"

echo "== 1. the README's C++ quick start"
/usr/bin/python3 "$src/tests/package/extract_quickstart.py" "$src/README.md" cpp "$work/quickstart"
cd "$work/quickstart"
bash -euo pipefail run.sh >run.log 2>&1 || { cat run.log; exit 1; }
cat run.log | tail -3
"$PREFIX/bin/wavamr" convert h.npy -o cli.vtu --eps 1e-2 --cells conforming >/dev/null
cmp h.vtu cli.vtu
echo "quick start output = wavamr convert output ($(stat -c %s h.vtu) bytes)"

echo "== 2. consumers of the wavelet core alone and of wavamr::io alone"
cmake -S "$src/tests/package/core" -B "$work/core" -DCMAKE_PREFIX_PATH="$PREFIX" >"$work/core.log" 2>&1 || { cat "$work/core.log"; exit 1; }
cmake --build "$work/core" >>"$work/core.log" 2>&1 || { cat "$work/core.log"; exit 1; }
# Every library the program loads, its wavamr libraries' own included (ldd).
loaded=$(ldd "$work/core/core_consumer")
echo "$loaded" | grep -E 'wavamr|tbb'
echo "$loaded" | grep -q "$PREFIX/lib.*/libwavamr_wavelet" || { echo "FAIL: not the installed libwavamr_wavelet"; echo "$loaded"; exit 1; }
if echo "$loaded" | grep -Eiq 'vtk|openvdb|hdf5|cgal|gmp|png|zstd'; then
  echo "FAIL: the core consumer loads an I/O library"; echo "$loaded"; exit 1
fi
"$work/core/core_consumer"
loaded=$(ldd "$work/core/io_consumer")
echo "$loaded" | grep -Eiq 'hdf5' || { echo "FAIL: the io consumer does not load HDF5?"; echo "$loaded"; exit 1; }
if echo "$loaded" | grep -Eiq 'vtk|openvdb|cgal'; then
  echo "FAIL: the io consumer (wavamr::io alone) loads VTK, OpenVDB or CGAL"; echo "$loaded"; exit 1
fi
"$work/core/io_consumer" "$work/core/round_trip.wlt.h5"

echo "== 3. the installed binary finds the installed scripts"
where=$(env -u WAVAMR_SCRIPTS_DIR "$PREFIX/bin/wavamr" report --where)
echo "$where"
echo "$where" | grep -qx "scripts: $PREFIX/share/wavamr/scripts"
test -f "$PREFIX/share/wavamr/scripts/report/report.py"
echo "package test passed"
