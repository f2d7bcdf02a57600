#!/usr/bin/env bash
# deploy/run-study.sh — sets up, builds and runs the paper's study (Sadegh & Horowitz 1990, section 4):
# the three cases with ECAL and DCAL as a distributed system (planner, controller, plant, monitor as
# separate processes on loopback, Cyclone DDS), next to the in-process reference (`dcalnet reproduce`),
# then the robustness study (`dcalnet study deploy/studies/default.yaml`): how loop delay and packet
# loss change the paper's claims, with its validate: points re-run over DDS (Cyclone and Fast DDS on
# loopback).
#   ./deploy/run-study.sh [OUT]        (default OUT = runs/study-<timestamp>)
#   DCALNET_STUDY_NO_VALIDATE=1 ./deploy/run-study.sh    the robustness study without its DDS re-runs
# Exit code: 0 when every step completed (a run that diverges or degrades is a result, not a failure);
# 1 when a step failed (a launch error, a distributed run that differs from the in-process one, a
# failed validation run), with the failures listed at the end and in OUT/study.txt.
set -euo pipefail
top="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$top"
out="${1:-runs/study-$(date +%Y%m%d-%H%M%S)}"
t0=$(date +%s)

"$top/deploy/setup.sh"
bdir="${DCALNET_BUILD_DIR:-build}"
cmake -S . -B "$bdir" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$bdir" -j "${DCALNET_JOBS:-$(nproc)}"
bin="$bdir/bin"

mkdir -p "$out"
: > "$out/study.txt"
failures=()
note() { echo "$*" | tee -a "$out/study.txt"; }
failed() {
  failures+=("$*")
  note "FAILED: $*"
}
# Runs a step; its exit code decides: 0 completed, 3 diverged and 4 degraded are results of a run.
step() {
  local what="$1"
  shift
  local rc=0
  "$@" || rc=$?
  case "$rc" in
    0 | 3 | 4) return 0 ;;
    *) failed "$what (exit $rc)"; return 1 ;;
  esac
}

echo "== in-process reference: dcalnet reproduce --out $out/in-process"
step "dcalnet reproduce" "$bin/dcalnet" reproduce --out "$out/in-process" || true

if "$bin/dcalnet" launch --help >/dev/null 2>&1; then
  for exp in deploy/experiments/case{1,2,3}-{ecal,dcal}.yaml; do
    name="$(basename "$exp" .yaml)"
    echo "== distributed: dcalnet launch $exp --out $out/$name"
    step "dcalnet launch $exp" "$bin/dcalnet" launch "$exp" --out "$out/$name" --no-progress || continue
    # Lockstep without impairment must reproduce the in-process run exactly.
    if cmp -s "$out/$name/timeseries.csv" "$out/in-process/$name/timeseries.csv"; then
      note "$name: distributed timeseries.csv identical to in-process"
    else
      failed "$name: distributed timeseries.csv DIFFERS from in-process ($out/$name vs $out/in-process/$name)"
    fi
  done
else
  note "dcalnet launch not built (DDS off): no distributed runs"
fi

# The robustness study: every case and law over delay x loss in process (each point byte-identical to
# a distributed lockstep run; its validate: points are re-run over DDS), margins, figures, report.md.
study_args=(study deploy/studies/default.yaml --out "$out/robustness" -j "${DCALNET_JOBS:-$(nproc)}")
if [ "${DCALNET_STUDY_NO_VALIDATE:-0}" = 1 ]; then study_args+=(--no-validate); fi
echo "== robustness study: dcalnet ${study_args[*]}"
# The study exits 1 when a validation run failed (study.json validation.points[].runs[].failure).
step "dcalnet ${study_args[*]}" "$bin/dcalnet" "${study_args[@]}" || true

t1=$(date +%s)
echo
note "study written to $out ($(( (t1 - t0) / 60 )) min $(( (t1 - t0) % 60 )) s):"
note "  $out/in-process/report.md      the paper's claims judged on the in-process runs"
note "  $out/<case>-<law>/             the distributed runs (summary.json, network.json, timeseries.csv)"
note "  $out/robustness/report.md      margins under delay and loss, validation over DDS"
note "  $out/robustness/study.json     every point, margin and validation run"
if [ "${#failures[@]}" -gt 0 ]; then
  note "${#failures[@]} step(s) FAILED:"
  for f in "${failures[@]}"; do note "  - $f"; done
  exit 1
fi
note "every step completed"
