# Sourced by scripts/fuzz and scripts/sanitize: the one configuration of the
# sanitizer build folders, so that the fuzz targets and the ASan+UBSan test
# suite share one folder (and its sanitized libraries) without a reconfigure.
#   wavamr_sanitizer_configure asan|tsan BUILD_DIR
# Choices, for CI time (docs/reliability.md "Sanitizers in CI"):
#   -O2 with line tables only (-gline-tables-only: file:line in every report,
#   a fraction of full -g's compile and link time and size); Ninja when
#   installed (per-file times in BUILD/.ninja_log); lld when installed (links
#   of VTK- and OpenVDB-heavy executables); ccache when installed.
wavamr_sanitizer_configure() {
  local mode="$1" build="$2" root
  root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
  local args=(-S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo
    "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -gline-tables-only -DNDEBUG"
    "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O2 -gline-tables-only -DNDEBUG"
    -DWAVAMR_BUILD_TESTS=ON -DWAVAMR_WITH_MPI=OFF -DWAVAMR_WITH_PYTHON=OFF
    -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14)
  case "$mode" in
    asan) args+=(-DWAVAMR_FUZZ=ON) ;;
    tsan) args+=(-DWAVAMR_TSAN=ON) ;;
  esac
  if [ ! -f "$build/CMakeCache.txt" ] && command -v ninja >/dev/null; then args+=(-G Ninja); fi
  command -v ccache >/dev/null && args+=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
  if command -v ld.lld >/dev/null; then
    args+=(-DCMAKE_EXE_LINKER_FLAGS=-fuse-ld=lld -DCMAKE_SHARED_LINKER_FLAGS=-fuse-ld=lld -DCMAKE_MODULE_LINKER_FLAGS=-fuse-ld=lld)
  fi
  [ -n "${WAVAMR_SHARED_DATA:-}" ] && args+=(-DWAVAMR_SHARED_DATA="$WAVAMR_SHARED_DATA")
  cmake "${args[@]}" >"$build.cmake.log" 2>&1 || { tail -30 "$build.cmake.log"; return 1; }
}
