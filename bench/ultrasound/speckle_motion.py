#!/usr/bin/env python3
"""Speckle under motion (issue 23): decorrelation curves and the frame cost against another build.

    bench/ultrasound/speckle_motion.py curves [--cli build/plugins/cli/sonovox] [--out DIR]
    bench/ultrasound/speckle_motion.py cost --before OLD/bench_scan --after NEW/bench_scan [--rounds 3]

curves: the issue's liver view of the built-in phantom (convex, 180 mm; linear, 60 mm), scanned with the CLI
  at 2048^2 (pixels well under 1/4 of the axial speckle) and at the default 512^2. For each probe move
  (lateral / axial: 0.1, 0.25, 0.5, 1 mm; elevational: 0.1 .. 6 mm) the NCC of the liver's amplitude
  (log compression undone) with no alignment and after the best sub-pixel shift along the move (in-plane
  moves only); for breathing (probe still, phase 0.30 -> 0.31 and 0.50 -> 0.51, `--rig phantom`) the
  median over 64-px tiles of liver, kidney and spleen of the best local 2-D sub-pixel shift's NCC.
austinman: breathing on AustinMan with its rig (--body, default ../shared/austinman/2mm), anterior liver view,
  rest and arms_raised_90, 1024^2, 40-px tiles.
cost: the two bench_scan binaries alternating, --rounds times each, their static and posed medians.
Needs numpy, scipy and pillow (pip install numpy scipy pillow). Prints JSON.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

import numpy as np
from PIL import Image
from scipy import ndimage

LIVER, KIDNEY, SPLEEN = 108, 88, 188
VIEW = {"convex": dict(depth=180), "linear": dict(depth=60)}


def scan(cli, out_dir, tag, probe, at, size, extra=(), beam="-1,0,0", lateral="0,0,1"):
    out = os.path.join(out_dir, tag + ".png")
    labels = os.path.join(out_dir, tag + "_labels.png")
    cmd = [cli, "scan", "phantom", "--probe", probe, "--at", ",".join(f"{v:.6f}" for v in at), "--beam", beam,
           "--lateral", lateral, "--depth-mm", str(VIEW[probe]["depth"]), "--image", f"{size},{size}", "--out", out,
           "--labels", labels, "--json", *extra]
    j = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)
    img = np.asarray(Image.open(out), dtype=np.float64)
    amp = 10 ** ((img / 255.0 - 1.0) * j["parameters"]["dynamic_range_db"] / 20.0)
    return amp, np.asarray(Image.open(labels)), j


def ncc(a, b, m):
    x = a[m] - a[m].mean()
    y = b[m] - b[m].mean()
    return float((x * y).sum() / np.sqrt((x * x).sum() * (y * y).sum()))


def shifted(a, s, axis):
    i0 = int(np.floor(s))
    f = s - i0
    return (1 - f) * np.roll(a, -i0, axis=axis) + f * np.roll(a, -i0 - 1, axis=axis)


def best_1d(a, b, m, expect, axis):
    return max(ncc(shifted(a, s, axis), b, m) for s in np.arange(expect - 2, expect + 2.001, 0.05))


def best_local(a, b, m, tile=64, reach=6):
    """Median over tiles (mostly inside m) of the best 2-D shift's NCC: integer search, then 0.1 px."""
    out = []
    h, w = a.shape
    for y in range(reach + 1, h - tile - reach - 1, tile):
        for x in range(reach + 1, w - tile - reach - 1, tile):
            mm = m[y:y + tile, x:x + tile]
            if mm.mean() < 0.9:
                continue
            bt = b[y:y + tile, x:x + tile]

            def at(dy, dx):
                iy, ix = int(np.floor(dy)), int(np.floor(dx))
                fy, fx = dy - iy, dx - ix
                p = a[y + iy:y + iy + tile + 1, x + ix:x + ix + tile + 1]
                v = ((1 - fy) * (1 - fx) * p[:-1, :-1] + (1 - fy) * fx * p[:-1, 1:] + fy * (1 - fx) * p[1:, :-1]
                     + fy * fx * p[1:, 1:])
                return ncc(v, bt, mm)

            best, by, bx = max((at(dy, dx), dy, dx) for dy in range(-reach, reach + 1) for dx in range(-reach, reach + 1))
            for dy in np.arange(by - 1, by + 1.001, 0.1):
                for dx in np.arange(bx - 1, bx + 1.001, 0.1):
                    best = max(best, at(dy, dx))
            out.append(best)
    return float(np.median(out)) if out else float("nan"), len(out)


def curves(cli, out_dir):
    res = {}
    for probe in ("convex", "linear"):
        for size in (2048, 512):
            a, la, ja = scan(cli, out_dir, "a", probe, (250.0, -70.0, 1150.0), size, ["--snap-to-skin"])
            at0 = np.array(ja["placement"]["position_mm"]) + np.array([0.0, 0.0137, 0.0291])  # off-grid
            a, la, ja = scan(cli, out_dir, "a", probe, at0, size)
            mmpx = ja["fan"]["mm_per_px"]
            liver = ndimage.binary_erosion(la == LIVER, iterations=max(1, int(2.5 / mmpx)))
            frame = ja["placement"]
            axes = {"lateral": (np.array(frame["lateral"]), 1), "axial": (np.array(frame["beam"]), 0),
                    "elevational": (np.array(frame["elevation"]), None)}
            key = f"{probe} {size}px"
            res[key] = {"mm_per_px": mmpx, "liver_px": int(liver.sum())}
            for name, (vec, axis) in axes.items():
                moves = (0.1, 0.25, 0.5, 1.0) if axis is not None else (0.1, 0.5, 1.0, 1.5, 2.0, 3.0, 6.0)
                rows = []
                for d in moves:
                    b, _, _ = scan(cli, out_dir, "b", probe, at0 + d * vec, size)
                    row = {"move_mm": d, "ncc": round(ncc(a, b, liver), 3)}
                    if axis is not None:
                        row["ncc_aligned"] = round(best_1d(a, b, liver, d / mmpx, axis), 3)
                    rows.append(row)
                res[key][name] = rows
            if probe == "convex":
                rows = []
                # The liver view (liver, kidney) and a left flank view of the spleen, probe still.
                _, _, js = scan(cli, out_dir, "s", probe, (-100.0, 250.0, 1140.0), size, ["--snap-to-skin"], beam="0.3,-1,0.2")
                spleen_at = np.array(js["placement"]["position_mm"]) + np.array([0.0131, 0.0, 0.0173])
                for view_at, beam, organs in ((at0, "-1,0,0", ((LIVER, "liver"), (KIDNEY, "kidney"))),
                                              (spleen_at, "0.3,-1,0.2", ((SPLEEN, "spleen"),))):
                    for p0 in (0.30, 0.50):
                        rig = ["--rig", "phantom", "--breath"]
                        a0, l0, _ = scan(cli, out_dir, "r0", probe, view_at, size, rig + [f"{p0:.2f}"], beam=beam)
                        b0, _, _ = scan(cli, out_dir, "r1", probe, view_at, size, rig + [f"{p0 + 0.01:.2f}"], beam=beam)
                        for label, name in organs:
                            m = ndimage.binary_erosion(l0 == label, iterations=max(1, int(1.5 / mmpx)))
                            med, n = best_local(a0, b0, m, tile=64 if size == 2048 else 24, reach=6 if size == 2048 else 3)
                            rows.append({"phase": f"{p0:.2f}->{p0 + 0.01:.2f}", "organ": name, "tiles": n,
                                         "ncc_local_aligned_median": round(med, 3),
                                         "ncc": round(ncc(a0, b0, m), 3) if m.any() else None})
                res[key]["breathing"] = rows
    return res


def austinman(cli, out_dir, body):
    rows = []
    view = ["--probe", "convex", "--at", "400,269,1330", "--beam", "-1,0,0", "--lateral", "0,0,1", "--snap-to-skin",
            "--depth-mm", "180", "--image", "1024,1024"]

    def one(tag, pose, phase):
        out, lab = os.path.join(out_dir, tag + ".png"), os.path.join(out_dir, tag + "_labels.png")
        subprocess.run([cli, "scan", body, "--rig", "austinman", "--pose", pose, "--breath", f"{phase:.2f}", *view,
                        "--out", out, "--labels", lab], check=True, capture_output=True)
        img = np.asarray(Image.open(out), dtype=np.float64)
        return 10 ** ((img / 255.0 - 1.0) * 3.0), np.asarray(Image.open(lab))  # 60 dB

    for pose in ("rest", "arms_raised_90"):
        for p0 in (0.30, 0.50):
            a, la = one("am0", pose, p0)
            b, _ = one("am1", pose, p0 + 0.01)
            for label, name in ((LIVER, "liver"), (KIDNEY, "kidney"), (SPLEEN, "spleen")):
                med, n = best_local(a, b, ndimage.binary_erosion(la == label, iterations=5), tile=40, reach=8)
                rows.append({"pose": pose, "phase": f"{p0:.2f}->{p0 + 0.01:.2f}", "organ": name, "tiles": n,
                             "ncc_local_aligned_median": None if n == 0 else round(med, 3)})
    return rows


def cost(before, after, rounds, frames):
    runs = {"before": [], "after": []}
    for _ in range(rounds):
        for name, exe in (("before", before), ("after", after)):
            j = json.loads(subprocess.run([exe, "--frames", str(frames)], check=True, capture_output=True, text=True).stdout)
            runs[name].append(j)
    out = {}
    for name, js in runs.items():
        out[name] = {}
        for mode in ("static", "posed"):
            if mode not in js[0]:
                continue
            frame = [j[mode]["median_frame_ms"] for j in js]
            stages = {k: float(np.median([j[mode]["median_gpu_ms"][k] for j in js])) for k in js[0][mode]["median_gpu_ms"]}
            out[name][mode] = {"frame_ms_median": float(np.median(frame)), "frame_ms_runs": frame, "gpu_ms": stages}
    for mode in ("static", "posed"):
        if mode in out["before"] and mode in out["after"]:
            out[f"ratio_{mode}"] = out["after"][mode]["frame_ms_median"] / out["before"][mode]["frame_ms_median"]
    out["load_avg"] = os.getloadavg()
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("what", choices=("curves", "austinman", "cost"))
    ap.add_argument("--body", default="../shared/austinman/2mm")
    ap.add_argument("--cli", default="build/plugins/cli/sonovox")
    ap.add_argument("--out", default=None)
    ap.add_argument("--before")
    ap.add_argument("--after")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--frames", type=int, default=15)
    a = ap.parse_args()
    if a.what == "curves":
        out_dir = a.out or tempfile.mkdtemp(prefix="speckle_motion_")
        os.makedirs(out_dir, exist_ok=True)
        print(json.dumps(curves(a.cli, out_dir), indent=1))
    elif a.what == "austinman":
        out_dir = a.out or tempfile.mkdtemp(prefix="speckle_austinman_")
        os.makedirs(out_dir, exist_ok=True)
        print(json.dumps(austinman(a.cli, out_dir, a.body), indent=1))
    else:
        if not a.before or not a.after:
            sys.exit("cost needs --before and --after (two bench_scan binaries)")
        print(json.dumps(cost(a.before, a.after, a.rounds, a.frames), indent=1))


if __name__ == "__main__":
    main()
