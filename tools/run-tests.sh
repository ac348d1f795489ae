#!/usr/bin/env bash
# Sets up, builds and runs every test: unit tests under ASan+UBSan, then the whole release suite.
set -euo pipefail
cd "$(dirname "$0")/.."

bash tools/setup/install-deps.sh
jobs="$(nproc)"

echo "== sanitizer build (ASan + UBSan): unit tests =="
cmake --preset sanitize
cmake --build --preset sanitize -j "${jobs}"
ctest --preset sanitize -j "${jobs}"

echo "== release build: every test =="
cmake --preset release
cmake --build --preset release -j "${jobs}"
ctest --preset release -j "${jobs}"
