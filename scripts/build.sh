#!/usr/bin/env bash
# Configures and builds liftgym into build/ (warnings are errors). Extra arguments go to cmake.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
jobs=$(nproc 2>/dev/null || echo 2)
cmake -S "$root" -B "$root/build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLIFTGYM_WERROR=ON "$@"
cmake --build "$root/build" -j "$jobs"
