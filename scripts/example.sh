#!/usr/bin/env bash
# Installs what is missing, builds, and renders the example world headless to example.png.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build build -j "$(nproc)"
build/volscene render build/worlds/example.wrl -o example.png
echo "wrote example.png"
