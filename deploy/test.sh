#!/usr/bin/env bash
# deploy/test.sh — sets up, builds (warnings as errors) and passes the whole test suite.
#   ./deploy/test.sh            release build in build/, all tests (DDS tests under netguard)
#   DCALNET_SANITIZE=1 ./deploy/test.sh   ASan+UBSan build (-O2 -g: the section-4 runs are
#                                         ~10x slower at -O0) in build-asan/, unit tests only
set -euo pipefail
top="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$top"

"$top/deploy/setup.sh"

jobs="${DCALNET_JOBS:-$(nproc)}"
if [ "${DCALNET_SANITIZE:-0}" = 1 ]; then
  bdir="${DCALNET_BUILD_DIR:-build-asan}"
  # Warnings are errors in the release build above; GCC 12's instrumented -O2 code raises spurious
  # -Wmaybe-uninitialized/-Wstringop-* warnings, so the sanitizer build does not add -Werror.
  cmake -S . -B "$bdir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DDCALNET_WERROR=OFF -DDCALNET_SANITIZE=ON \
        -DDCALNET_BUILD_DDS=OFF -DDCALNET_BUILD_BENCH=OFF
  cmake --build "$bdir" -j "$jobs"
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir "$bdir" -L unit --output-on-failure -j "$jobs"
  exit 0
fi

bdir="${DCALNET_BUILD_DIR:-build}"
cmake -S . -B "$bdir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DDCALNET_WERROR=ON
cmake --build "$bdir" -j "$jobs"

# Pure tests first, then everything that opens a socket under netguard (fails if one UDP datagram
# tries to leave loopback; docs/DDS.md). DCALNET_NETGUARD names it; the default is the one beside the checkout.
ctest --test-dir "$bdir" -LE 'dds|system|hosts' --output-on-failure -j "$jobs"
# The realtime system tests run a 1 kHz loop on the wall clock: a run starved by the scheduler of a
# shared 2-core VM (seen here: a 2.5 s stall of one process while a sanitizer build ran) is retried
# once; a loop that is really broken fails both times. The `hosts` tests make network namespaces of
# their own (root) and run here too, so that netguard sees that nothing of theirs leaks either.
guard="${DCALNET_NETGUARD:-$top/../shared/tools/netguard}"
if [ -x "$guard" ] && [ "$(id -u)" -eq 0 ]; then
  "$guard" ctest --test-dir "$bdir" -L 'dds|system|hosts' --output-on-failure --repeat until-pass:2
else
  echo "test.sh: netguard not available ($guard) or not root: running DDS tests unguarded" >&2
  ctest --test-dir "$bdir" -L 'dds|system|hosts' --output-on-failure --repeat until-pass:2
fi
