#!/usr/bin/env bash
# tests/web/launch_watch_record.sh BIN_DIR DEPLOY_DIR — `dcalnet launch --watch --record --linger`
# end to end on a short lockstep run of case ii (DCAL), with no client but bash (/dev/tcp):
#   - the watcher's dashboard answers /api/state while the launcher runs, and after the services
#     stopped it still answers for --linger (every service Stopped on it);
#   - the launcher prints both URLs, lists record and watch under "extra" in launcher.json, and the
#     recorder exits 0 (nothing missing on any topic: recording.json, against the services' final
#     ServiceStats.published counts, first and last samples included);
#   - `dcalnet export` of the recording gives timeseries.csv and analysis.csv byte-identical to the
#     run folder's (the recorder matched every step topic's writer before Start, and stopped after
#     the services).
set -euo pipefail
bin="$1" deploy="$2"
dir="$(mktemp -d /tmp/dcalnet-launch-watch.XXXXXX)"
pid=""
cleanup() { [ -n "$pid" ] && kill -KILL "$pid" 2>/dev/null; wait 2>/dev/null; rm -rf "$dir"; }
trap cleanup EXIT
fail() { echo "FAIL: $*"; echo "--- launch output"; cat "$dir/launch.out" 2>/dev/null | tail -40; exit 1; }

# GET host port path -> body on stdout (HTTP/1.0, the server closes); status line checked
http_get() {
  { exec 3<>"/dev/tcp/$1/$2"; } 2>/dev/null || return 1  # refused once the watcher has gone
  printf 'GET %s HTTP/1.0\r\nHost: %s\r\n\r\n' "$3" "$1" >&3
  local reply; reply="$(cat <&3)"; exec 3<&-
  case "$reply" in "HTTP/1."?" 200"*) ;; *) return 1 ;; esac
  printf '%s' "${reply#*$'\r\n\r\n'}"
}

linger=4  # seconds the page stays after the run (long enough for several polls below)
"$bin/dcalnet" launch "$deploy/experiments/case2-dcal.yaml" --mode lockstep --duration 6 --out "$dir/run" \
  --no-figures --no-progress --watch 127.0.0.1:0 --record --linger "$linger" >"$dir/launch.out" 2>&1 &
pid=$!

# the URLs, once the watcher listens (printed by the launcher; watch.json in the run folder)
for _ in $(seq 600); do grep -q '^dashboard: http' "$dir/launch.out" 2>/dev/null && break; kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
url="$(sed -n 's/^dashboard: //p' "$dir/launch.out" | head -1)"
grep -q '^foxglove: *ws://127.0.0.1:[0-9]' "$dir/launch.out" || fail "no foxglove ws:// URL printed"
[[ "$url" =~ ^http://127.0.0.1:([0-9]+)/$ ]] || fail "no dashboard URL printed"
port="${BASH_REMATCH[1]}"

# during the run: the launcher has not written launcher.json yet (it does at the very end)
during=0 stopped_seen=0
while kill -0 "$pid" 2>/dev/null; do
  if body="$(http_get 127.0.0.1 "$port" /api/state)"; then
    [ -e "$dir/run/launcher.json" ] || during=$((during + 1))
    # every service Stopped, page still up, launcher still running: --linger at work
    if grep -q '"services"' <<<"$body" && ! grep -Eq '"state": *"(Ready|Running|Starting|Configuring|Stopping|Idle)"' <<<"$body" \
       && grep -q '"Stopped"' <<<"$body"; then stopped_seen=$((stopped_seen + 1)); fi
  fi
  sleep 0.2
done
wait "$pid" && code=0 || code=$?
pid=""
[ "$code" = 0 ] || fail "launch exit $code"
[ "$during" -gt 0 ] || fail "the dashboard never answered during the run"
[ "$stopped_seen" -gt 0 ] || fail "the dashboard did not stay up showing the stopped services (--linger $linger)"
echo "dashboard answered $during times during the run, $stopped_seen times after (services Stopped)"

grep -q '"name": "record"' "$dir/run/launcher.json" || fail "launcher.json: no record under extra"
grep -q '"name": "watch"' "$dir/run/launcher.json" || fail "launcher.json: no watch under extra"
[ -s "$dir/run/run.mcap" ] || fail "no run.mcap in the run folder"
[ -s "$dir/run/recording.json" ] || fail "no recording.json in the run folder"
# exact against what the services wrote (their final ServiceStats.published): 6 s = 6000 steps,
# one sample per step on each 1 kHz topic, none missing — the first and last included
python3 - "$dir/run/recording.json" <<'PY' || fail "recording.json: the published counts do not account for every sample"
import json, sys
rep = json.load(open(sys.argv[1]))
for t in ["dcalnet/joint_state", "dcalnet/torque_command", "dcalnet/param_estimate", "dcalnet/plant_truth", "dcalnet/applied_torque"]:
    r = rep[t]
    assert r.get("published") == 6000 and r.get("published_final") is True, (t, r)
    assert r["missing"] == 0 and r["recorded"] == 6000, (t, r)
bad = {t: r for t, r in rep.items() if r.get("missing", 0) or r.get("seq_gaps", 0)}
assert not bad, bad
print("recording.json: every 1 kHz topic published 6000 = recorded 6000, nothing missing on any topic")
PY
cat "$dir/run/logs/record.log"

"$bin/dcalnet" export "$dir/run/run.mcap" --csv "$dir/export" || fail "export failed"
for f in timeseries.csv analysis.csv; do
  cmp "$dir/run/$f" "$dir/export/$f" || fail "$f: the export differs from the run folder's"
done
echo "export: timeseries.csv and analysis.csv identical to the run folder's"
