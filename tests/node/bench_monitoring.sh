#!/usr/bin/env bash
# tests/node/bench_monitoring.sh BIN_DIR — the cost of watching and recording (prints; asserts
# nothing). Run it inside a network namespace of its own (it opens DDS sockets), e.g.
#   tests/node/bench_monitoring.sh build/bin   (run it under your loopback guard, docs/DDS.md)
# One realtime case-ii run alone, then one with `dcalnet record` + `dcalnet watch` + one headless
# Chromium page + one Foxglove client attached; prints each process's CPU share (utime+stime over
# the run's wall time, from /proc) and the loop latency percentiles of both runs (network.json).
set -euo pipefail
bin="$(cd "$1" && pwd)"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
exp="$here/../../deploy/experiments/realtime-case2-dcal.yaml"
d="$(mktemp -d)"
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$d"' EXIT
cpu() { awk '{print $14 + $15}' "/proc/$1/stat"; }  # clock ticks
hz=$(getconf CLK_TCK)

echo "== run 1: nothing attached"
"$bin/dcalnet" launch "$exp" --out "$d/alone" > "$d/alone.log" 2>&1
echo "== run 2: record + watch + 1 browser + 1 Foxglove client"
"$bin/dcalnet" record --experiment "$exp" --out "$d/run.mcap" > "$d/rec.log" 2>&1 & rec=$!
"$bin/dcalnet" watch --experiment "$exp" --http 127.0.0.1:0 --foxglove 127.0.0.1:0 --ports-file "$d/ports.json" > "$d/watch.log" 2>&1 & w=$!
for _ in $(seq 100); do [ -f "$d/ports.json" ] && break; sleep 0.1; done
node "$here/bench_clients.js" "$d/ports.json" "$d/clients.json" & cl=$!
sleep 3
r0=$(cpu $rec); w0=$(cpu $w); t0=$(date +%s.%N)
"$bin/dcalnet" launch "$exp" --out "$d/attached" > "$d/attached.log" 2>&1
t1=$(date +%s.%N); r1=$(cpu $rec); w1=$(cpu $w)
kill -INT $rec; wait $rec || true
kill $cl 2>/dev/null; wait $cl 2>/dev/null || true  # (writes clients.json)
kill -INT $w; wait $w || true
wall=$(echo "$t1 - $t0" | bc -l)
printf "run wall time %.1f s\n" "$wall"
printf "recorder CPU: %.2f %% of one core\n" "$(echo "100 * ($r1 - $r0) / $hz / $wall" | bc -l)"
printf "watcher CPU (1 browser page + 1 Foxglove client on every channel): %.2f %% of one core\n" "$(echo "100 * ($w1 - $w0) / $hz / $wall" | bc -l)"
[ -f "$d/clients.json" ] && echo "clients: $(cat "$d/clients.json")"
tail -n 14 "$d/rec.log" | head -n 13
for r in alone attached; do
  printf "%-9s loop latency [us]: %s\n" "$r" "$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['loop_latency_us'])" "$d/$r/network.json")"
done
