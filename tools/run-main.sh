#!/usr/bin/env bash
# Sets up, builds and runs the main job on the host-simulator board (extra arguments go to marvel).
set -euo pipefail
cd "$(dirname "$0")/.."

bash tools/setup/install-deps.sh
cmake --preset release > /dev/null
cmake --build --preset release -j "$(nproc)" --target marvel
exec build/release/firmware/marvel --board boards/host-sim "$@"
