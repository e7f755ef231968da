#!/usr/bin/env bash
# One training epoch on the route simulator with one process x T threads against N workers x
# T/N threads (seqmatchnet train --nproc N), then the all-reduce of a D x D float32 gradient
# through Gloo on loopback. Prints the seconds per epoch of each (metrics.json), the wall time
# of each command, and the all-reduce row. Nothing is kept (a temporary folder).
# Usage: scripts/bench-distributed.sh [FRAMES [DIM [N]]]   (defaults 3000 1024 2)
set -euo pipefail
cd "$(dirname "$0")/.."
frames="${1:-3000}" dim="${2:-1024}" n="${3:-2}"
bin="$PWD/build/apps/seqmatchnet"
cores="$(nproc)"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
train_end=$((frames * 9 / 10))
cat > "$tmp/bench.yaml" <<YAML
name: bench-distributed
data:
  synthetic: {seed: 3, reference_frames: $frames, dim: $dim}
  splits:
    train: {reference: [0, $train_end], query: [0, $train_end]}
    test: {reference: [$train_end, $frames], query: [$train_end, $((frames - 10))]}
  radius: {eval: 4, train_positive: 4, train_negative: 20}
train: {epochs: 1, batch_size: 16, cache_refresh: 1000}
YAML
epoch_seconds() { python3 -c "import json,sys; print('%.2f' % json.load(open(sys.argv[1]))['seconds_per_epoch'])" "$1"; }
run() {  # folder name, label, then the train arguments
  local name="$1" label="$2"; shift 2
  local start end
  start=$(date +%s.%N)
  "$bin" train "$tmp/bench.yaml" --out "$tmp/$name" "$@" > "$tmp/$name.log" 2>&1 || { cat "$tmp/$name.log"; exit 1; }
  end=$(date +%s.%N)
  printf '%-28s epoch %6s s   command %6.2f s\n' "$label" "$(epoch_seconds "$tmp/$name/metrics.json")" "$(echo "$end - $start" | bc)"
}
echo "frames $frames, D $dim, $cores cores"
run one "1 process x $cores threads" --set threads="$cores"
run many "$n workers x $((cores / n > 0 ? cores / n : 1)) threads" --nproc "$n"
"$bin" bench --allreduce --nproc "$n" --allreduce-size 4096 --repeats 10
