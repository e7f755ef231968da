#!/usr/bin/env bash
# The installed package as a robot's own program meets it: `cmake --install` into a temporary
# prefix, then examples/localize_descriptors copied out of the checkout, configured against that
# prefix alone (find_package(seqmatchnet)), built and run on a simulated drive with a model the
# installed `seqmatchnet` trained and exported. Every frame's best match and distance must be
# those of the installed `seqmatchnet match --online` on the same files.
#
# usage: run_installed_example.sh SOURCE_DIR BUILD_DIR CMAKE GENERATOR
set -euo pipefail
src=$1 build=$2 cmake=$3 generator=$4
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
prefix=$tmp/prefix

"$cmake" --install "$build" --prefix "$prefix" >"$tmp/install.log"
for f in bin/seqmatchnet bin/seqmatchnet-engine lib/libseqmatchnet_lib.a lib/libseqmatchnet_core.a \
         include/seqmatchnet/match/online_localizer.h include/seqmatchnet/model/export.h \
         lib/cmake/seqmatchnet/seqmatchnet-config.cmake lib/cmake/seqmatchnet/seqmatchnet-targets.cmake; do
  [ -e "$prefix/$f" ] || { echo "not installed: $f"; exit 1; }
done
# Every header an installed header includes by quotes is installed too (what comes in <...> is
# the dependencies', which the package's interface carries).
grep -rhoE '^#include "[^"]+"' "$prefix/include" | sed -E 's/#include "(.*)"/\1/' | sort -u | while read -r h; do
  [ -e "$prefix/include/$h" ] || { echo "an installed header includes $h, which is not installed"; exit 1; }
done
B=$prefix/bin/seqmatchnet
"$B" --version

# A drive of three sequences (the window restarts at each bound), a model trained for one epoch.
route=(--set data.synthetic.num_sequences=3)
"$B" synth "$src/configs/demo.yaml" "${route[@]}" --out "$tmp/route" >"$tmp/synth.log" 2>&1
"$B" train "$src/configs/demo.yaml" "${route[@]}" --set train.epochs=1 --out "$tmp/run" >"$tmp/train.log" 2>&1 ||
  { cat "$tmp/train.log"; exit 1; }
"$B" export --checkpoint "$tmp/run/checkpoints/best.pt" --out "$tmp/model.pt" >"$tmp/export.log" 2>&1

# Out of the checkout, so nothing but the installed package can be found.
cp -r "$src/examples/localize_descriptors" "$tmp/example-src"
"$cmake" -S "$tmp/example-src" -B "$tmp/example" -G "$generator" -DCMAKE_PREFIX_PATH="$prefix" \
  -DCMAKE_BUILD_TYPE=Release >"$tmp/configure.log" 2>&1 || { cat "$tmp/configure.log"; exit 1; }
"$cmake" --build "$tmp/example" >"$tmp/example-build.log" 2>&1 || { cat "$tmp/example-build.log"; exit 1; }

r=$tmp/route
# Bad input: one line naming the file, exit code 2.
rc=0
"$tmp/example/localize_descriptors" "$tmp/missing.pt" "$r/reference_descriptors.npy" "$r/query_descriptors.npy" \
  2>"$tmp/error.txt" || rc=$?
[ "$rc" -eq 2 ] && [ "$(wc -l <"$tmp/error.txt")" -eq 1 ] && grep -q "missing.pt" "$tmp/error.txt" ||
  { echo "a missing model: exit $rc, $(cat "$tmp/error.txt")"; exit 1; }
"$tmp/example/localize_descriptors" "$tmp/model.pt" "$r/reference_descriptors.npy" "$r/query_descriptors.npy" \
  "$r/reference_seq_bounds.npy" "$r/query_seq_bounds.npy" >"$tmp/example.csv"
"$B" match --online --top-k 10 --precision fp32 --model "$tmp/model.pt" \
  --reference "$r/reference_descriptors.npy" --reference-bounds "$r/reference_seq_bounds.npy" \
  --query "$r/query_descriptors.npy" --query-bounds "$r/query_seq_bounds.npy" \
  --out "$tmp/top10.npy" >"$tmp/match.log" 2>&1 || { cat "$tmp/match.log"; exit 1; }

/usr/bin/python3 - "$tmp/example.csv" "$tmp/top10.npy" "$tmp/top10_distances.npy" <<'PY'
import csv, sys
import numpy as np
rows = list(csv.DictReader(open(sys.argv[1])))
indices, distances = np.load(sys.argv[2]), np.load(sys.argv[3])
assert len(rows) == len(indices) > 1000, f"{len(rows)} rows from the example, {len(indices)} from match"
# The best distance exactly; the frame one of those at that distance (the first frames of a map
# sequence share the score of its first window, and top-k of another k may order ties otherwise).
wrong = [r for r, i, d in zip(rows, indices, distances)
         if np.float32(r["distance"]) != d[0] or int(r["reference"]) not in i[d == d[0]]]
assert not wrong, f"{len(wrong)} frames differ from match --online, first: {wrong[0]}"
windows = [int(r["window"]) for r in rows]
assert windows[:5] == [1, 2, 3, 4, 5] and windows.count(1) == 3, "the window restarts at each of the 3 sequences"
print(f"the installed example localised {len(rows)} frames as match --online does")
PY
