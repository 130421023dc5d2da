#!/usr/bin/env bash
# The install test: `cmake --install` kinefit's build into a fresh prefix, build the consumer
# project against it with find_package(kinefit), fit a synthetic sequence with the installed
# models, and check that the qpos is the installed CLI's bit for bit.
# Usage: run.sh BUILD_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

cmake --install "$build" --prefix "$work/prefix" >/dev/null
for f in include/kinefit/kinefit.hpp lib/libkinefit.a lib/cmake/kinefit/kinefitConfig.cmake bin/kinefit \
         share/kinefit/mjcf/humanoid.xml share/kinefit/models/h36m17.xml; do
  [ -e "$work/prefix/$f" ] || { echo "not installed: $f"; exit 1; }
done
if ls "$work/prefix/include/kinefit" | grep -qv '\.hpp$'; then echo "installed a non-header into include/kinefit"; exit 1; fi

cmake -S "$here" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/build" >/dev/null

model="$work/prefix/share/kinefit/mjcf/humanoid.xml"
"$work/prefix/bin/kinefit" synth --out "$work/synth" --frames 30 --seed 4 --quiet >/dev/null
"$work/build/consumer" "$model" "$work/synth/keypoints.csv" "$work/out"
"$work/prefix/bin/kinefit" fit "$work/synth/keypoints.csv" --model "$model" --ground 0 --out "$work/cli" --quiet >/dev/null
cmp "$work/out/qpos.npy" "$work/cli/qpos.npy"
echo "consumer: the installed library's qpos equals the installed CLI's"
