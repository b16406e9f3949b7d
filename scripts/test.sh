#!/usr/bin/env bash
# Installs what is needed, builds, and runs the whole test suite (C++ and Python) with ctest.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/scripts/install-deps.sh"
bash "$root/scripts/build.sh"
jobs=$(nproc 2>/dev/null || echo 2)
cd "$root/build"
ctest -j "$jobs" --output-on-failure --timeout 600
