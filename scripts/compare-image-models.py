#!/usr/bin/python3
"""Trains the built-in CNN and the linear transform on the same frames and prints one table.

Usage (from the repository root, after scripts/build.sh):
  scripts/compare-image-models.py [--seeds 123,7] [--out runs/compare-image-models]
                                  [--set KEY=VALUE ...] [CONFIG ...]

CONFIG defaults to configs/nordland-64x32.yaml (the linear transform on the patch-normalised
descriptors of data/nordland-64x32) and configs/nordland-64x32-cnn.yaml (the CNN on its pixels), which share their
splits, radii, L and epochs. Every config is trained once per seed (`train CONFIG --set seed=S`,
plus the --set overrides for all of them); the table has test Recall@1/5/20 and PR-AUC at the
evaluation radius, the mean seconds per epoch, and the process's peak resident memory, with the
raw descriptors' sequence-matching row once per config. The table is also written as
OUT/table.md, and everything as OUT/results.json. Python's standard library only.
"""
import argparse
import json
import os
import platform
import subprocess
import sys

BINARY = "build/apps/seqmatchnet"


def cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def train(config: str, seed: int, out: str, overrides: list) -> dict:
    """Runs one training; returns its metrics with the peak RSS (MiB) added."""
    args = [BINARY, "train", config, "--set", f"seed={seed}", "--out", out, "--overwrite"]
    for o in overrides:
        args += ["--set", o]
    print("$ " + " ".join(args), flush=True)
    child = subprocess.Popen(args)
    _, status, usage = os.wait4(child.pid, 0)
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit(f"compare-image-models: {' '.join(args)} failed (exit {os.waitstatus_to_exitcode(status)})")
    with open(os.path.join(out, "metrics.json")) as f:
        metrics = json.load(f)
    metrics["peak_rss_mib"] = usage.ru_maxrss / 1024.0  # Linux reports KiB
    return metrics


def row(name: str, report: dict, seconds: str, memory: str) -> str:
    r = report["recall"]
    auc = report.get("precision_recall", {}).get("auc")
    cells = [name] + [f"{r[n]:.3f}" if n in r else "-" for n in ("1", "5", "20")]
    cells += [f"{auc:.3f}" if auc is not None else "-", seconds, memory]
    return "| " + " | ".join(cells) + " |"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("configs", nargs="*", default=["configs/nordland-64x32.yaml", "configs/nordland-64x32-cnn.yaml"])
    parser.add_argument("--seeds", default="123,7")
    parser.add_argument("--out", default="runs/compare-image-models")
    parser.add_argument("--set", dest="overrides", action="append", default=[])
    a = parser.parse_args()
    if not os.access(BINARY, os.X_OK):
        sys.exit(f"compare-image-models: {BINARY} not found (run scripts/build.sh first, from the repository root)")
    seeds = [int(s) for s in a.seeds.split(",") if s]
    os.makedirs(a.out, exist_ok=True)
    results = []
    for config in a.configs:
        name = os.path.splitext(os.path.basename(config))[0]
        for seed in seeds:
            m = train(config, seed, os.path.join(a.out, f"{name}-seed{seed}"), a.overrides)
            results.append({"config": config, "seed": seed, "metrics": m})
    radius = results[0]["metrics"]["test"]["radius"]
    lines = [f"Test split, radius {radius}, on {cpu_model()} ({os.cpu_count()} cores); overrides: "
             f"{', '.join(a.overrides) or 'none'}", "",
             "| model | R@1 | R@5 | R@20 | PR-AUC | s / epoch | peak memory |", "|---|---|---|---|---|---|---|"]
    raw_done = set()
    for r in results:
        m, name = r["metrics"], os.path.splitext(os.path.basename(r["config"]))[0]
        if name not in raw_done and "sequence" in m.get("raw_baseline", {}):
            lines.append(row(f"raw descriptors of {name}, L = {m['raw_baseline']['sequence']['seq_len']}",
                             m["raw_baseline"]["sequence"], "-", "-"))
            raw_done.add(name)
        lines.append(row(f"{name}, seed {r['seed']}", m["test"], f"{m['seconds_per_epoch']:.1f}",
                         f"{m['peak_rss_mib']:.0f} MiB"))
    table = "\n".join(lines) + "\n"
    print("\n" + table)
    with open(os.path.join(a.out, "table.md"), "w") as f:
        f.write(table)
    with open(os.path.join(a.out, "results.json"), "w") as f:
        json.dump({"cpu": cpu_model(), "overrides": a.overrides, "runs": results}, f, indent=1)


if __name__ == "__main__":
    main()
