#!/usr/bin/env bash
# Installs what kinefit needs from Debian 12's archive (only the packages that are missing) and
# builds it into build/. Run as root on a fresh machine; safe to run again.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(cmake make g++ pkg-config libmujoco-dev libgl-dev libnlopt-cxx-dev libeigen3-dev
          libtinyxml2-dev libgtest-dev nlohmann-json3-dev libcli11-dev libbenchmark-dev
          python3-dev pybind11-dev python3-numpy python3-pytest
          libpng-dev libosmesa6-dev ffmpeg)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)"
