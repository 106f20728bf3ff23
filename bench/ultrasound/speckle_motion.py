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
austinman: AustinMan with its rig (--body, default ../shared/austinman/2mm; --rig, default austinman): anterior
  liver view, right-flank kidney view, left-flank spleen view (AUSTINMAN_VIEWS); rest and arms_raised_90; breathing
  0.30 -> 0.31 and 0.50 -> 0.51 and 1 degree steps of the chest joint about its x axis (a sideways bend) and its y
  axis (a forward bend), probe still (snapped to the skin in the first frame, held there for the second);
  2048^2, 5 mm (56 px) tiles searched +-20 px.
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


def tile_at(a, y, x, th, tw):
    """The th x tw tile of a whose corner is at the sub-pixel position (y, x), bilinearly interpolated."""
    iy, ix = int(np.floor(y)), int(np.floor(x))
    fy, fx = y - iy, x - ix
    p = a[iy:iy + th + 1, ix:ix + tw + 1]
    return (1 - fy) * (1 - fx) * p[:-1, :-1] + (1 - fy) * fx * p[:-1, 1:] + fy * (1 - fx) * p[1:, :-1] + fy * fx * p[1:, 1:]


def best_local(a, b, m, tile=64, reach=6):
    """Median over tiles (mostly inside m) of the best 2-D shift's NCC: the integer shift within +-reach px from
    the normalised cross-correlation (FFT), then 0.1 px steps within +-1 px of it (bilinear, masked NCC)."""
    from scipy.signal import fftconvolve
    out = []
    h, w = a.shape
    for y in range(reach + 1, h - tile - reach - 1, tile):
        for x in range(reach + 1, w - tile - reach - 1, tile):
            mm = m[y:y + tile, x:x + tile]
            if mm.mean() < 0.9:
                continue
            bt = b[y:y + tile, x:x + tile]

            def at(dy, dx):
                return ncc(tile_at(a, y + dy, x + dx, tile, tile), bt, mm)

            win = a[y - reach:y + tile + reach, x - reach:x + tile + reach]
            t = bt - bt.mean()
            num = fftconvolve(win, t[::-1, ::-1], mode="valid")
            ones = np.ones_like(t)
            s1 = fftconvolve(win, ones, mode="valid")
            s2 = fftconvolve(win * win, ones, mode="valid")
            var = np.maximum(s2 - s1 * s1 / t.size, 1e-30)
            score = num / np.sqrt(var * (t * t).sum())
            iy, ix = np.unravel_index(int(np.argmax(score)), score.shape)
            by, bx = iy - reach, ix - reach
            best = at(by, bx)
            for dy in np.arange(by - 1, by + 1.001, 0.1):
                for dx in np.arange(bx - 1, bx + 1.001, 0.1):
                    if -reach <= dy <= reach and -reach <= dx <= reach:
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


# AustinMan views (convex, 180 mm, 1024^2; --snap-to-skin; the beam from the skin toward the organ's centroid from
# `sonovox landmarks`, mm, +x anterior, +y left, +z superior). Liver: anterior. Kidney (right, centroid 311.5, 272.9,
# 1247.4): right flank, beam +y, lateral along the kidney's long axis (-0.45, 0.16, 0.88) less its beam part, so the
# view is its coronal long axis; +15 dB gain (a deep, hypoechoic organ: half its pixels are under the 60 dB floor at
# 0 dB). Spleen (centroid 278.5, 435.9, 1331.0): left flank, beam -y, lateral along its long axis (0.45, 0.68, -0.57)
# less the beam part; +10 dB. The rays from the centroids to those skin points cross no bone, lung or gas in the
# centroid's axial slice (the sector's edges do: ribs, lung). The liver view's plane sits 0.37 mm off a voxel face
# (y = 269 is one: there the nearest-voxel labels of the whole plane flip with any tiny move) and takes +20 dB (at
# 0 dB 27-57 % of its liver pixels below 45 mm depth lie under the 60 dB floor, which makes the NCC meaningless).
AUSTINMAN_VIEWS = (
    ("liver", ["--at", "400,269.37,1330", "--beam", "-1,0,0", "--lateral", "0,0,1", "--gain-db", "20"], ((LIVER, "liver"),)),
    ("kidney", ["--at", "312,194,1247", "--beam", "0,1,0", "--lateral", "-0.455,0,0.891", "--gain-db", "15"],
     ((KIDNEY, "kidney"),)),
    ("spleen", ["--at", "278,491,1331", "--beam", "0,-1,0", "--lateral", "0.62,0,-0.785", "--gain-db", "10"],
     ((SPLEEN, "spleen"),)),
)
POSE_JOINTS = {"rest": {}, "arms_raised_90": {"upper_arm.L": {"euler_deg": [90, 0, 0]},
                                              "upper_arm.R": {"euler_deg": [-90, 0, 0]}}}


def austinman(cli, out_dir, body, rig="austinman", poses=None):
    """Per view, pose and step: the median over 5 mm tiles of the organ (eroded 10 px) of the NCC after each tile's
    best 2-D sub-pixel shift (ncc: as is, over the whole organ). The probe is snapped to the skin in the first frame
    and held at that placement for the second ("probe still": a face riding the skin would add its own move).
    Steps: breath 0.30 -> 0.31 and 0.50 -> 0.51, and the chest joint turned by 1 degree about its x axis (a sideways
    bend: for the sagittal liver view mostly out of the image plane) and its y axis (a forward bend: in the liver
    view's plane), at breath 0.30; pose files written to out_dir."""
    rows = []
    common = ["--probe", "convex", "--depth-mm", "180", "--image", "2048,2048"]
    bent = {}
    for pose, joints in POSE_JOINTS.items():
        for axis, euler in (("x", [1, 0, 0]), ("y", [0, 1, 0])):
            path = os.path.join(out_dir, f"{pose}_chest1{axis}.json")
            with open(path, "w") as f:
                json.dump({"name": f"{pose}_chest1{axis}", "joints": {**joints, "chest": {"euler_deg": euler}}}, f)
            bent[pose, axis] = path

    def one(tag, view, pose, phase, at=None):
        out, lab = os.path.join(out_dir, tag + ".png"), os.path.join(out_dir, tag + "_labels.png")
        place = ["--snap-to-skin"] if at is None else ["--at", ",".join(f"{v:.6f}" for v in at)]
        args = list(view)
        if at is not None:  # the held placement replaces the view's start point
            k = args.index("--at")
            del args[k:k + 2]
        j = json.loads(subprocess.run([cli, "scan", body, "--rig", rig, "--pose", pose, "--breath", f"{phase:.2f}",
                                       *common, *args, *place, "--out", out, "--labels", lab, "--json"],
                                      check=True, capture_output=True, text=True).stdout)
        img = np.asarray(Image.open(out), dtype=np.float64)
        db = j["parameters"]["dynamic_range_db"]
        return 10 ** ((img / 255.0 - 1.0) * db / 20.0), np.asarray(Image.open(lab)), img, j

    for vname, view, organs in AUSTINMAN_VIEWS:
        for pose in poses or POSE_JOINTS:
            steps = [(f"breath {p0:.2f}->{p0 + 0.01:.2f}", pose, p0, pose, p0 + 0.01) for p0 in (0.30, 0.50)]
            steps += [(f"chest 0->1 deg about {axis} (breath 0.30)", pose, 0.30, bent[pose, axis], 0.30) for axis in "xy"]
            for si, (what, pose0, ph0, pose1, ph1) in enumerate(steps):
                tag = f"{vname}_{pose}_{si}"
                a, la, raw, ja = one(tag + "_a", view, pose0, ph0)
                held = ja["placement"]["position_mm"]
                b, _, _, _ = one(tag + "_b", view, pose1, ph1, at=held)
                for label, name in organs:
                    m = ndimage.binary_erosion(la == label, iterations=10)
                    med, n = best_local(a, b, m, tile=56, reach=20)
                    rows.append({"view": vname, "pose": pose, "step": what, "organ": name, "organ_px": int(m.sum()),
                                 "tiles": n, "ncc_local_aligned_median": None if n == 0 else round(med, 3),
                                 "ncc": round(ncc(a, b, m), 3) if m.any() else None,
                                 "floor_frac": round(float((raw[m] == 0).mean()), 3) if m.any() else None,
                                 "sat_frac": round(float((raw[m] == 255).mean()), 3) if m.any() else None,
                                 "probe_at": [round(v, 3) for v in held],
                                 "image": os.path.join(out_dir, tag + "_a.png")}, )
                print(json.dumps(rows[-1]), file=sys.stderr, flush=True)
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
    ap.add_argument("--rig", default="austinman", help="austinman: the rig (a name or a .gltf)")
    ap.add_argument("--poses", default=",".join(POSE_JOINTS), help="austinman: comma-separated, of " + ", ".join(POSE_JOINTS))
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
        poses = a.poses.split(",")
        unknown = [p for p in poses if p not in POSE_JOINTS]
        if unknown:
            sys.exit(f"--poses: unknown {', '.join(unknown)} (known: {', '.join(POSE_JOINTS)})")
        print(json.dumps(austinman(a.cli, out_dir, a.body, a.rig, poses), indent=1))
    else:
        if not a.before or not a.after:
            sys.exit("cost needs --before and --after (two bench_scan binaries)")
        print(json.dumps(cost(a.before, a.after, a.rounds, a.frames), indent=1))


if __name__ == "__main__":
    main()
