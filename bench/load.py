#!/usr/bin/env python3
"""Benchmark: load the AustinMan 1 mm PNG stack into the sparse grid, beside a dense uint8 array of the
same data, measured in the same run (alternating, N repeats each). Prints medians and ratios.

    python3 bench/load.py [--folder ../shared/austinman/1mm] [--repeats 5] [--build build]
"""
import argparse
import json
import statistics
import subprocess
import sys
from pathlib import Path

root = Path(__file__).resolve().parent.parent
ap = argparse.ArgumentParser()
ap.add_argument("--folder", default=str(root.parent / "shared/austinman/1mm"))
ap.add_argument("--repeats", type=int, default=5)
ap.add_argument("--build", default=str(root / "build"))
a = ap.parse_args()
exe = Path(a.build) / "bench" / "bench_load"
if not exe.exists():
    sys.exit(f"{exe} not found: run scripts/build first")

runs = {"grid": [], "dense": []}
for i in range(a.repeats):
    for mode in ("grid", "dense"):
        out = subprocess.run([str(exe), mode, a.folder], check=True, capture_output=True, text=True).stdout
        runs[mode].append(json.loads(out))

def med(mode, key):
    return statistics.median(r[key] for r in runs[mode])

print(f"folder {a.folder}, {a.repeats} runs each, medians")
print(f"{'':8} {'seconds':>9} {'peak RSS MB':>12} {'data MB':>9} {'active voxels':>14}")
for mode in ("grid", "dense"):
    print(f"{mode:8} {med(mode, 'seconds'):9.3f} {med(mode, 'peak_rss_bytes') / 1e6:12.1f} "
          f"{med(mode, 'data_bytes') / 1e6:9.1f} {int(med(mode, 'active_voxels')):14d}")
print(f"ratio grid/dense: time {med('grid', 'seconds') / med('dense', 'seconds'):.2f}, "
      f"peak RSS {med('grid', 'peak_rss_bytes') / med('dense', 'peak_rss_bytes'):.2f}, "
      f"data {med('grid', 'data_bytes') / med('dense', 'data_bytes'):.3f}")
print("all grid seconds:", " ".join(f"{r['seconds']:.3f}" for r in runs["grid"]))
assert runs["grid"][0]["active_voxels"] == runs["dense"][0]["active_voxels"], "grid and dense disagree"
