#!/usr/bin/env bash
# The README's first command: set up, build, then run the main job on an example that kinefit
# makes itself (a synthetic motion of the default humanoid, seen as Human3.6M keypoints).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
rm -rf example
build/kinefit synth --out example --frames 120 --seed 7
build/kinefit fit example/keypoints.csv --out example/fit
echo "demo: outputs are in example/fit (qpos.csv, qpos.npy, fit.json)"
