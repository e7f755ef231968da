#!/usr/bin/env bash
# The installed package as a robot's own program meets it: `cmake --install` into a temporary
# prefix; a map bundle of the Nordland summer frames (data/nordland-64x32, as PNGs with a made-up
# GPS track) built and calibrated on winter by the installed `seqmatchnet`; then
# examples/localize_map copied out of the checkout, configured against that prefix alone
# (find_package(seqmatchnet)), built and run on the winter frames, once as images from a folder
# (one of them truncated) and once as descriptor rows. Each frame's state, reference, place,
# confidence and acceptance must be the installed `seqmatchnet localize`'s on the same frames.
#
# usage: run_installed_example.sh SOURCE_DIR BUILD_DIR CMAKE GENERATOR
set -euo pipefail
src=$1 build=$2 cmake=$3 generator=$4
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
prefix=$tmp/prefix
fail() { echo "$*"; exit 1; }
# Runs a step quietly; its output only when it fails.
step() { local log=$tmp/step.log; "$@" >"$log" 2>&1 || { cat "$log"; fail "failed: $*"; }; }

step "$cmake" --install "$build" --prefix "$prefix"
for f in bin/seqmatchnet bin/seqmatchnet-engine lib/libseqmatchnet_lib.a lib/libseqmatchnet_core.a \
         include/seqmatchnet/localize/localizer.h include/seqmatchnet/localize/frame_feed.h \
         lib/cmake/seqmatchnet/seqmatchnet-config.cmake lib/cmake/seqmatchnet/seqmatchnet-targets.cmake; do
  [ -e "$prefix/$f" ] || fail "not installed: $f"
done
# Every header an installed header includes by quotes is installed too (what comes in <...> is
# the dependencies', which the package's interface carries).
grep -rhoE '^#include "[^"]+"' "$prefix/include" | sed -E 's/#include "(.*)"/\1/' | sort -u | while read -r h; do
  [ -e "$prefix/include/$h" ] || fail "an installed header includes $h, which is not installed"
done
B=$prefix/bin/seqmatchnet
"$B" --version

# Two drives of one route as a robot records them: frames as PNG files, a GPS track each (winter
# stops for 60 s at frame 900: two sequences).
img=$tmp/images
step /usr/bin/python3 "$src/scripts/nordland-to-png.py" --data "$src/data/nordland-64x32" --out "$img"
step /usr/bin/python3 "$src/scripts/nordland-gps-track.py" --out "$img"
step "$B" dataset images --images "$img/summer" --positions "$img/summer.csv" --out "$tmp/summer"
step "$B" dataset images --images "$img/winter" --positions "$img/winter.csv" --out "$tmp/winter" --gap-seconds 30
step "$B" map --reference "$tmp/summer" --calibrate "$tmp/winter" --target-precision 0.9 --radius 25 --out "$tmp/map"
# The camera's folder, with one frame cut short (a skipped row, and a restarted window); the
# same frames as descriptor rows.
cp -r "$img/winter" "$tmp/camera"
head -c 300 "$img/winter/1000.png" >"$tmp/camera/1000.png"
step "$B" describe --images "$img/winter" --out "$tmp/winter.npy"

# Out of the checkout, so nothing but the installed package can be found.
cp -r "$src/examples/localize_map" "$tmp/example-src"
step "$cmake" -S "$tmp/example-src" -B "$tmp/example" -G "$generator" -DCMAKE_PREFIX_PATH="$prefix" \
  -DCMAKE_BUILD_TYPE=Release -DCMAKE_EXPORT_COMPILE_COMMANDS=ON
grep -qx "seqmatchnet_DIR:PATH=$prefix/lib/cmake/seqmatchnet" "$tmp/example/CMakeCache.txt" ||
  fail "find_package(seqmatchnet) found $(grep seqmatchnet_DIR "$tmp/example/CMakeCache.txt"), not the prefix's"
step "$cmake" --build "$tmp/example"
# Its compile line names nothing of the checkout or its build, and each seqmatchnet header the
# example includes compiles on its own with that line: the installed headers are complete.
/usr/bin/python3 - "$tmp/example/compile_commands.json" "$tmp/example-src/localize_map.cc" "$src" "$build" "$tmp/headers" <<'PY'
import json, os, re, shlex, subprocess, sys
commands, example, source_dir, build_dir, work = sys.argv[1:]
entry = next(e for e in json.load(open(commands)) if e["file"].endswith("localize_map.cc"))
line = entry["command"]
for tree in (source_dir, build_dir):
    assert os.path.realpath(tree) not in line and tree not in line, f"the example's compile line names {tree}: {line}"
args = shlex.split(line)
i = args.index("-o")
del args[i:i + 2]
args.remove("-c")
args.remove(entry["file"])
os.makedirs(work)
headers = re.findall(r'^#include "(seqmatchnet/[^"]+)"', open(example).read(), re.M)
assert len(headers) >= 4, headers
for h in headers:
    tu = os.path.join(work, h.replace("/", "_") + ".cc")
    open(tu, "w").write(f'#include "{h}"\n')
    r = subprocess.run(args + ["-fsyntax-only", tu], capture_output=True, text=True, cwd=entry["directory"])
    assert r.returncode == 0, f"{h} does not compile alone against the prefix:\n{r.stderr[-3000:]}"
print(f"{len(headers)} installed headers compile alone against the prefix")
PY

E=$tmp/example/localize_map
# Bad input: one line on stderr, exit code 2.
expect_user_error() {  # expected text, then the example's arguments
  local want=$1 rc=0
  shift
  "$E" "$@" >"$tmp/out.txt" 2>"$tmp/error.txt" || rc=$?
  [ "$rc" -eq 2 ] && [ "$(wc -l <"$tmp/error.txt")" -eq 1 ] && grep -qF "$want" "$tmp/error.txt" ||
    fail "localize_map $*: exit $rc, expected 2 and one line with '$want': $(cat "$tmp/error.txt")"
}
expect_user_error "no-map" "$tmp/no-map" "$tmp/camera"
cp -r "$tmp/map" "$tmp/damaged"
printf 'XXXX' | dd of="$tmp/damaged/descriptors.npy" bs=1 seek=4096 conv=notrunc status=none
expect_user_error "damaged/descriptors.npy: damaged" "$tmp/damaged" "$tmp/camera"
/usr/bin/python3 -c "import numpy, sys; numpy.save(sys.argv[1], numpy.ones((3, 512), numpy.float32))" "$tmp/q512.npy"
expect_user_error "q512.npy: 512-D descriptors, the map takes 2048-D" "$tmp/map" "$tmp/q512.npy"

# The example and `seqmatchnet localize`, same map, same frames, both with localize's defaults.
"$E" "$tmp/map" "$tmp/camera" >"$tmp/example_images.csv"
"$E" "$tmp/map" "$tmp/winter.npy" >"$tmp/example_rows.csv"
step "$B" localize --map "$tmp/map" --images "$tmp/camera" --out "$tmp/localize_images.csv"
step "$B" localize --map "$tmp/map" --descriptors "$tmp/winter.npy" --out "$tmp/localize_rows.csv"

/usr/bin/python3 - "$tmp" <<'PY'
import collections, csv, math, sys
import numpy as np
tmp = sys.argv[1]
for kind, skipped in (("images", 1), ("rows", 0)):
    example = list(csv.DictReader(open(f"{tmp}/example_{kind}.csv")))
    localize = list(csv.DictReader(open(f"{tmp}/localize_{kind}.csv")))
    assert len(example) == len(localize) == 1800, f"{kind}: {len(example)} rows from the example, {len(localize)} from localize"
    for e, l in zip(example, localize):
        where = f"{kind}, frame {l['frame']}: example {e}, localize {dict((k, l[k]) for k in e)}"
        assert e["frame"] == l["frame"] and e["state"] == l["state"], where
        if l["state"] == "skipped":
            assert e["reference"] == "-1", where
            continue
        assert e["reference"] == l["reference"] and e["accepted"] == l["accepted"], where
        assert np.float32(e["confidence"]) == np.float32(l["confidence"]), where
        assert all(abs(float(e[c]) - float(l[c])) <= 1e-3 for c in ("x", "y")), where
    # What was compared covers every state, tracking and acceptance.
    states = collections.Counter(l["state"] for l in localize)
    tracked = sum(l["search"] == "track" for l in localize)
    accepted = sum(l["accepted"] == "1" for l in localize)
    assert states["skipped"] == skipped and states["lost"] > 0 and states["localised"] > 900, f"{kind}: {states}"
    assert tracked > 900 and accepted > 900, f"{kind}: {tracked} tracked, {accepted} accepted"
    print(f"{kind}: the example's 1800 rows are localize's ({dict(states)}, {tracked} tracked, {accepted} accepted)")
PY
