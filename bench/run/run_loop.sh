#!/usr/bin/env bash
# bench/run/run_loop.sh — the distributed loop's own latency, in one run (issue figures of #8.6):
#   1. round trips: ddsperf ping/pong and the adapter's ping-pong on both vendors
#      (bench/dds/run_pingpong.sh, the same run);
#   2. lockstep speed: case ii (20 s, 20 000 steps) on Cyclone, steps per second next to
#      1/RTT(ddsperf) — its round trip, twice what ddsperf prints (see run_pingpong.sh) — with the
#      states answered in the readers' callbacks (the default) and with the thread hand-off
#      (--loop-path thread); and next to 1/RTT of a back-to-back raw Cyclone ping-pong (the next
#      ping as soon as the echo is in, as lockstep steps: no idle gap for the cores to sleep in);
#   3. realtime: case ii at 1 kHz for $RT_SECONDS s (default 60) on each vendor — deadline misses,
#      late commands, hold steps, loop p50 next to the adapter's RTT — while bench_wakeup measures
#      the machine's own 1 kHz wake-up jitter, without and with the realtime knobs;
#   4. a late-joining controller's table on the four vendor pairs (bench_table_join).
# Prints everything; asserts nothing (the figures measure this machine).
#
#   bench/run/run_loop.sh [BUILD_DIR]      (default BUILD_DIR: build; run it under your loopback guard, docs/DDS.md)
#   RT_SECONDS=20 bench/run/run_loop.sh
set -euo pipefail
top="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
bdir="${1:-$top/build}"
[[ "$bdir" = /* ]] || bdir="$top/$bdir"
RT_SECONDS="${RT_SECONDS:-60}"
for p in dcalnet bench_wakeup bench_table_join bench_pingpong raw_cyclone_pingpong; do
  [ -x "$bdir/bin/$p" ] || { echo "run_loop: $bdir/bin/$p not built (cmake --build $bdir)" >&2; exit 2; }
done
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
json() { python3 -c "import json,sys; j=json.load(open(sys.argv[1])); print(eval(sys.argv[2]))" "$@"; }

echo "== 1. round trips (bench/dds/run_pingpong.sh)"
"$top/bench/dds/run_pingpong.sh" "$bdir" | tee "$tmp/pingpong.txt"
row() { awk -F'|' -v k="$1" 'index($2, k) { gsub(/ /, "", $5); print $5; exit }' "$tmp/pingpong.txt"; }
dp_median="$(row 'ddsperf')"
cy_median="$(row 'cyclone->cyclone')"
fa_median="$(row 'fastdds->fastdds')"
echo "RTT medians [us]: ddsperf (round trip) $dp_median, adapter cyclone $cy_median, adapter fastdds $fa_median"

echo
echo "== 2. lockstep speed, case ii 20 s on Cyclone"
cat > "$tmp/lockstep-thread.yaml" <<YAML
name: lockstep-thread
scenario: $top/deploy/scenarios/case2.yaml
law: dcal
mode: lockstep
processes:
  controller: {extra_args: [--loop-path, thread]}
  plant: {extra_args: [--loop-path, thread]}
YAML
echo "-- back-to-back round trips: raw_cyclone_pingpong -n 20000 --rate 1000000"
"$bdir/bin/raw_cyclone_pingpong" -n 20000 --rate 1000000 | tee "$tmp/b2b.txt" || true
b2b_median="$(awk '/^RESULT /{ for (i = 2; i <= NF; i++) { split($i, kv, "="); if (kv[1] == "median_us") print kv[2] } }' "$tmp/b2b.txt")"
lockstep() {  # name experiment
  "$bdir/bin/dcalnet" launch "$2" --mode lockstep --dds cyclone --out "$tmp/$1" --no-figures --no-progress \
    > "$tmp/$1.log" 2>&1 || { echo "run_loop: lockstep $1 failed:"; tail -5 "$tmp/$1.log"; return 0; }
  local rate
  rate="$(json "$tmp/$1/launcher.json" "round(20000 / j['run_s'])")"
  echo "RESULT lockstep path=$1 steps_per_s=$rate ddsperf_bound_per_s=$(python3 -c "print(round(1e6 / $dp_median))") \
ratio=$(python3 -c "print(round($rate / (1e6 / $dp_median), 3))") \
b2b_bound_per_s=$(python3 -c "print(round(1e6 / ${b2b_median:-nan}))" 2>/dev/null || echo nan) \
b2b_ratio=$(python3 -c "print(round($rate / (1e6 / ${b2b_median:-nan}), 3))" 2>/dev/null || echo nan)"
}
lockstep callback "$top/deploy/experiments/case2-dcal.yaml"
lockstep thread "$tmp/lockstep-thread.yaml"

echo
echo "== 3. realtime case ii at 1 kHz, $RT_SECONDS s per vendor, with the machine's wake-up jitter"
realtime() {  # vendor adapter_rtt_median
  "$bdir/bin/bench_wakeup" --seconds "$RT_SECONDS" > "$tmp/wake-$1-plain.txt" &
  local w1=$!
  "$bdir/bin/bench_wakeup" --seconds "$RT_SECONDS" --fifo 80 --lock > "$tmp/wake-$1-knobs.txt" &
  local w2=$!
  "$bdir/bin/dcalnet" launch "$top/deploy/experiments/realtime-case2-dcal.yaml" --dds "$1" --duration "$RT_SECONDS" \
    --out "$tmp/rt-$1" --no-figures --no-progress > "$tmp/rt-$1.log" 2>&1 || echo "run_loop: realtime $1 exited $?"
  wait "$w1" "$w2" || true
  cat "$tmp/wake-$1-plain.txt" "$tmp/wake-$1-knobs.txt"
  [ -f "$tmp/rt-$1/network.json" ] || { tail -5 "$tmp/rt-$1.log"; return 0; }
  json "$tmp/rt-$1/network.json" "'RESULT realtime vendor=$1 deadline_misses_controller=%d deadline_misses_dds=%d late_commands=%d lost_commands=%d hold_steps=%d safe_hold_steps=%d loop_p50_us=%.1f loop_p99_us=%.1f loop_max_us=%.1f p50_over_adapter_rtt=%.2f' % (j['deadline_misses']['controller'], j['deadline_misses']['dds'], j['commands']['late'], j['commands']['lost'], j['hold_periods'], j['safe_hold']['periods'], j['loop_latency_us']['p50'], j['loop_latency_us']['p99'], j['loop_latency_us']['max'], j['loop_latency_us']['p50'] / $2)"
  json "$tmp/rt-$1/network.json" "'          plant overruns (woke a whole period late) = %s' % j['plant'].get('overruns')"
}
realtime cyclone "$cy_median"
realtime fastdds "$fa_median"

echo
echo "== 4. a late-joining controller's table (60 000 rows; window = what Ready waits for)"
"$bdir/bin/bench_table_join" --rows 60000
