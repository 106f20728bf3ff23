#!/usr/bin/env python3
"""Speckle of sonovox against SIMUS (pymust, the Python port of MUST; a linear-acoustics RF simulator no one
here wrote), issue 23.

    bench/ultrasound/pymust_compare.py [--cli build/plugins/cli/sonovox] [--scatterers 3000]

SIMUS: the L11-5v (7.6 MHz, pitch 0.30 mm, 128 elements), one plane wave, a random 2-D scatterer phantom
(x +-6 mm, z 15-25 mm), delay-and-sum onto a 128 x 128 grid (x +-5 mm, z 16-24 mm). sonovox: a linear
probe with the same frequency and line pitch, focused at 45 mm in the built-in phantom's liver (which lies
34-60 mm deep in the liver view; 2048^2 image), compared in an 8 mm band about the focus. For both: the intensity autocorrelation FWHM along x and z (where
it falls to 0.5), and the NCC of a lateral move of 0.1, 0.25, 0.5, 1 mm at the same place and after the
best shift. The lateral resolution of the two differs by construction (SIMUS: receive-only focusing of
one plane wave; sonovox: the probe's two-way Gaussian beam, lambda * focus / aperture), so the move
curves are also given against the move in units of each one's lateral FWHM. Needs numpy, scipy, pillow,
pymust (pip install numpy scipy pillow pymust). Prints JSON.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
from PIL import Image
from scipy import ndimage

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import speckle_motion as sm  # noqa: E402  (ncc, shifted, best_1d)


def half_width(img, axis, step_mm):
    """Lag (mm) where the normalised autocovariance of the intensity along `axis` falls to 0.5, times 2."""
    i = img.astype(np.float64) ** 2
    i = i - i.mean()
    n = i.shape[axis]
    prev = 1.0
    c0 = (i * i).mean()
    for lag in range(1, n // 2):
        a = np.take(i, range(0, n - lag), axis=axis)
        b = np.take(i, range(lag, n), axis=axis)
        c = (a * b).mean() / c0
        if c < 0.5:
            return 2.0 * (lag - 1 + (prev - 0.5) / (prev - c)) * step_mm
        prev = c
    return float("nan")


def simus(scatterers):
    import pymust
    param = pymust.getparam("L11-5v")
    param.fs = 4 * param.fc
    rng = np.random.default_rng(1)
    xs = rng.uniform(-6e-3, 6e-3, scatterers)
    zs = rng.uniform(15e-3, 25e-3, scatterers)
    rc = rng.standard_normal(scatterers)
    tx = pymust.txdelay(param, 0)
    xi, zi = np.meshgrid(np.linspace(-5e-3, 5e-3, 128), np.linspace(16e-3, 24e-3, 128))
    dx_px, dz_px = 10.0 / 127, 8.0 / 127

    def envelope(dx):
        rf, _ = pymust.simus(xs + dx, zs, rc, tx, param)
        iq = pymust.rf2iq(rf, param)
        m = pymust.dasmtx(iq, xi, zi, param)
        return np.abs((m @ iq.flatten(order="F")).reshape(xi.shape, order="F"))

    t = time.time()
    e0 = envelope(0.0)
    seconds = time.time() - t
    win = (slice(20, 108), slice(20, 108))
    out = {"frame_seconds": round(seconds, 1), "fc_mhz": param.fc / 1e6, "pitch_mm": param.pitch * 1e3,
           "lateral_fwhm_mm": round(half_width(e0[win], 1, dx_px), 3), "axial_fwhm_mm": round(half_width(e0[win], 0, dz_px), 3),
           "mean_over_sd": round(float(e0[win].mean() / e0[win].std()), 2), "moves": []}
    m = np.zeros_like(e0, dtype=bool)
    m[20:108, 20:100] = True
    for d in (0.1, 0.25, 0.5, 1.0):
        e = envelope(d * 1e-3)
        out["moves"].append({"move_mm": d, "ncc": round(sm.ncc(e0, e, m), 3),
                             # the scatterers moved by +d: e(x) = e0(x - d)
                             "ncc_aligned": round(sm.best_1d(e0, e, m, -d / dx_px, 1), 3)})
    return out


def sonovox(cli, out_dir, fc_mhz, pitch_mm):
    lines = 128
    # The phantom's liver lies 34-60 mm below the skin in this view: focus there, window +-4 mm about it.
    focus = 45.0
    probe = ["--probe", "linear", "--frequency-mhz", f"{fc_mhz}", "--lines", str(lines), "--depth-mm", "60",
             "--focal-depth-mm", str(focus), "--samples", "1024", "--image", "2048,2048"]
    # The linear preset is 38 mm wide over 256 lines; 128 lines over it gives the L11-5v's 0.30 mm pitch.
    base = json.loads(subprocess.run([cli, "scan", "phantom", *probe, "--at", "250,-70,1150", "--beam", "-1,0,0",
                                      "--lateral", "0,0,1", "--snap-to-skin", "--out", os.path.join(out_dir, "s.png"),
                                      "--json"], check=True, capture_output=True, text=True).stdout)
    at0 = np.array(base["placement"]["position_mm"]) + np.array([0.0, 0.0137, 0.0291])
    lat = np.array(base["placement"]["lateral"])

    def one(tag, at):
        out, lab = os.path.join(out_dir, tag + ".png"), os.path.join(out_dir, tag + "_labels.png")
        j = json.loads(subprocess.run([cli, "scan", "phantom", *probe, "--at", ",".join(f"{v:.6f}" for v in at),
                                       "--beam", "-1,0,0", "--lateral", "0,0,1", "--out", out, "--labels", lab, "--json"],
                                      check=True, capture_output=True, text=True).stdout)
        img = np.asarray(Image.open(out), dtype=np.float64)
        return 10 ** ((img / 255.0 - 1.0) * 3.0), np.asarray(Image.open(lab)), j  # 60 dB

    a, la, ja = one("a", at0)
    mmpx = ja["fan"]["mm_per_px"]
    liver = ndimage.binary_erosion(la == sm.LIVER, iterations=int(1.5 / mmpx))
    # A depth band 8 mm deep about the focus (SIMUS's window is 8 mm deep too), inside the liver.
    rows = (np.arange(a.shape[0]) - ja["fan"]["y_px"][0]) * mmpx  # depth below the face (linear: y_px[0])
    band = (rows >= focus - 4) & (rows <= focus + 4)
    m = liver & band[:, None]
    ys, xs = np.nonzero(m)
    box = a[ys.min():ys.max() + 1, xs.min():xs.max() + 1]
    boxm = m[ys.min():ys.max() + 1, xs.min():xs.max() + 1]
    out = {"pitch_mm": round(38.0 / (lines - 1), 3), "fc_mhz": fc_mhz, "mm_per_px": mmpx, "liver_px": int(m.sum()),
           "lateral_fwhm_mm": round(half_width(np.where(boxm, box, box[boxm].mean()), 1, mmpx), 3),
           "axial_fwhm_mm": round(half_width(np.where(boxm, box, box[boxm].mean()), 0, mmpx), 3), "moves": []}
    for d in (0.1, 0.25, 0.5, 1.0):
        b, _, _ = one("b", at0 + d * lat)
        out["moves"].append({"move_mm": d, "ncc": round(sm.ncc(a, b, m), 3), "ncc_aligned": round(sm.best_1d(a, b, m, d / mmpx, 1), 3)})
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cli", default="build/plugins/cli/sonovox")
    ap.add_argument("--scatterers", type=int, default=3000)
    ap.add_argument("--out", default=None)
    a = ap.parse_args()
    out_dir = a.out or tempfile.mkdtemp(prefix="pymust_compare_")
    os.makedirs(out_dir, exist_ok=True)
    ref = simus(a.scatterers)
    ours = sonovox(a.cli, out_dir, ref["fc_mhz"], ref["pitch_mm"])
    res = {"simus": ref, "sonovox": ours}
    for k in ("lateral_fwhm_mm", "axial_fwhm_mm"):
        res[f"ratio_{k}"] = round(ours[k] / ref[k], 3)
    for who in ("simus", "sonovox"):
        for mv in res[who]["moves"]:
            mv["move_in_fwhm"] = round(mv["move_mm"] / res[who]["lateral_fwhm_mm"], 2)
    print(json.dumps(res, indent=1))


if __name__ == "__main__":
    main()
