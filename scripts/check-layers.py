#!/usr/bin/env python3
"""Checks that the library's folders include only downwards (docs/architecture.md, "Layout").

Each folder of seqmatchnet/ has a layer; a file may include headers of its own folder and of
lower layers, never of a higher layer or of another folder on the same layer. Prints every
offending include as FILE:LINE: ... and exits 1, or prints a one-line summary and exits 0.
Usage: scripts/check-layers.py [REPO_ROOT]
       scripts/check-layers.py --self-test   (the checker finds planted upward and sideways includes)
"""
import pathlib
import re
import sys
import tempfile

# Lowest first. Folders on one line share a layer and do not include one another.
LAYERS = [
    ["common"],
    ["config", "plot"],
    ["runtime"],
    ["distributed"],
    ["data"],
    ["provenance"],
    ["report"],
    ["model"],
    ["match"],
    ["eval"],
    ["train"],
    ["localize"],
    ["figures", "bench"],
    ["experiment"],
    ["reproduce"],
    ["ros"],
]
RANK = {folder: rank for rank, folders in enumerate(LAYERS) for folder in folders}
INCLUDE = re.compile(r'^\s*#\s*include\s+"seqmatchnet/([^"]+)"')

# Inside data/, the same rule among its parts, lowest first: each part is a subfolder, or files
# of data/ itself named by their stem. A file belongs to the part with the longest prefix of its
# path (under seqmatchnet/, without the extension). The release's loader is a loader like the
# others, kept in release/ beside the formats it reads.
DATA_LAYERS = [
    {"io": ["data/io"]},
    {"simulator": ["data/simulator"], "images": ["data/images"]},
    {"route": ["data/route"]},
    {"release formats": ["data/release"]},
    {"the data's types": ["data/data_options", "data/traversal", "data/windows"]},
    {"loaders": ["data/dataset", "data/release/release_dataset"]},
]
DATA_RANK = {name: rank for rank, parts in enumerate(DATA_LAYERS) for name in parts}
DATA_PREFIXES = {prefix: name for parts in DATA_LAYERS for name, prefixes in parts.items() for prefix in prefixes}


def data_part(relative: str):
    """The part of data/ that `relative` (a path under seqmatchnet/, no extension) belongs to."""
    matches = [p for p in DATA_PREFIXES if relative == p or relative.startswith(p + "/")]
    return DATA_PREFIXES[max(matches, key=len)] if matches else None


def data_problem(source: str, target: str):
    """Why an include of `target` from `source` (both under data/) breaks data's layers, or None."""
    a, b = data_part(source), data_part(target)
    if a is None or b is None:
        return f"{source if a is None else target} is in no part of DATA_LAYERS"
    if a == b or DATA_RANK[b] < DATA_RANK[a]:
        return None
    if DATA_RANK[b] > DATA_RANK[a]:
        return f"data/ {a} includes {b}, a higher part of data/"
    return f"data/ {a} includes {b} of the same layer of data/"


def check(root: pathlib.Path) -> int:
    library = root / "seqmatchnet"
    problems, files, includes = [], 0, 0
    for path in sorted(library.rglob("*")):
        if path.suffix not in (".h", ".cc"):
            continue
        folder = path.relative_to(library).parts[0]
        source = str(path.relative_to(library).with_suffix(""))
        if folder not in RANK:
            problems.append(f"{path.relative_to(root)}: folder '{folder}' has no layer in scripts/check-layers.py")
            continue
        files += 1
        for number, line in enumerate(path.read_text().splitlines(), 1):
            match = INCLUDE.match(line)
            if not match:
                continue
            includes += 1
            target_path = match.group(1)
            target = target_path.split("/")[0]
            if target == folder:
                if folder == "data":
                    why = data_problem(source, str(pathlib.PurePosixPath(target_path).with_suffix("")))
                    if why:
                        problems.append(f"{path.relative_to(root)}:{number}: {why}")
                continue
            if target not in RANK:
                problems.append(f"{path.relative_to(root)}:{number}: includes unknown folder '{target}'")
            elif RANK[target] > RANK[folder]:
                problems.append(f"{path.relative_to(root)}:{number}: {folder}/ includes {target}/, a higher layer")
            elif RANK[target] == RANK[folder]:
                problems.append(f"{path.relative_to(root)}:{number}: {folder}/ includes {target}/ of the same layer")
    for p in problems:
        print(p)
    if problems:
        print(f"{len(problems)} upward or sideways includes")
        return 1
    print(f"layers ok: {files} files, {includes} library includes, none upwards or sideways")
    return 0


def self_test() -> int:
    with tempfile.TemporaryDirectory() as tmp:
        root = pathlib.Path(tmp)
        for name, text in {
            "seqmatchnet/data/dataset.h": '#include "seqmatchnet/common/x.h"\n#include "seqmatchnet/data/io/b.h"\n',
            "seqmatchnet/model/m.h": '#include "seqmatchnet/train/t.h"\n',   # upwards
            "seqmatchnet/plot/p.h": '#include "seqmatchnet/config/c.h"\n',  # sideways
            "seqmatchnet/data/io/n.h": '#include "seqmatchnet/data/route/r.h"\n',  # upwards inside data/
        }.items():
            (root / name).parent.mkdir(parents=True, exist_ok=True)
            (root / name).write_text(text)
        found = check(root)
    print("self-test:", "caught all three" if found == 1 else "MISSED the planted includes")
    return 0 if found == 1 else 1


def main() -> int:
    if sys.argv[1:] == ["--self-test"]:
        return self_test()
    return check(pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).resolve().parent.parent))


if __name__ == "__main__":
    sys.exit(main())
