#!/bin/bash
# Not a test. Usage: bench/render/report_psnr_amr.sh BASELINE_WAVAMR NEW_WAVAMR [WORKDIR]
# The views, sizes, eps and transfer functions of docs/results.md "wavamr report on the 256^3 samples".
# PSNR of the 256^3 report's AMR renders (300x300) with main's binary and this branch's.
set -e
B=${1:?usage: report_psnr_amr.sh BASELINE_WAVAMR NEW_WAVAMR [WORKDIR]}; N=${2:?}; W=${3:-/tmp/wavamr_report_psnr}; mkdir -p "$W"; ROOT=$(cd "$(dirname "$0")/../.." && pwd)
cd "$W"
TFC=$ROOT/samples/data/convection_tf.json
V="--size 300x300 --azimuth 30 --elevation 20 --threads 2"
[ -f conv256.npy ] || $B sample convection --n 256 -o conv256.npy
[ -f hyd256.npy ] || $B sample hydrogen --n 256 -o hyd256.npy
$B render conv256.npy -o conv_truth.png --method uniform $V --tf $TFC
$B render hyd256.npy -o hyd_truth.png --method uniform $V
for eps in 1e-3 1e-2 5e-2; do
  $B encode conv256.npy -o c$eps.wlt.h5 --eps $eps --periodic xy >/dev/null
  $B render c$eps.wlt.h5 -o cb$eps.png --method amr $V --tf $TFC
  $N render c$eps.wlt.h5 -o cn$eps.png --method amr $V --tf $TFC
  echo "convection $eps base $($B compare conv_truth.png cb$eps.png --json | python3 -c 'import json,sys; print(json.load(sys.stdin)["psnr_db"])') new $($B compare conv_truth.png cn$eps.png --json | python3 -c 'import json,sys; print(json.load(sys.stdin)["psnr_db"])')"
done
for eps in 1e-5 1e-3 1e-2; do
  $B encode hyd256.npy -o h$eps.wlt.h5 --eps $eps >/dev/null
  $B render h$eps.wlt.h5 -o hb$eps.png --method amr $V
  $N render h$eps.wlt.h5 -o hn$eps.png --method amr $V
  echo "hydrogen $eps base $($B compare hyd_truth.png hb$eps.png --json | python3 -c 'import json,sys; print(json.load(sys.stdin)["psnr_db"])') new $($B compare hyd_truth.png hn$eps.png --json | python3 -c 'import json,sys; print(json.load(sys.stdin)["psnr_db"])')"
done
