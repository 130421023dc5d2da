#!/usr/bin/env bash
# Fuzzes every reader of user input (tests/fuzz/harnesses.hpp) with libFuzzer:
#   bash tools/fuzz.sh [SECONDS] [TARGET...]     (default 60 s per target, every target)
# Installs clang and its sanitizer runtimes from Debian's archive when missing, builds the
# targets with AddressSanitizer + UndefinedBehaviorSanitizer into build-fuzz/, and runs each for
# SECONDS from its seed corpus (tests/fuzz/corpus/<target>/) plus the corpus earlier runs grew
# (build-fuzz/corpus/<target>/), as many at once as there are cores (KINEFIT_FUZZ_JOBS=N: N).
# A finding (a crash, a sanitizer report, an exception other than kinefit::Error, an input
# slower than 30 s or one needing more than 2 GB) stops its target; the input is saved as
# build-fuzz/findings/<target>-* and the script exits 1. A timeout that does not happen again
# when its input is run once more was the machine's load (libFuzzer times wall clock): it is
# reported, not counted, and its input kept as build-fuzz/findings/not-recurring-*. Add a
# finding's input to tests/fuzz/regressions/<target>/ with the fix, where the test suite
# replays it. Prints one line per target: runs, time, corpus size, findings.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true

packages=(clang libclang-rt-14-dev cmake make pkg-config libmujoco-dev libgl-dev libeigen3-dev libtinyxml2-dev
          nlohmann-json3-dev libnlopt-cxx-dev libcli11-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "fuzz: installing ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

build=build-fuzz
# Debug: assertions stay on; the targets add -O1 and the sanitizers themselves.
cmake -S . -B "$build" -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Debug \
  -DKINEFIT_FUZZ=ON -DKINEFIT_BUILD_TESTS=OFF -DKINEFIT_BUILD_PYTHON=OFF >/dev/null
cmake --build "$build" -j"$(nproc)" --target fuzz_all >/dev/null

targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  targets=($(ls tests/fuzz/corpus))
fi
mkdir -p "$build/findings" "$build/logs"
# MuJoCo's model stays loaded until exit by design; leaks are still reported for everything else.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}

fuzzOne() {
  local target=$1 log="$build/logs/$1.log"
  mkdir -p "$build/corpus/$target"
  local status=0 started=$SECONDS
  "$build/fuzz/fuzz_$target" -max_total_time="$seconds" -timeout=30 -rss_limit_mb=2048 -max_len=65536 \
    -print_final_stats=1 -artifact_prefix="$build/findings/$target-" \
    "$build/corpus/$target" "tests/fuzz/corpus/$target" >"$log" 2>&1 || status=$?
  local runs time=$((SECONDS - started))
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  local corpus
  corpus=$(ls "$build/corpus/$target" | wc -l)
  local finding
  finding=$(ls -t "$build/findings/$target-"* 2>/dev/null | head -1 || true)
  if [ $status -ne 0 ] && [ -n "$finding" ] && [[ "$(basename "$finding")" == "$target-timeout-"* ]] &&
     "$build/fuzz/fuzz_$target" -timeout=30 "$finding" >"$log.replay" 2>&1; then
    printf '%-15s %10s runs in %5s s: a timeout that did not recur when replayed (load), %s\n' "$target" "$runs" \
      "$time" "$finding"
    mv "$finding" "$build/findings/not-recurring-$(basename "$finding")"
    return 0
  fi
  if [ $status -eq 0 ]; then
    printf '%-15s %10s runs in %5s s, corpus %5d inputs, no finding\n' "$target" "$runs" "$time" "$corpus"
  else
    printf '%-15s FINDING after %s runs (exit %d): %s; log %s\n' "$target" "$runs" "$status" \
      "$finding" "$log"
    grep -m3 -E 'ERROR|runtime error|terminate|SUMMARY' "$log" | sed 's/^/    /'
  fi
  return $status
}

jobs=${KINEFIT_FUZZ_JOBS:-$(nproc)}
echo "fuzz: ${#targets[@]} targets, ${seconds} s each, ${jobs} at a time" >&2
failed=0
running=0
for target in "${targets[@]}"; do
  fuzzOne "$target" &
  running=$((running + 1))
  if [ $running -ge "$jobs" ]; then
    wait -n || failed=1
    running=$((running - 1))
  fi
done
while [ $running -gt 0 ]; do
  wait -n || failed=1
  running=$((running - 1))
done
exit $failed
