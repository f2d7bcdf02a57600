#!/usr/bin/env bash
# tests/security/secure_watch_record.sh BIN_DIR DEPLOY_DIR PKI_DIR — DDS Security at system level
# with the monitoring tools attached (label system; loopback guard or own namespace, serially):
#   1. a lockstep case ii with BOTH domains secured (`security: {control: true, telemetry: true}`),
#      launched with --watch and --record: the watcher and the recorder join the secured telemetry
#      domain with the read-only "watcher" identity; the run exits 0, the dashboard answers during
#      the run, the recording misses nothing (recording.json against the services' published
#      counts) and `dcalnet export` of it is byte-identical to the run folder's timeseries.csv;
#   2. the shipped realtime example (deploy/experiments/secure-realtime-case2-dcal.yaml), shortened
#      with --duration: it completes (0, or 4 = degraded when the shared machine starves the loop
#      into safe hold), bounded, every service ran with its identity (resolved experiment.yaml).
# Domains 224/225 and 226/227 (the PKI's governance covers 0..230; the other security tests use
# 216..223 and the wire test 227+ inside its own namespaces).
set -euo pipefail
bin="${1:?usage: secure_watch_record.sh BIN_DIR DEPLOY_DIR PKI_DIR}" deploy="${2:?}" pki="${3:?}"
dir="$(mktemp -d /tmp/dcalnet-secure-watch.XXXXXX)"
pid=""
cleanup() { [ -n "$pid" ] && kill -KILL "$pid" 2>/dev/null; wait 2>/dev/null; rm -rf "$dir"; }
trap cleanup EXIT
fail() { echo "FAIL: $*"; echo "--- launch output"; tail -40 "$dir/launch.out" 2>/dev/null; for f in "$dir"/run*/logs/*.log; do [ -f "$f" ] && { echo "--- $f"; tail -15 "$f"; }; done; exit 1; }

http_get() {  # HOST PORT PATH -> body (HTTP/1.0; the server closes)
  { exec 3<>"/dev/tcp/$1/$2"; } 2>/dev/null || return 1
  printf 'GET %s HTTP/1.0\r\nHost: %s\r\n\r\n' "$3" "$1" >&3
  local reply; reply="$(cat <&3)"; exec 3<&-
  case "$reply" in "HTTP/1."?" 200"*) ;; *) return 1 ;; esac
  printf '%s' "${reply#*$'\r\n\r\n'}"
}

# ---- 1. lockstep, both domains secured, watched and recorded
cat > "$dir/secure-lockstep.yaml" <<YAML
name: secure-watch-record
scenario: $deploy/scenarios/case2.yaml
law: dcal
mode: lockstep
backend: cyclone
domains: {control: 224, telemetry: 225}
security: {control: true, telemetry: true, dir: $pki}
YAML
"$bin/dcalnet" launch "$dir/secure-lockstep.yaml" --duration 4 --out "$dir/run" --no-figures --no-progress \
  --watch 127.0.0.1:0 --record >"$dir/launch.out" 2>&1 &
pid=$!
for _ in $(seq 900); do grep -q '^dashboard: http' "$dir/launch.out" 2>/dev/null && break; kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
url="$(sed -n 's/^dashboard: //p' "$dir/launch.out" | head -1)"
[[ "$url" =~ ^http://127.0.0.1:([0-9]+)/$ ]] || fail "no dashboard URL printed"
port="${BASH_REMATCH[1]}"
answered=0 running_seen=0
while kill -0 "$pid" 2>/dev/null; do
  if body="$(http_get 127.0.0.1 "$port" /api/state)"; then
    answered=$((answered + 1))
    grep -q '"Running"' <<<"$body" && running_seen=$((running_seen + 1))
  fi
  sleep 0.2
done
wait "$pid" && code=0 || code=$?
pid=""
[ "$code" = 0 ] || fail "secured lockstep launch with --watch --record: exit $code"
# The watcher heard the services over the secured telemetry domain (their heartbeats): a watcher
# that failed to authenticate would answer with no service Running.
[ "$running_seen" -gt 0 ] || fail "the dashboard never showed a Running service ($answered answers): the watcher did not join the secured telemetry domain"
echo "dashboard answered $answered times, $running_seen with a service Running"
grep -q "$pki" "$dir/run/experiment.yaml" || fail "the resolved experiment does not name the PKI: not secured"
# The isolation listen is unauthenticated: on a secured telemetry domain it says what it cannot hear.
grep -q "the listen is unauthenticated" "$dir/launch.out" || fail "no warning that the isolation listen cannot hear secured runs"
python3 - "$dir/run/recording.json" <<'PY' || fail "recording.json: the secured recording is not complete"
import json, sys
rep = json.load(open(sys.argv[1]))
# 4 s of case ii at 1 kHz = 4000 steps: one sample per step on each step topic, none missing
for t in ["dcalnet/joint_state", "dcalnet/torque_command", "dcalnet/param_estimate", "dcalnet/plant_truth"]:
    r = rep[t]
    assert r.get("published") == 4000 and r["missing"] == 0 and r["recorded"] == 4000, (t, r)
bad = {t: r for t, r in rep.items() if r.get("missing", 0) or r.get("seq_gaps", 0)}
assert not bad, bad
print("recording.json: the step topics published 4000 = recorded 4000 over the secured domains, nothing missing")
PY
"$bin/dcalnet" export "$dir/run/run.mcap" --csv "$dir/export" >/dev/null || fail "export of the secured recording failed"
cmp "$dir/run/timeseries.csv" "$dir/export/timeseries.csv" || fail "timeseries.csv: the export differs from the run folder's"
echo "export: timeseries.csv identical to the run folder's"

# ---- 2. the shipped secured realtime example, shortened
code=0
"$bin/dcalnet" launch "$deploy/experiments/secure-realtime-case2-dcal.yaml" --duration 3 --out "$dir/run-rt" \
  --control-domain 226 --telemetry-domain 227 --no-figures --no-progress >"$dir/launch.out" 2>&1 || code=$?
[ "$code" = 0 ] || [ "$code" = 4 ] || fail "the secured realtime example: exit $code"
[ "$code" = 4 ] && echo "secured realtime example degraded (exit 4): $(python3 -c 'import json,sys; print(json.load(open(sys.argv[1])).get("reason",""))' "$dir/run-rt/launcher.json")"
python3 - "$dir/run-rt" <<'PY' || fail "the secured realtime example's result"
import json, os, sys
run = sys.argv[1]
s = json.load(open(os.path.join(run, "summary.json")))
assert s.get("bounded") is True, s
resolved = open(os.path.join(run, "experiment.yaml")).read()
assert "security:" in resolved and "control: true" in resolved, "the resolved experiment is not secured"
lj = json.load(open(os.path.join(run, "launcher.json")))
names = sorted(p["name"] for p in lj["processes"])
assert all(n in names for n in ["controller", "monitor", "planner", "plant"]), names
print("secured realtime example: bounded, rms e", s.get("rms_e"), "processes", names)
PY
echo "PASS: secured domains carry the run, the watcher and the recorder; the realtime example runs"
