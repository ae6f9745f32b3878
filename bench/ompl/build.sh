#!/usr/bin/env bash
# Builds the OMPL/FCL peers of `planscope-bench` against Debian's libompl-dev (1.5) and
# libfcl-dev: `apt-get install libompl-dev libfcl-dev` first. Not run by CI.
set -euo pipefail
cd "$(dirname "$0")"
out="${1:-../../target/ompl-peers}"
mkdir -p "$out"
inc="$(ls -d /usr/include/ompl-1.* | head -1)"
for src in *.cpp; do
  g++ -O2 -std=c++17 -I"$inc" -I/usr/include/eigen3 "$src" -o "$out/${src%.cpp}" \
    -lompl -lfcl -lccd -lpthread
done
echo "built: $(ls "$out")"
