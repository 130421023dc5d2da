#!/usr/bin/env bash
# The README's first command: set up, build, then fit a real recording shipped in examples/ (a
# Pose2Sim multi-camera trial, BSD-3, examples/POSE2SIM_LICENSE.txt), render it and write its
# report.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
rm -rf example
trc=examples/pose2sim_demo_participant1_static_12f_body25b.trc
# Pose2Sim's TRC is y up, in metres, with the lab floor at y = 0.
build/kinefit fit "$trc" --layout body25b --up y --ground 0 --model mjcf/scene.xml --out example/fit
build/kinefit render --model mjcf/scene.xml --qpos example/fit/qpos.csv --keypoints "$trc" --layout body25b --up y \
  --out example/fit/render.mp4
build/kinefit report example/fit
echo "demo: the fit, its video and its report are in example/fit; open example/fit/report.html in a browser"
