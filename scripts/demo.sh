#!/usr/bin/env bash
# Builds seqmatchnet and runs the demo experiment (configs/demo.yaml) on the embedded route
# simulator: trains, evaluates and prints raw vs trained Recall@1/5/20.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
./build/apps/seqmatchnet train configs/demo.yaml --out runs/demo "$@"
