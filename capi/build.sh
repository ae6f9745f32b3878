#!/usr/bin/env bash
# Builds examples/record_ompl (OMPL's C++ planners recorded through planscope's C ABI) against
# Debian's libompl-dev and this crate's cdylib: `apt-get install libompl-dev` first.
# Usage: capi/build.sh [PROFILE_DIR]   (default: target/debug; the cdylib must be built there:
# cargo build -p planscope-capi)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
lib="$(cd "${1:-$here/../target/debug}" && pwd)"
inc="$(ls -d /usr/include/ompl-1.* | head -1)"
g++ -O2 -std=c++17 -Wall -Wextra -I"$inc" -I/usr/include/eigen3 -I"$here/include" \
  "$here/examples/record_ompl.cpp" -o "$lib/record_ompl" \
  -L"$lib" -lplanscope_capi -Wl,-rpath,"$lib" -lompl -lpthread
echo "$lib/record_ompl"
