"""Reads a .db struct file written by seqmatchnet (data/release/db_writer.h) the way
pytorch-NetVlad does, with scipy.io.loadmat, and compares every field with EXPECTED.json.

usage: check_db_struct.py DB EXPECTED.json
EXPECTED.json: {"whichSet": str, "dataset": str, "dbImageFns": [str], "qImageFns": [str],
"numImages": n, "numQueries": n, "posDistThr": x, "posDistSqThr": x, "nonTrivPosDistSqThr": x,
"utmDb": [[...] per dimension], "utmQ": [[...] per dimension]}.
Prints each field and exits 0 when every one equals exactly (names, classes, shapes, values); 1 otherwise.
"""
import json
import sys

import numpy as np
import scipy.io


def text(value) -> str:
    # A MATLAB char row comes back as a 1-element array of str (shape (1,)), '' as an empty array.
    return str(value[0]) if value.size else ""


def main() -> int:
    db_path, expected_path = sys.argv[1], sys.argv[2]
    with open(expected_path, encoding="utf-8") as f:
        expected = json.load(f)
    db = scipy.io.loadmat(db_path, squeeze_me=False)["dbStruct"]
    if db.shape != (1, 1):
        print(f"dbStruct has shape {db.shape}, expected (1, 1)")
        return 1
    s = db[0, 0]
    problems = []
    if set(s.dtype.names) != set(expected):
        problems.append(f"fields {sorted(s.dtype.names)}, expected {sorted(expected)}")
    for name in ("whichSet", "dataset"):
        got = text(s[name])
        print(f"{name}: {got!r}")
        if got != expected[name]:
            problems.append(f"{name} is {got!r}, expected {expected[name]!r}")
    for name in ("dbImageFns", "qImageFns"):
        cell = s[name]
        got = [text(cell[i, 0]) for i in range(cell.shape[0])]
        print(f"{name}: {cell.dtype} {cell.shape} {got}")
        if cell.shape != (len(expected[name]), 1) or got != expected[name]:
            problems.append(f"{name} is {cell.shape} {got}, expected [{len(expected[name])}, 1] {expected[name]}")
    for name in ("numImages", "numQueries", "posDistThr", "posDistSqThr", "nonTrivPosDistSqThr"):
        value = s[name]
        print(f"{name}: {value.dtype} {value.shape} {value.ravel().tolist()}")
        if value.dtype != np.float64 or value.shape != (1, 1) or value[0, 0] != expected[name]:
            problems.append(f"{name} is {value.dtype} {value.shape} {value.ravel().tolist()}, expected double {expected[name]}")
    for name in ("utmDb", "utmQ"):
        value = s[name]
        want = np.array(expected[name], dtype=np.float64)
        print(f"{name}: {value.dtype} {value.shape}")
        if value.dtype != np.float64 or value.shape != want.shape or not np.array_equal(value, want):
            problems.append(f"{name} is {value.dtype} {value.shape}, expected float64 {want.shape} equal to EXPECTED.json")
    for p in problems:
        print(p)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
