#!/usr/bin/env bash
# Benchmark of the wavelet core on the 256^3 samples: forward + threshold +
# write, and read + inverse (bench/wavelet/bench_wavelet.cpp, best of 3).
# Records bench/results/wavelet.json with the machine and the command.
# Usage: bench/run_wavelet.sh [N]   (default 256)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
n="${1:-256}"
build="$root/build-bench"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DWAVAMR_BUILD_BENCHMARKS=ON -DWAVAMR_BUILD_TESTS=OFF >/dev/null
cmake --build "$build" -j "$(nproc)" --target wavamr bench_wavelet >/dev/null
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
out="$root/bench/results/wavelet.json"
{
  echo "{"
  echo "\"machine\": {\"cpu\": \"$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')\", \"cores\": $(nproc), \"load_before\": \"$(cut -d' ' -f1-3 /proc/loadavg)\"},"
  echo "\"command\": \"bench/run_wavelet.sh $n\","
  echo "\"date\": \"$(date -u +%Y-%m-%dT%H:%M:%SZ)\","
  first=1
  for s in convection hydrogen; do
    "$build/converter/wavamr" sample "$s" --n "$n" -o "$tmp/$s.npy" >/dev/null
    [ $first -eq 1 ] || echo ","
    first=0
    echo "\"$s\": "
    "$build/bench/bench_wavelet" "$tmp/$s.npy" --eps 1e-2 --repeat 3 --out "$tmp/$s.wlt.h5"
  done
  echo "}"
} > "$out.tmp"
mv "$out.tmp" "$out"
/usr/bin/python3 - "$out" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
for s in ("convection", "hydrogen"):
    r = d[s]
    print("%-10s sigma %.4f  forward %.3f s (cpu %.3f)  encode %.3f s  decode %.3f s  peak %.0f MB" % (
        s, r["sigma"], r["stages"]["forward"]["wall"], r["stages"]["forward"]["cpu"], r["encode_seconds"], r["decode_seconds"], r["peak_rss_bytes"] / 1e6))
PY
