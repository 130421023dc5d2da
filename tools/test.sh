#!/usr/bin/env bash
# The README's second command: set up, build, and run the whole test suite; then every fuzz
# target for a short while and the Slurm job array on a one-node cluster (README "Reliability").
# Each step says how long it took.
set -euo pipefail
cd "$(dirname "$0")/.."
step() { echo "test: $1 took $(( SECONDS - $2 )) s" >&2; }
started=$SECONDS
bash tools/setup.sh
step "set-up and build" "$started"
# Only the tests need a browser (tools/browser_test.sh): Debian's chromium, installed here rather
# than in setup.sh so that building and the demo do not pull it in.
if ! dpkg-query -W -f='${Status}' chromium 2>/dev/null | grep -q "install ok installed"; then
  echo "test: installing chromium" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends chromium >/dev/null
fi
t=$SECONDS
(cd build && ctest --output-on-failure -j"$(nproc)" --timeout 600)
step "the test suite" "$t"
# The suite again under ASan + UBSan, leaks included (tools/test_sanitized.sh). On this 2-core
# machine, quiet, it takes about 14 min (a 9 min build, 5 min of tests); the whole run took
# 24 min. KINEFIT_TEST_SANITIZED=0 leaves it out.
if [ "${KINEFIT_TEST_SANITIZED:-1}" = 1 ]; then
  t=$SECONDS
  bash tools/test_sanitized.sh
  step "the sanitized suite (build and run)" "$t"
fi
t=$SECONDS
bash tools/fuzz.sh "${KINEFIT_FUZZ_SECONDS:-30}"
step "fuzzing" "$t"
t=$SECONDS
bash tools/test_slurm.sh
step "the Slurm job array" "$t"
step "everything" "$started"
