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
# The example's joints follow random sinusoids inside their ranges over a root that glides at
# standing height: the fit recovers them (link error near 0 deg), and the physical checks say
# what such motion is, floating feet and crossing thighs.
echo "demo: the generated motion is random, not physical: its 'float' and 'self_penetration' checks are expected to FAIL"
