#!/usr/bin/env python3
"""Posed vs rest-pose `sonovox batch` throughput, side by side in one run (issue 21's speed target).

Alternates `sonovox batch phantom --random N --seed S` (rest pose, identity mapping) and the same with
`--rig phantom` (random shipped poses and breathing phases, inverse mapping) R times each; full-size frames
(256 lines x 1024 samples -> 512 x 512, image + labels PNGs written as `batch` writes them). Per run it reads the
index's render_seconds and first_frame_seconds (the first frame carries each pipeline's first use: llvmpipe
compiles a shader at its first dispatch) and reports the steady frames/s = (N - 1) / (render - first) and the
first frame's seconds; medians over the runs, the posed/rest ratio of the medians and the median of the
per-round ratios (each round runs rest then posed back to back, so a load change hits both) on stdout as JSON.

  bench/batch/posed_vs_rest.py [--cli build/plugins/cli/sonovox] [--frames 20] [--runs 3] [--seed 7]
"""
import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path


def one(cli, rig, frames, seed, out):
    shutil.rmtree(out, ignore_errors=True)
    args = [cli, "batch", "phantom", "--random", str(frames), "--seed", str(seed), "--out", str(out)]
    if rig:
        args += ["--rig", "phantom"]
    env = dict(os.environ)
    env.pop("SONOVOX_VALIDATION", None)  # a benchmark runs without the validation layer
    p = subprocess.run(args, capture_output=True, text=True, env=env)
    if p.returncode != 0:
        sys.exit(f"{' '.join(args)} failed ({p.returncode}): {p.stderr[-2000:]}")
    idx = json.loads((Path(out) / "index.json").read_text())
    render, first = idx["render_seconds"], idx["first_frame_seconds"]
    return {"fps": (frames - 1) / max(render - first, 1e-9), "first_frame_s": first, "render_s": render}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cli", default="build/plugins/cli/sonovox")
    ap.add_argument("--frames", type=int, default=20)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--seed", type=int, default=7)
    a = ap.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="sonovox_posed_vs_rest_"))
    runs = {"rest": [], "posed": []}
    one(a.cli, True, 2, a.seed, tmp / "warm")  # fills the shader cache (a fresh machine compiles for minutes)
    for _ in range(a.runs):
        for kind in ("rest", "posed"):
            runs[kind].append(one(a.cli, kind == "posed", a.frames, a.seed, tmp / kind))
    shutil.rmtree(tmp, ignore_errors=True)
    med = {k: {m: statistics.median(r[m] for r in v) for m in ("fps", "first_frame_s")} for k, v in runs.items()}
    print(json.dumps({"frames": a.frames, "runs": runs, "median": med,
                      "posed_over_rest_fps": med["posed"]["fps"] / med["rest"]["fps"],
                      "posed_over_rest_fps_per_round": statistics.median(
                          p["fps"] / r["fps"] for r, p in zip(runs["rest"], runs["posed"])),
                      "loadavg": os.getloadavg()}, indent=1))


if __name__ == "__main__":
    main()
