#!/usr/bin/env bash
# deploy/run-study.sh — sets up, builds and runs the paper's study (Sadegh & Horowitz 1990, section 4):
# the three cases with ECAL and DCAL as a distributed system (planner, controller, plant, monitor as
# separate processes on loopback, Cyclone DDS), next to the in-process reference (`dcalnet reproduce`),
# then the robustness study (`dcalnet study deploy/studies/default.yaml`): how loop delay and packet
# loss change the paper's claims.
#   ./deploy/run-study.sh [OUT]        (default OUT = runs/study-<timestamp>)
set -euo pipefail
top="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$top"
out="${1:-runs/study-$(date +%Y%m%d-%H%M%S)}"

"$top/deploy/setup.sh"
bdir="${DCALNET_BUILD_DIR:-build}"
cmake -S . -B "$bdir" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$bdir" -j "${DCALNET_JOBS:-$(nproc)}"
bin="$bdir/bin"

mkdir -p "$out"
echo "== in-process reference: dcalnet reproduce --out $out/in-process"
"$bin/dcalnet" reproduce --out "$out/in-process"

if "$bin/dcalnet" launch --help >/dev/null 2>&1; then
  for exp in deploy/experiments/case{1,2,3}-{ecal,dcal}.yaml; do
    name="$(basename "$exp" .yaml)"
    echo "== distributed: dcalnet launch $exp --out $out/$name"
    "$bin/dcalnet" launch "$exp" --out "$out/$name"
    # Lockstep without impairment must reproduce the in-process run exactly.
    if cmp -s "$out/$name/timeseries.csv" "$out/in-process/$name/timeseries.csv"; then
      echo "$name: distributed timeseries.csv identical to in-process" | tee -a "$out/study.txt"
    else
      echo "$name: distributed timeseries.csv DIFFERS from in-process" | tee -a "$out/study.txt"
    fi
  done
fi
# The robustness study: every case and law over delay x loss in process (each point byte-identical to
# a distributed lockstep run; its validate: points are re-run over DDS), margins, figures, report.md.
echo "== robustness study: dcalnet study deploy/studies/default.yaml --out $out/robustness"
"$bin/dcalnet" study deploy/studies/default.yaml --out "$out/robustness" -j "${DCALNET_JOBS:-$(nproc)}"
echo "study written to $out (reports: $out/in-process/report.md, $out/robustness/report.md)"
