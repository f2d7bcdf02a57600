#!/usr/bin/env bash
# deploy/security/make-pki.sh OUT_DIR — the DDS Security files of a dcalnet deployment (openssl only).
#
#   OUT_DIR/ca.pem, ca.key.pem                  EC prime256v1 CA (identity and permissions CA)
#   OUT_DIR/<who>.<vendor>.pem, .key.pem        one identity per service, the launcher, and a
#                                               read-only watcher, for each DDS vendor
#   OUT_DIR/governance.xml, governance.p7s      who may join and what is protected (signed)
#   OUT_DIR/permissions.xml, permissions.p7s    what each identity may publish/subscribe (signed)
#   OUT_DIR/identities.txt                      who, vendor, subject, participant-key prefix
#   OUT_DIR/STAMP                               the hash of this script: a changed script (new
#                                               rules) makes the launcher run it again
#
# `dcalnet launch` runs it on first use into a git-ignored folder (security/ in the build tree by
# default), so a fresh clone and CI need no manual step. Run by hand to inspect the files.
#
# Access (the permissions below; default DENY):
#   only the plant publishes joint_state, only the controller torque_command, only the planner the
#   table, only the launcher experiment_control; every service publishes its own telemetry
#   topics; everyone may read the dcalnet/* topics; the watcher reads and publishes nothing.
#
# Why one identity per vendor: the handshake is begun by the participant with the smaller
# participant key, which DDS Security derives from SHA-256 of the certificate's subject name. Fast
# DDS 2.9 begins with DH+MODP-2048-256 and encodes its public key in a form Cyclone 0.10 does not
# parse ("ASN1_get_object:header too long"); when Cyclone begins (ECDH+prime256v1), both agree.
# So every Cyclone identity gets a subject whose hash starts with a 0 bit and every Fast DDS
# identity one whose hash starts with a 1 bit (a salt in the OU is counted up until it does):
# every Cyclone participant key is then smaller than every Fast DDS one, and Cyclone begins every
# mixed handshake.
set -euo pipefail

out="${1:?usage: make-pki.sh OUT_DIR}"
command -v openssl >/dev/null || { echo "make-pki.sh: openssl not found (deploy/setup.sh installs it)" >&2; exit 2; }
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
stamp="$(sha256sum "$here/make-pki.sh" | cut -c1-16)"
mkdir -p "$out"
chmod 700 "$out"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

days=3650
not_before="$(date -u -d '-1 day' +%Y-%m-%dT%H:%M:%S)"
not_after="$(date -u -d "+$days days" +%Y-%m-%dT%H:%M:%S)"

# ---- who may publish what (topic names as in common/dds; "*" patterns allowed) ----------------
declare -A publish=(
  [planner]="dcalnet/dcal_table dcalnet/heartbeat dcalnet/service_stats"
  [controller]="dcalnet/torque_command dcalnet/param_estimate dcalnet/link_stats dcalnet/heartbeat dcalnet/service_stats"
  [plant]="dcalnet/joint_state dcalnet/plant_truth dcalnet/applied_torque dcalnet/link_stats dcalnet/heartbeat dcalnet/service_stats"
  [monitor]="dcalnet/adaptation_status dcalnet/param_estimate_latest dcalnet/heartbeat dcalnet/service_stats"
  [telemetry]="dcalnet/heartbeat dcalnet/service_stats"
  [launcher]="dcalnet/experiment_control"
  [watcher]=""
)
who_list="planner controller plant monitor telemetry launcher watcher"
vendors="cyclone fastdds"

# ---- CA ----------------------------------------------------------------------------------------
openssl ecparam -name prime256v1 -genkey -noout -out "$out/ca.key.pem" 2>/dev/null
openssl req -x509 -new -key "$out/ca.key.pem" -sha256 -days "$days" -subj "/O=dcalnet/CN=dcalnet CA" \
  -out "$out/ca.pem" 2>/dev/null

# SHA-256 of the DER subject name of a certificate (what DDS Security's participant key is made of).
subject_digest() {
  openssl x509 -in "$1" -outform DER -out "$tmp/c.der"
  # In the TBSCertificate (depth 2) the subject is the element right after the validity, which is
  # the one whose first member is a time.
  local line off hl len
  line="$(openssl asn1parse -inform DER -in "$tmp/c.der" | awk '
    /:d=2 / { if (after_validity) { print; exit }; next }
    /:d=3 / && /(UTCTIME|GENERALIZEDTIME)/ { after_validity = 1 }')"
  off="$(echo "$line" | sed -E 's/^ *([0-9]+):.*/\1/')"
  hl="$(echo "$line" | sed -E 's/.*hl= *([0-9]+).*/\1/')"
  len="$(echo "$line" | sed -E 's/.* l= *([0-9]+).*/\1/')"
  dd if="$tmp/c.der" bs=1 skip="$off" count=$((hl + len)) status=none | sha256sum | cut -c1-64
}

# X.509 v3 identities: an end entity that signs (the handshake), never a CA.
printf 'basicConstraints = critical, CA:FALSE\nkeyUsage = critical, digitalSignature\n' > "$tmp/ext.cnf"
: > "$tmp/identities.txt"
serial=1
for who in $who_list; do
  for vendor in $vendors; do
    openssl ecparam -name prime256v1 -genkey -noout -out "$out/$who.$vendor.key.pem" 2>/dev/null
    chmod 600 "$out/$who.$vendor.key.pem"
    salt=0
    while :; do
      subj="/O=dcalnet/OU=$vendor.$salt/CN=$who"
      openssl req -new -key "$out/$who.$vendor.key.pem" -subj "$subj" -out "$tmp/req.csr" 2>/dev/null
      openssl x509 -req -in "$tmp/req.csr" -CA "$out/ca.pem" -CAkey "$out/ca.key.pem" -set_serial "$serial" \
        -days "$days" -sha256 -extfile "$tmp/ext.cnf" -out "$out/$who.$vendor.pem" 2>/dev/null
      serial=$((serial + 1))
      digest="$(subject_digest "$out/$who.$vendor.pem")"
      first=$((16#${digest:0:2}))
      if { [ "$vendor" = cyclone ] && [ "$first" -lt 128 ]; } || { [ "$vendor" = fastdds ] && [ "$first" -ge 128 ]; }; then
        break
      fi
      salt=$((salt + 1))
      [ "$salt" -lt 64 ] || { echo "make-pki.sh: no subject for $who.$vendor after 64 salts" >&2; exit 1; }
    done
    # RFC 2253 form (most specific first), as both vendors compare it with the permissions.
    rfc="CN=$who,OU=$vendor.$salt,O=dcalnet"
    echo "$who $vendor $rfc ${digest:0:12}" >> "$tmp/identities.txt"
  done
done
mv "$tmp/identities.txt" "$out/identities.txt"

# ---- governance: every domain, no unauthenticated participant, everything encrypted --------------
# Domains 0..230: Cyclone 0.10 refuses to parse a governance or permissions document naming a
# domain id above 230 ("Can not parse governance file"), so secured domains stay within it.
cat > "$out/governance.xml" <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>230</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF

# ---- permissions: one grant per identity ----------------------------------------------------------
{
  cat <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
EOF
  while read -r who vendor rfc _; do
    echo "    <grant name=\"$who.$vendor\">"
    echo "      <subject_name>$rfc</subject_name>"
    echo "      <validity><not_before>$not_before</not_before><not_after>$not_after</not_after></validity>"
    echo "      <allow_rule>"
    echo "        <domains><id_range><min>0</min><max>230</max></id_range></domains>"
    if [ -n "${publish[$who]}" ]; then
      echo "        <publish><topics>"
      for t in ${publish[$who]}; do echo "          <topic>$t</topic>"; done
      echo "        </topics></publish>"
    fi
    echo "        <subscribe><topics><topic>dcalnet/*</topic></topics></subscribe>"
    echo "      </allow_rule>"
    echo "      <default>DENY</default>"
    echo "    </grant>"
  done < "$out/identities.txt"
  echo "  </permissions>"
  echo "</dds>"
} > "$out/permissions.xml"

for doc in governance permissions; do
  openssl smime -sign -in "$out/$doc.xml" -text -out "$out/$doc.p7s" -signer "$out/ca.pem" \
    -inkey "$out/ca.key.pem" 2>/dev/null
  openssl smime -verify -in "$out/$doc.p7s" -CAfile "$out/ca.pem" -out /dev/null 2>/dev/null ||
    { echo "make-pki.sh: $doc.p7s does not verify" >&2; exit 1; }
done
echo "$stamp" > "$out/STAMP"
echo "make-pki.sh: DDS Security files in $out ($(wc -l < "$out/identities.txt") identities)"
