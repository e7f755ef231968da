#!/usr/bin/env bash
# The whole `seqmatchnet match` process on N x M frames of D-dimensional float32 descriptors (raw
# descriptors, L = 5, the full distance matrix written as .npy) beside one matrix product
# [N, D] x [D, M] timed by `seqmatchnet bench --product`, i.e. in the same LibTorch, oneDNN,
# OpenBLAS and thread set-up, and the ratio of the two medians. PRECISION=fp32|bf16|auto (default
# auto, as match's) is match's --precision; the ratio is to the product in the precision match
# used, for bf16 also to the float32 product, and where oneDNN's float32 matmul replaces
# LibTorch's (AVX-512 CPUs) also to LibTorch's.
#
#   scripts/bench-match.sh [N] [M] [D] [RUNS]        defaults: 8000 8000 4096 5
#
# Prints the CPU and its bf16 flags, how fast fresh memory is first touched, every run's phases
# (from `match -v`), the medians, and the load average before and after: on a shared machine, only
# compare numbers taken at similar load. The first touch matters on virtual machines that back
# their memory lazily: measured on a freshly booted 2-core VM, 0.66 GB/s until its memory had been
# touched once (then 11 GB/s), which added ~0.5 s to each match's 256 MB output. MATCH_BINARY=path
# times another build's `seqmatchnet` in the match runs (e.g. one from before a change; phases
# it does not log show as "-"); the product still comes from this build.
# Needs python3 with numpy (Debian's python3-numpy; set PYTHON to use another interpreter) to
# write the inputs, which live in a temporary folder (2 x N x D x 4 bytes, plus the N x M x 4-byte
# output) that is removed at the end.
set -euo pipefail
cd "$(dirname "$0")/.."
N=${1:-8000}
M=${2:-8000}
D=${3:-4096}
RUNS=${4:-5}
PYTHON=${PYTHON:-/usr/bin/python3}
B=build/apps/seqmatchnet
MATCH=${MATCH_BINARY:-$B}
for binary in "$B" "$MATCH"; do
  if [ ! -x "$binary" ]; then
    echo "bench-match: $binary not found; build it first (bash scripts/build.sh)" >&2
    exit 2
  fi
done
work=$(mktemp -d "${TMPDIR:-/tmp}/seqmatchnet-bench-match.XXXXXX")
trap 'rm -rf "$work"' EXIT

"$PYTHON" - "$work" "$N" "$M" "$D" <<'EOF'
import sys
import numpy as np
work, n, m, d = sys.argv[1], *map(int, sys.argv[2:])
rng = np.random.default_rng(0)
np.save(f"{work}/R.npy", rng.standard_normal((n, d), dtype=np.float32))
np.save(f"{work}/Q.npy", rng.standard_normal((m, d), dtype=np.float32))
EOF

# Median of the numbers on stdin, one a line ("-" when there are none).
median() {
  grep -E '^[0-9.]+$' | sort -g |
    awk '{v[NR] = $1} END {if (NR == 0) print "-"; else print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'
}
phase() { v=$(sed -n "s/.*match: $1 \([0-9.]*\) s.*/\1/p" "$2"); echo "${v:--}"; }

echo "machine: $(nproc) cores, $(uname -sr); load before: $(cut -d' ' -f1-3 /proc/loadavg)"
# (sed quits at the first match and grep may find nothing: neither may fail the script under pipefail.)
cpu_model=$(sed -n '/^model name/{s/^model name[[:space:]]*: //p;q}' /proc/cpuinfo)
cpu_family=$(sed -n '/^cpu family/{s/^cpu family[[:space:]]*: //p;q}' /proc/cpuinfo)
cpu_flags=$({ grep -o -w -E 'avx512f|avx512_bf16|amx_bf16|amx_tile' /proc/cpuinfo || true; } | sort -u | tr '\n' ' ')
echo "cpu: ${cpu_model:-unknown}, family ${cpu_family:-unknown}; flags: ${cpu_flags:-no avx512f, avx512_bf16 or amx}"
"$PYTHON" - <<'EOF'
import time
import numpy as np
start = time.perf_counter()
a = np.ones(1 << 26, dtype=np.float32)  # 256 MB of fresh pages, each touched once
seconds = time.perf_counter() - start
print(f"memory first touch: {a.nbytes / seconds / 1e9:.1f} GB/s (256 MB of fresh pages)")
EOF
echo "$MATCH match [$N, $D] against [$M, $D], L = 5, full matrix to .npy: $RUNS runs after one warm-up"
PRECISION=${PRECISION:-auto}
"$MATCH" match --reference "$work/R.npy" --query "$work/Q.npy" --precision "$PRECISION" --out "$work/D.npy" \
  2>"$work/log"  # page cache, libraries
used=$(sed -n 's/.*products in \([a-z0-9]*\).*/\1/p' "$work/log" | head -n 1)
echo "precision: $PRECISION (used: ${used:-not logged})"
printf "%-5s %9s %9s %9s %11s %9s %9s\n" run total load "L2 norm" distances write other
: >"$work/totals"
for phase_name in load "L2 normalisation" "sequence distances" write; do : >"$work/${phase_name// /_}"; done
for run in $(seq 1 "$RUNS"); do
  start=$(date +%s.%N)
  "$MATCH" -v match --reference "$work/R.npy" --query "$work/Q.npy" --precision "$PRECISION" --out "$work/D.npy" 2>"$work/log"
  end=$(date +%s.%N)
  total=$(awk -v a="$start" -v b="$end" 'BEGIN {printf "%.3f", b - a}')
  echo "$total" >>"$work/totals"
  values=()
  for phase_name in load "L2 normalisation" "sequence distances" write; do
    v=$(phase "$phase_name" "$work/log")
    echo "$v" >>"$work/${phase_name// /_}"
    values+=("$v")
  done
  other=-
  if [[ "${values[*]}" != *-* ]]; then
    other=$(awk -v t="$total" -v a="${values[0]}" -v b="${values[1]}" -v c="${values[2]}" -v d="${values[3]}" \
      'BEGIN {printf "%.3f", t - a - b - c - d}')
  fi
  echo "$other" >>"$work/other"
  printf "%-5s %9s %9s %9s %11s %9s %9s\n" "$run" "$total" "${values[@]}" "$other"
done
printf "%-5s %9s %9s %9s %11s %9s %9s\n" median "$(median <"$work/totals")" "$(median <"$work/load")" \
  "$(median <"$work/L2_normalisation")" "$(median <"$work/sequence_distances")" "$(median <"$work/write")" \
  "$(median <"$work/other")"
echo "(other: process start-up, loading LibTorch, exit)"

product_report=$("$B" bench --product --n-ref "$N" --n-query "$M" --dim "$D" --repeats "$RUNS")
echo "$product_report"
# The seconds of the full-size product row of precision $1 (none for an "(emulated)" smaller one).
product_of() { echo "$product_report" | sed -n "s/^matrix product \[[^]]*\] x \[[^]]*\] $1 \+\([0-9][0-9.]*\) .*/\1/p"; }
match_median=$(median <"$work/totals")
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
for p in ${used:-fp32} $( [ "${used:-fp32}" = bf16 ] && echo fp32 ); do
  seconds=$(product_of "$p")
  if [ -z "$seconds" ]; then  # bf16 on a CPU without bf16 instructions: bench timed a smaller product
    echo "whole match $match_median s: no full-size $p product to compare with (emulated on this CPU; see its row above)"
    continue
  fi
  awk -v m="$match_median" -v p="$seconds" -v name="$p" \
    'BEGIN {printf "whole match %.2f s / %s matrix product %.2f s = %.2fx (medians)\n", m, name, p, m / p}'
done
libtorch=$(echo "$product_report" | sed -n 's/^matrix product \[[^]]*\] x \[[^]]*\] fp32 (LibTorch) \+\([0-9][0-9.]*\) .*/\1/p')
if [ -n "$libtorch" ]; then
  awk -v m="$match_median" -v p="$libtorch" \
    'BEGIN {printf "whole match %.2f s / LibTorch'"'"'s fp32 matrix product %.2f s = %.2fx (medians)\n", m, p, m / p}'
fi
