#!/usr/bin/env bash
# Installs missing packages, configures (Release) and builds into build/. Quick when nothing changed.
#
# SEQMATCHNET_LIBTORCH=/path/to/libtorch builds against that LibTorch instead of Debian's (a CUDA
# build from pytorch.org, or the one inside a Python installation: the folder that holds
# share/cmake/Torch, e.g. $(python3 -c 'import torch, os; print(os.path.dirname(torch.__file__))'));
# it is passed to CMake as CMAKE_PREFIX_PATH, and the build goes to build-libtorch/ so that
# switching back and forth rebuilds nothing twice. SEQMATCHNET_BUILD_DIR overrides the folder.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
build_dir="${SEQMATCHNET_BUILD_DIR:-build}"
configure=(-G Ninja -DCMAKE_BUILD_TYPE=Release)
if [ -n "${SEQMATCHNET_LIBTORCH:-}" ]; then
  if [ -z "$(find "$SEQMATCHNET_LIBTORCH" -maxdepth 5 -name TorchConfig.cmake -print -quit 2>/dev/null)" ]; then
    echo "scripts/build.sh: SEQMATCHNET_LIBTORCH=$SEQMATCHNET_LIBTORCH: no TorchConfig.cmake in it (expected a LibTorch folder, with share/cmake/Torch)" >&2
    exit 2
  fi
  build_dir="${SEQMATCHNET_BUILD_DIR:-build-libtorch}"
  configure+=(-DCMAKE_PREFIX_PATH="$SEQMATCHNET_LIBTORCH")
fi
if [ ! -f "$build_dir/build.ninja" ] || [ -n "${SEQMATCHNET_LIBTORCH:-}" ]; then
  cmake -S . -B "$build_dir" "${configure[@]}"
fi
cmake --build "$build_dir" -j "$(nproc)"
