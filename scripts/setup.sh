#!/bin/sh
# One command on a fresh Debian 12 machine: install what is missing, build,
# and run the main job (the default scene driven by a short scripted client
# that prints the robot's pose answers).
set -eu
cd "$(dirname "$0")/.."
sh scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo
cmake --build build -j "$(nproc)"
exec python3 examples/demo_default_scene.py --server build/tools/morsim-server
