#!/usr/bin/env bash
# bench/run/run_memory.sh — memory that does not grow with the run (issue figures of #8.7): case ii
# in lockstep for $1 seconds of plant time (default 3600: one hour, 3.6 M steps) on Cyclone, and
# every service's peak RSS as the kernel accounted it (launcher.json, wait4). Prints; asserts nothing.
#
#   bench/run/run_memory.sh [SECONDS] [BUILD_DIR]   (run it under your loopback guard, docs/DDS.md)
set -euo pipefail
top="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
secs="${1:-3600}"
bdir="${2:-$top/build}"
[[ "$bdir" = /* ]] || bdir="$top/$bdir"
[ -x "$bdir/bin/dcalnet" ] || { echo "run_memory: $bdir/bin/dcalnet not built" >&2; exit 2; }
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
echo "== case ii, lockstep, $secs s of plant time on Cyclone"
"$bdir/bin/dcalnet" launch "$top/deploy/experiments/case2-dcal.yaml" --mode lockstep --dds cyclone \
  --duration "$secs" --out "$tmp/run" --no-figures --no-progress --timeout $((secs * 2 + 600)) > "$tmp/launch.log" 2>&1 \
  || { echo "run_memory: the run failed:"; tail -20 "$tmp/launch.log"; exit 1; }
python3 - "$tmp/run" <<'PY'
import json, sys, os
run = sys.argv[1]
j = json.load(open(os.path.join(run, "launcher.json")))
s = json.load(open(os.path.join(run, "summary.json")))
print(f"RESULT memory steps={s['steps']} run_s={j['run_s']:.1f} steps_per_s={s['steps'] / j['run_s']:.0f} complete={s['complete']}")
print("| service | peak RSS [MB] | CPU user [s] | CPU system [s] |")
print("| --- | --- | --- | --- |")
for p in j["processes"]:
    r = p["runs"][-1]
    print(f"| {p['name']} | {p['peak_rss_mb']:.1f} | {r['cpu_user_s']:.1f} | {r['cpu_system_s']:.1f} |")
print(f"RESULT memory max_peak_rss_mb={max(p['peak_rss_mb'] for p in j['processes']):.1f}")
PY
