#!/usr/bin/env bash
# test_wire.sh SECURE_PEER SOURCE_DIR PKI_DIR — what DDS Security hides on the wire (label hosts:
# root; run from the root namespace under the loopback guard, serially).
#
# Two network namespaces joined by a veth pair (made here, removed on every exit path; left-overs
# of a killed run are removed at the next). The plant identity publishes joint_state samples
# whose q holds a known double (secure_peer's kPlainValue) from namespace A to the controller
# identity in B, while tcpdump inside A captures the veth. For each vendor:
#   plain  (no identity on either side): the value's 8 bytes ARE in the capture (so the test can fail);
#   secured (security on, the build tree's test PKI): every sample arrives and the bytes are NOT there.
# Exit 0 pass, 1 fail, 77 skipped (not root, or no tcpdump / ip).
set -uo pipefail
peer="${1:?usage: test_wire.sh SECURE_PEER SOURCE_DIR PKI_DIR}"
src="${2:?}"
pki="${3:?}"
[ "$(id -u)" = 0 ] || { echo "SKIP: needs root (network namespaces, tcpdump)"; exit 77; }
for t in ip tcpdump python3 flock sha256sum; do
  command -v "$t" >/dev/null || { echo "SKIP: $t not found (deploy/setup.sh installs it)"; exit 77; }
done

# Left-overs of a killed run: namespaces named sw<pid>a/b whose pid is gone.
for ns in $(ip netns list | awk '{print $1}' | grep -E '^sw[0-9]+[ab]$' || true); do
  pid="${ns#sw}"; pid="${pid%[ab]}"
  kill -0 "$pid" 2>/dev/null || ip netns del "$ns" 2>/dev/null || true
done

a="sw$$a" b="sw$$b"
tmp="$(mktemp -d)"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null; wait "$p" 2>/dev/null; done
  ip netns del "$a" 2>/dev/null
  ip netns del "$b" 2>/dev/null
  rm -rf "$tmp"
}
trap cleanup EXIT
trap 'exit 1' INT TERM HUP

# The PKI as ensure_pki makes it (same lock, same stamp rule): shared with the other security tests.
(
  flock 9
  want="$(sha256sum "$src/deploy/security/make-pki.sh" | cut -c1-16)"
  if [ "$(cat "$pki/STAMP" 2>/dev/null)" != "$want" ] || [ ! -f "$pki/identities.txt" ]; then
    rm -rf "$pki.new"
    bash "$src/deploy/security/make-pki.sh" "$pki.new" >/dev/null && rm -rf "$pki" && mv "$pki.new" "$pki"
  fi
) 9>"$pki.lock" || { echo "FAIL: cannot make the PKI in $pki"; exit 1; }

ip netns add "$a" && ip netns add "$b" || { echo "FAIL: cannot make namespaces"; exit 1; }
ip link add "${a}v" netns "$a" type veth peer name "${b}v" netns "$b" || { echo "FAIL: cannot make the veth pair"; exit 1; }
ip -n "$a" addr add 10.231.0.1/24 dev "${a}v"
ip -n "$b" addr add 10.231.0.2/24 dev "${b}v"
for ns in "$a" "$b"; do ip -n "$ns" link set lo up; done
ip -n "$a" link set "${a}v" up
ip -n "$b" link set "${b}v" up

transport() {  # NAME IFACE SELF PEER
  cat > "$tmp/$1.yaml" <<YAML
transport:
  interfaces: [$2]
  interface_addresses: [$3]
  peers: [$4]
  multicast: false
  shared_memory: false
  max_participants_per_host: 32
  honour_user_config: false
YAML
}
transport a "${a}v" 10.231.0.1 10.231.0.2
transport b "${b}v" 10.231.0.2 10.231.0.1

# Occurrences of the value's bytes (little-endian: both vendors write CDR in the host's order;
# big-endian counted too) in a pcap.
count_plain() {
  python3 - "$1" <<'PY'
import struct, sys
data = open(sys.argv[1], 'rb').read()
v = 1234.5678125   # secure_peer's kPlainValue
print(data.count(struct.pack('<d', v)) + data.count(struct.pack('>d', v)), len(data))
PY
}

n=100
fail=0
domain=226
for vendor in cyclone fastdds; do
  for mode in plain secured; do
    domain=$((domain + 1))
    if [ "$mode" = plain ]; then pub_id=none sub_id=none; else pub_id="plant.$vendor" sub_id="controller.$vendor"; fi
    cap="$tmp/$vendor-$mode.pcap"
    # --immediate-mode: without it libpcap hands packets over in blocks that retire on a 1 s
    # timeout, and the block open when tcpdump is stopped is dropped — a short plain run could
    # end up with no packet in the file.
    ip netns exec "$a" tcpdump -i "${a}v" --immediate-mode -U -n -w "$cap" udp 2>"$tmp/tcpdump.log" &
    tpid=$!; pids+=("$tpid")
    # The capture is live once a probe datagram (a → b, port 9, no payload of interest) is in the
    # file; before that the peers must not start.
    live=0
    for _ in $(seq 100); do
      ip netns exec "$a" python3 -c 'import socket; socket.socket(socket.AF_INET, socket.SOCK_DGRAM).sendto(b"probe", ("10.231.0.2", 9))' 2>/dev/null
      sleep 0.05
      if [ "$(stat -c %s "$cap" 2>/dev/null || echo 0)" -gt 24 ]; then live=1; break; fi
    done
    [ "$live" = 1 ] || { echo "FAIL: $vendor $mode: tcpdump on ${a}v captured no probe in 5 s"; sed 's/^/  tcpdump: /' "$tmp/tcpdump.log"; exit 1; }
    ip netns exec "$b" "$peer" sub-state "$vendor" "$sub_id" "$domain" "$pki" "$n" 30 "$tmp/b.yaml" >"$tmp/sub.log" 2>&1 &
    spid=$!; pids+=("$spid")
    ip netns exec "$a" "$peer" pub-state "$vendor" "$pub_id" "$domain" "$pki" "$n" 30 "$tmp/a.yaml" >"$tmp/pub.log" 2>&1
    pst=$?
    wait "$spid"; sst=$?
    sleep 0.5
    kill -INT "$tpid" 2>/dev/null; wait "$tpid" 2>/dev/null
    read -r hits size < <(count_plain "$cap")
    got="$(grep -o 'got [0-9]*' "$tmp/sub.log" | awk '{print $2}')"
    echo "$vendor $mode: publisher exit $pst, subscriber exit $sst (got ${got:-?} of $n), capture $size bytes, plaintext value seen $hits times"
    if [ "$pst" != 0 ] || [ "$sst" != 0 ]; then
      echo "FAIL: $vendor $mode: the samples did not arrive over the veth"; sed 's/^/  pub: /' "$tmp/pub.log"; sed 's/^/  sub: /' "$tmp/sub.log"; fail=1
    fi
    drops="$(grep -E 'captured|dropped by kernel' "$tmp/tcpdump.log" | tr '\n' ' ')"
    echo "  tcpdump: $drops"
    # Each sample carries the value twice (q has 2 joints). Plain, the value of at least 90 % of the
    # samples must be seen: with the capture proven live and --immediate-mode, the captures here
    # held 196 to 200 of the 200 values on both vendors (a couple may be missed at the edges).
    if [ "$mode" = plain ] && [ "$hits" -lt $((2 * n * 9 / 10)) ]; then
      echo "FAIL: $vendor plain: the value of fewer than 90 % of the samples is on the wire in clear (the capture is not seeing the traffic)"; fail=1
    fi
    if [ "$mode" = secured ] && [ "$hits" -ne 0 ]; then
      echo "FAIL: $vendor secured: the plaintext value is on the wire"; fail=1
    fi
  done
done
[ "$fail" = 0 ] && echo "PASS: secured joint_state is not readable on the wire; plain is"
exit "$fail"
