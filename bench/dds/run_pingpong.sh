#!/usr/bin/env bash
# bench/dds/run_pingpong.sh — DDS round trips through the dcalnet adapter (bench_pingpong: the four
# Cyclone/Fast DDS pairs on the listener path, the two same-vendor pairs on the waitset path) next
# to each vendor's own reference in the same run — Cyclone's ddsperf ping/pong, a plain Cyclone
# ping-pong on the C API alone (raw_cyclone_pingpong, listener and waitset paths) and a plain Fast
# DDS one (raw_fastdds_pingpong) — on loopback only; prints a table with each run's median and p99
# RTT and their ratios to the references of its pinger's vendor.
# Targets (issue 8.6): Cyclone median <= 1.3x ddsperf and p99 <= 1.5x; Fast DDS median <= 1.3x raw.
#
# ddsperf prints HALF the round trip: its pinger records (t_echo - t_ping) / 2 (process_pong() in
# ddsperf.c, Cyclone 0.10), a one-way estimate. Compared with the adapter's full round trips it
# must be doubled, and is here: the "ddsperf" row below is 2 x what ddsperf prints. (Checked on
# this machine with strace: the sendmsg of a ping to the recvmsg of its echo alone took longer
# than the figure ddsperf printed.) raw_cyclone_pingpong is the like-for-like reference: the
# adapter's own idlc type, QoS and domain configuration, the same pinger/ponger structure.
#
#   bench/dds/run_pingpong.sh [BUILD_DIR]     (default BUILD_DIR: build; run it under your loopback guard, docs/DDS.md)
#   N=5000 RATE=1000 bench/dds/run_pingpong.sh build-fastdds
#
# ddsperf prints percentiles per 1 s window only; its figures here are count-weighted over the
# windows (median: weighted median of the window medians; p99: weighted mean of the window p99s).
# Same payload size (84 B serialized, = JointStateMsg with n = 2) and reliable keep-last-1 on both.
set -euo pipefail
top="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
bdir="${1:-$top/build}"
[[ "$bdir" = /* ]] || bdir="$top/$bdir"
bin="$bdir/bin/bench_pingpong"
N="${N:-5000}"
RATE="${RATE:-1000}"
SIZE=84

raw="$bdir/bin/raw_fastdds_pingpong"
rawc="$bdir/bin/raw_cyclone_pingpong"
[ -x "$bin" ] || { echo "run_pingpong: $bin not built (cmake --build $bdir --target bench_pingpong)" >&2; exit 2; }
[ -x "$raw" ] || { echo "run_pingpong: $raw not built (cmake --build $bdir --target raw_fastdds_pingpong)" >&2; exit 2; }
[ -x "$rawc" ] || { echo "run_pingpong: $rawc not built (cmake --build $bdir --target raw_cyclone_pingpong)" >&2; exit 2; }
command -v ddsperf >/dev/null || { echo "run_pingpong: ddsperf not found (cyclonedds-tools)" >&2; exit 2; }

tmp="$(mktemp -d)"
pong_pid=""
cleanup() {
  if [ -n "$pong_pid" ] && kill -0 "$pong_pid" 2>/dev/null; then
    kill "$pong_pid" 2>/dev/null || true
    wait "$pong_pid" 2>/dev/null || true
  fi
  rm -rf "$tmp"
}
trap cleanup EXIT

# Loopback only (docs/DDS.md, "Keeping every byte on loopback"): no multicast, unicast discovery to 127.0.0.1.
cat > "$tmp/cyclone-lo.xml" <<'EOF'
<CycloneDDS xmlns="https://cdds.io/config"><Domain Id="any">
  <General><Interfaces><NetworkInterface name="lo"/></Interfaces><AllowMulticast>false</AllowMulticast></General>
  <Discovery><Peers><Peer address="127.0.0.1"/></Peers><ParticipantIndex>auto</ParticipantIndex>
    <MaxAutoParticipantIndex>32</MaxAutoParticipantIndex></Discovery>
</Domain></CycloneDDS>
EOF

# Domains of their own, so that concurrent runs on the machine do not discover each other.
ddsperf_domain=$((200 + $$ % 30))
bench_domain=$((100 + $$ % 100))
duration=$(( (N + RATE - 1) / RATE + 1 ))

echo "== ddsperf ping ${RATE}Hz size $SIZE, ${duration}s (domain $ddsperf_domain)"
CYCLONEDDS_URI="file://$tmp/cyclone-lo.xml" ddsperf -i "$ddsperf_domain" -D $((duration + 5)) pong \
  > "$tmp/ddsperf-pong.log" 2>&1 &
pong_pid=$!
sleep 0.5
CYCLONEDDS_URI="file://$tmp/cyclone-lo.xml" ddsperf -i "$ddsperf_domain" -D "$duration" \
  ping "${RATE}Hz" size "$SIZE" > "$tmp/ddsperf-ping.log" 2>&1 || true
kill "$pong_pid" 2>/dev/null || true
wait "$pong_pid" 2>/dev/null || true
pong_pid=""

# "... size 84 mean 40.2us min 17.2us 50% 35.9us 90% 56.8us 99% 102.9us max 553.2us cnt 828"
read -r dp_count dp_median dp_p99 < <(awk '
  / size [0-9]+ mean / {
    for (i = 1; i <= NF; i++) {
      if ($i == "50%") m = $(i + 1); if ($i == "99%") p = $(i + 1); if ($i == "cnt") c = $(i + 1)
    }
    sub(/us$/, "", m); sub(/us$/, "", p); n++; med[n] = m + 0; p99[n] = p + 0; cnt[n] = c + 0
  }
  END {
    if (n == 0) { print 0, "nan", "nan"; exit }
    total = 0; ps = 0
    for (i = 1; i <= n; i++) { total += cnt[i]; ps += cnt[i] * p99[i] }
    for (i = 1; i <= n; i++) for (j = i + 1; j <= n; j++)
      if (med[j] < med[i]) { t = med[i]; med[i] = med[j]; med[j] = t; t = cnt[i]; cnt[i] = cnt[j]; cnt[j] = t }
    acc = 0
    for (i = 1; i <= n; i++) { acc += cnt[i]; if (acc * 2 >= total) { wm = med[i]; break } }
    # x 2: ddsperf prints half the round trip (see the top of this file)
    printf "%d %.1f %.1f\n", total, 2 * wm, (total > 0 ? 2 * ps / total : 0)
  }' "$tmp/ddsperf-ping.log")
echo "ddsperf: $dp_count round trips, RTT (2 x printed) median ${dp_median} us, p99 ${dp_p99} us"

status=0
# median and p99 of the RESULT line of a log
result() { awk '/^RESULT /{ for (i = 2; i <= NF; i++) { split($i, kv, "=");
  if (kv[1] == "median_us") m = kv[2]; if (kv[1] == "p99_us") p = kv[2] } } END { print (m == "" ? "nan" : m), (p == "" ? "nan" : p) }' "$1"; }
for path in listener waitset; do
  echo "== raw_cyclone_pingpong -n $N --rate $RATE --path $path (domain $bench_domain)"
  "$rawc" -n "$N" --rate "$RATE" --domain "$bench_domain" --path "$path" | tee "$tmp/rawc-$path.log" || status=$?
done
read -r rc_l_median rc_l_p99 < <(result "$tmp/rawc-listener.log")
read -r rc_w_median rc_w_p99 < <(result "$tmp/rawc-waitset.log")

echo "== raw_fastdds_pingpong -n $N --rate $RATE (domain $bench_domain)"
"$raw" -n "$N" --rate "$RATE" --domain "$bench_domain" | tee "$tmp/raw.log" || status=$?
read -r raw_median raw_p99 < <(result "$tmp/raw.log")

echo "== bench_pingpong -n $N --rate $RATE, listener path (domain $bench_domain)"
"$bin" -n "$N" --rate "$RATE" --domain "$bench_domain" | tee "$tmp/bench.log" || status=$?
echo "== bench_pingpong -n $N --rate $RATE, waitset path (domain $bench_domain)"
"$bin" -n "$N" --rate "$RATE" --domain "$bench_domain" --path waitset --pair cyclone:cyclone --pair fastdds:fastdds \
  | tee -a "$tmp/bench.log" || status=$?

echo
echo "Cyclone pingers: reference ddsperf (its RTT), and the raw Cyclone ping-pong of the same path; Fast DDS pingers: the raw Fast DDS ping-pong."
echo "| run (ping->pong/path) | samples | lost | RTT median [us] | RTT p99 [us] | reference | median / ref | p99 / ref | median / raw cyclone | p99 / raw cyclone |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
awk -v dm="$dp_median" -v dp="$dp_p99" -v rm="$raw_median" -v rp="$raw_p99" \
    -v clm="$rc_l_median" -v clp="$rc_l_p99" -v cwm="$rc_w_median" -v cwp="$rc_w_p99" '
  function val(k,   i, kv) { for (i = 2; i <= NF; i++) { split($i, kv, "="); if (kv[1] == k) return kv[2] } return "" }
  function ratio(a, b) { return (b + 0 > 0) ? sprintf("%.2f", a / b) : "n/a" }
  /^RESULT / {
    pair = val("pair"); cyc = (pair ~ /^cyclone/)
    ref = cyc ? "ddsperf" : "fastdds-raw"; m = cyc ? dm : rm; p = cyc ? dp : rp
    ws = (pair ~ /waitset/); cm = ws ? cwm : clm; cp = ws ? cwp : clp
    printf "| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n", pair, val("samples"), val("lost"),
      val("median_us"), val("p99_us"), ref, ratio(val("median_us"), m), ratio(val("p99_us"), p),
      cyc ? ratio(val("median_us"), cm) : "-", cyc ? ratio(val("p99_us"), cp) : "-"
  }' "$tmp/bench.log"
echo "| ddsperf ping/pong (Cyclone; RTT = 2 x printed) | $dp_count | - | $dp_median | $dp_p99 | - | 1.00 | 1.00 | - | - |"
echo "| cyclone-raw/listener (Cyclone C API alone) | $N | - | $rc_l_median | $rc_l_p99 | ddsperf | $(awk -v a="$rc_l_median" -v b="$dp_median" 'BEGIN { printf "%.2f", a / b }') | $(awk -v a="$rc_l_p99" -v b="$dp_p99" 'BEGIN { printf "%.2f", a / b }') | 1.00 | 1.00 |"
echo "| cyclone-raw/waitset (Cyclone C API alone) | $N | - | $rc_w_median | $rc_w_p99 | ddsperf | $(awk -v a="$rc_w_median" -v b="$dp_median" 'BEGIN { printf "%.2f", a / b }') | $(awk -v a="$rc_w_p99" -v b="$dp_p99" 'BEGIN { printf "%.2f", a / b }') | 1.00 | 1.00 |"
echo "| fastdds-raw (Fast DDS API alone) | $N | - | $raw_median | $raw_p99 | - | 1.00 | 1.00 | - | - |"
exit "$status"
