#!/usr/bin/env bash
# Builds seqmatchnet and runs the demo experiment (configs/demo.yaml) on the embedded route
# simulator: trains, evaluates and prints raw vs trained Recall@1/5/20, and writes
# runs/demo/report.html, the run on one page.
#
# Each run replaces the demo's own earlier run (train --overwrite removes only its checkpoints/,
# metrics.json, config.yaml and log.txt), so the script can be run again and again.
# SEQMATCHNET_DEMO_OUT picks another run folder; extra arguments go to `train` (e.g.
# --set train.epochs=1). The build folder is scripts/build.sh's (SEQMATCHNET_BUILD_DIR).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
build_dir="${SEQMATCHNET_BUILD_DIR:-build}"
if [ -n "${SEQMATCHNET_LIBTORCH:-}" ]; then build_dir="${SEQMATCHNET_BUILD_DIR:-build-libtorch}"; fi
binary="$build_dir/apps/seqmatchnet"
case "$binary" in /*) ;; *) binary="./$binary" ;; esac
"$binary" train configs/demo.yaml --out "${SEQMATCHNET_DEMO_OUT:-runs/demo}" --overwrite "$@"
