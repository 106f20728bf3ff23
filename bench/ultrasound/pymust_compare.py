#!/usr/bin/env python3
"""Speckle of sonovox against SIMUS (pymust, the Python port of MUST; a linear-acoustics RF simulator no one
here wrote), issue 23.

    bench/ultrasound/pymust_compare.py [--cli build/plugins/cli/sonovox] [--simus-mode focused|plane]
        [--aperture-mm 12] [--focus-mm 45] [--sonovox-extra "ARGS"] [--no-sonovox] [--rotations | --rotations-only]

SIMUS, --simus-mode focused (default): imaged like sonovox's linear probe. The L11-5v (7.6 MHz, pitch 0.30 mm)
with an active sub-aperture of N = round(A / pitch) elements (A = --aperture-mm) centred on the line, transmit
focused at (0, F) (F = --focus-mm), receive DAS with dynamic focusing on the same N elements along the line axis
in F +- 2.5 mm; lines scanned by translating the scatterers by -k dx (dx = 0.05 mm, 121 lines); a random 2-D
phantom (100 per mm^2, Gaussian amplitudes, F +- 4 mm; each line simulates the scatterers within +-4 mm of its
axis). Also: a point scatterer at the focus (pulse-echo -6 dB fractional bandwidth of the RF, axial envelope
FWHM, lateral PSF across the lines, against lambda F / A). --simus-mode plane: the older set-up, one plane
wave, a 2-D phantom (x +-6 mm, z 15-25 mm, --scatterers), DAS onto 128 x 128 (x +-5 mm, z 16-24 mm): receive-only
focusing, so its lateral width is not the probe's.
sonovox: a linear probe with the same frequency and line pitch, focused at --focus-mm in the built-in phantom's
liver (34-60 mm deep in the liver view; 2048^2 image), compared in an 8 mm band about the focus; --sonovox-extra
appends CLI args to its probe args. For both: the intensity autocorrelation FWHM along x and z (where it falls
to 0.5), and the NCC of a lateral move of 0.1, 0.25, 0.5, 1 mm at the same place and after the best shift;
"in FWHM" = the move over each one's own lateral FWHM.
--rotations (focused): the probe turned in the image plane (about its elevation axis, right-handed about the
placement's elevation = lateral x beam, so the beam tips toward -lateral) by 0.25, 0.5, 1, 2 deg through the point
at the focus on the centre line. SIMUS: the scatterers turned the other way about (x = the frame's centre line,
z = F), one frame simulated per angle. sonovox: beam, lateral and position turned about that pivot (the snapped
first placement, no --snap-to-skin). NCC against the first frame: as is (over SIMUS's frame, and the same +-2 x
+-2.5 mm about the pivot in sonovox's liver); aligned, the median over tiles (1.5 x the axial by lateral speckle
FWHM, >= 16 px) of the best 2-D sub-pixel shift searched +-half a FWHM about the rigid turn's shift (its chance
level: ncc_aligned_floor, the same against other speckle); de-rotated, the turned frame mapped back by the known
rigid turn (cubic spline) over the whole window / liver band. Rows under "rotations". --rotations-only: that
without the lateral moves and point scatterer. Needs numpy, scipy, pillow, pymust (pip install numpy scipy pillow
pymust). Prints JSON.
"""
import argparse
import json
import os
import shlex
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


ROTATIONS_DEG = (0.25, 0.5, 1.0, 2.0)


def turned(u, w, deg):
    """Offsets (u lateral, w along the beam) from the pivot of the same tissue seen by the probe turned by deg
    (right-handed about the elevation axis lateral x beam, which the CLI's placement reports: the beam turns toward
    -lateral): u' = u cos + w sin, w' = -u sin + w cos."""
    c, s = np.cos(np.radians(deg)), np.sin(np.radians(deg))
    return u * c + w * s, -u * s + w * c


def turn_shift(deg, pivot_px, px_mm):
    """(y, x) px -> the shift (sy, sx) px with b(p) = a(p + s) of a frame b turned by deg from a (about pivot_px,
    pixels px_mm = (row, col) mm): the inverse of `turned` at b's pixel."""
    def shift(y, x):
        w, u = (y - pivot_px[0]) * px_mm[0], (x - pivot_px[1]) * px_mm[1]
        u0, w0 = turned(u, w, -deg)
        return (w0 - w) / px_mm[0], (u0 - u) / px_mm[1]
    return shift


def best_local_turned(a, b, m, tile, reach, shift):
    """Median over tiles (tile = (rows, cols) px, >= 90 % inside m) of the best 2-D shift's NCC, searched about the
    shift the rigid turn predicts at the tile's centre (`shift`): integer shifts within +-reach = (rows, cols) of it
    (FFT normalised cross-correlation), then 0.1 px steps within +-1 px of the best (bilinear, masked NCC). Like
    speckle_motion.best_local, but rectangular tiles and a search about the turn's shift (about 0 it would need
    +-22 px at the ends of sonovox's band at 2 deg, where tiles of a few speckles find chance matches). Also the
    median |found - predicted| px."""
    from scipy.signal import fftconvolve
    (ty, tx), (ry, rx) = tile, reach
    h, w = a.shape
    best_all, resid = [], []
    for y in range(ry + 2, h - ty - ry - 2, ty):
        for x in range(rx + 2, w - tx - rx - 2, tx):
            mm = m[y:y + ty, x:x + tx]
            if mm.mean() < 0.9:
                continue
            sy, sx = shift(y + (ty - 1) / 2, x + (tx - 1) / 2)
            oy, ox = int(round(sy)), int(round(sx))
            y0, x0 = y + oy - ry, x + ox - rx
            if y0 < 1 or x0 < 1 or y0 + ty + 2 * ry + 2 > h or x0 + tx + 2 * rx + 2 > w:
                continue
            bt = b[y:y + ty, x:x + tx]

            def at(dy, dx):
                return sm.ncc(sm.tile_at(a, y + dy, x + dx, ty, tx), bt, mm)

            win = a[y0:y0 + ty + 2 * ry, x0:x0 + tx + 2 * rx]
            t = bt - bt.mean()
            ones = np.ones_like(t)
            num = fftconvolve(win, t[::-1, ::-1], mode="valid")
            s1 = fftconvolve(win, ones, mode="valid")
            s2 = fftconvolve(win * win, ones, mode="valid")
            score = num / np.sqrt(np.maximum(s2 - s1 * s1 / t.size, 1e-30) * (t * t).sum())
            iy, ix = np.unravel_index(int(np.argmax(score)), score.shape)
            by, bx = oy - ry + iy, ox - rx + ix
            best, arg = at(by, bx), (by, bx)
            for dy in np.arange(by - 1, by + 1.001, 0.1):
                for dx in np.arange(bx - 1, bx + 1.001, 0.1):
                    if abs(dy - oy) <= ry and abs(dx - ox) <= rx:
                        v = at(dy, dx)
                        if v > best:
                            best, arg = v, (dy, dx)
            best_all.append(best)
            resid.append(np.hypot(arg[0] - sy, arg[1] - sx))
    if not best_all:
        return float("nan"), 0, float("nan")
    return float(np.median(best_all)), len(best_all), float(np.median(resid))


def local_params(px_mm, fwhm_mm):
    """rotation_row's tiles (1.5 x the (axial, lateral) speckle FWHM, at least 16 px) and search (+-half a FWHM,
    at least 2 px), (rows, cols) px."""
    fy, fx = fwhm_mm[0] / px_mm[0], fwhm_mm[1] / px_mm[1]
    return ((max(16, int(round(1.5 * fy))), max(16, int(round(1.5 * fx)))),
            (max(2, int(np.ceil(fy / 2))), max(2, int(np.ceil(fx / 2)))))


def aligned_floor(a, m, px_mm, fwhm_mm, rows_mm=2.5):
    """The chance level of rotation_row's ncc_aligned: its tile median of a against a moved rows_mm deeper (other
    speckle), searched about no shift."""
    tile, reach = local_params(px_mm, fwhm_mm)
    return round(best_local_turned(a, np.roll(a, int(round(rows_mm / px_mm[0])), axis=0), m, tile, reach,
                                   lambda y, x: (0.0, 0.0))[0], 3)


def rotation_row(a, b, box, m, deg, pivot_px, px_mm, fwhm_mm):
    """NCCs of frame b (probe turned by deg about pivot_px) against a: as is over `box` (the region about the pivot
    that SIMUS's frame covers); the median over tiles in m of the best local shift's NCC (tiles 1.5 x the speckle FWHM,
    at least 16 px; search +-half a FWHM, at least 2 px, about the turn's shift); and, over m, b de-rotated by the
    known rigid turn (cubic spline) against a (ncc_derotated_box: over box)."""
    tile, reach = local_params(px_mm, fwhm_mm)
    med, n, res = best_local_turned(a, b, m, tile, reach, turn_shift(deg, pivot_px, px_mm))
    yy, xx = np.mgrid[0:a.shape[0], 0:a.shape[1]].astype(np.float64)
    u, w = turned((xx - pivot_px[1]) * px_mm[1], (yy - pivot_px[0]) * px_mm[0], deg)
    ry, rx = w / px_mm[0] + pivot_px[0], u / px_mm[1] + pivot_px[1]
    inside = (m | box) & (ry >= 0) & (ry <= a.shape[0] - 1) & (rx >= 0) & (rx <= a.shape[1] - 1)
    derot = ndimage.map_coordinates(b, [ry, rx], order=3, mode="nearest")
    return {"deg": deg, "ncc": round(sm.ncc(a, b, box), 3), "ncc_aligned": round(med, 3), "tiles": n,
            "tile_px": list(tile), "reach_px": list(reach), "shift_residual_px": round(res, 2),
            "ncc_derotated": round(sm.ncc(a, derot, inside & m), 3),
            "ncc_derotated_box": round(sm.ncc(a, derot, inside & box), 3)}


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


def simus_focused(aperture_mm, focus_mm, density_mm2, line_pitch_mm, lines, window_mm, cut_mm, psf_lines,
                  rotations=(), moves=True):
    """SIMUS imaging like sonovox's linear probe: a focused transmit on a sub-aperture of N = round(A / pitch)
    elements (the L11-5v's other elements off: the simulated array is just those N), dynamic receive focusing on
    the same N elements along the line axis, lines scanned by translating the scatterers by -k * dx.
    rotations (deg): the probe turned in the image plane about the frame's centre at the focus, (x = (lines - 1)
    dx / 2, z = F): the scatterers turned the other way about it (`turned`), one frame simulated per angle (a turn
    is no whole-pitch move); rotation_row's NCCs against the first frame. moves=False: no lateral moves or point."""
    import logging
    import pymust
    from scipy.signal import hilbert
    logging.disable(logging.WARNING)  # SIMUS warns of a frequency step > 1 (see simus_rf)
    param = pymust.getparam("L11-5v")
    param.fs = 4 * param.fc
    param.c = 1540.0
    c, fc = param.c, param.fc
    lam_mm = c / fc * 1e3
    n_el = int(round(aperture_mm / (param.pitch * 1e3)))
    param.Nelements = n_el  # the active sub-aperture, centred on the line (x = 0)
    a_eff_mm = n_el * param.pitch * 1e3
    F = focus_mm * 1e-3
    tx = pymust.txdelay(0.0, F, param)  # transmit focus at (0, F)
    param.TXdelay = tx
    param.fnumber = 0  # receive: all N elements, dynamic focusing (DAS) at every depth
    dz_mm = lam_mm / 8
    zi = (focus_mm + np.arange(-window_mm, window_mm + 1e-9, dz_mm)) * 1e-3
    xi = np.zeros_like(zi)
    zh_mm = window_mm + 1.5  # scatterers' depth range F +- zh
    nt = int(np.ceil(param.fs * 2.5 * np.hypot(F + zh_mm * 1e-3, (cut_mm + a_eff_mm / 2) * 1e-3) / c))
    t_rf = np.arange(nt) / param.fs
    das = {}
    # SIMUS picks its frequency step so that the RF from t = 0 to the farthest echo does not alias in time; every
    # echo here lies in [t_a, t_b] (the phantom's depth band), so a step `step` times coarser still keeps them
    # apart (period > 1.3 (t_b - t_a)): the RF is then rebuilt from SIMUS's spectrum over one period and read
    # at t mod period (amplitude / step: SIMUS scales by its df). Checked against step 1 (3,000 scatterers, step 4):
    # correlation 0.99999996.
    far = np.hypot(F + zh_mm * 1e-3, (cut_mm + a_eff_mm / 2) * 1e-3)
    _, tp = pymust.getpulse(param, 2)
    t_a, t_b = 2 * (F - zh_mm * 1e-3) / c, 2 * far / c + tp[-1] + np.max(tx)
    step = max(1, int(np.floor(2 * (2 * far / c + tp[-1] + np.max(tx)) / (1.3 * (t_b - t_a)))))

    def simus_rf(x_mm, z_mm, amp):
        opt = pymust.utils.Options()
        opt.FrequencyStep = step
        _, spec = pymust.simus(x_mm * 1e-3, z_mm * 1e-3, amp, tx, param, opt)
        nf = int(np.ceil(param.fs / 2 / param.fc * (spec.shape[0] - 1)))
        assert nf / param.fs > 1.2 * (t_b - t_a), "frequency step too coarse"
        rf = np.fft.irfft(np.conj(spec), nf, axis=0)[np.arange(nt) % nf] / step
        rf[(t_rf < t_a - 1e-6) | (t_rf > t_b + 1e-6)] = 0.0  # the other periods' copies
        return rf

    def beamform(rf):
        iq = pymust.rf2iq(rf, param)
        if "m" not in das:
            das["m"] = pymust.dasmtx(iq, xi, zi, tx, param)
        return np.abs(das["m"] @ iq.flatten(order="F"))

    # The phantom: uniform random 2-D scatterers, Gaussian amplitudes, density_mm2 per mm^2.
    rng = np.random.default_rng(1)
    # x: every line's +-cut_mm window (line k sees the scatterers at x - k * dx within +-cut_mm of its axis;
    # farther ones lie in the two-way side lobes beyond the 5th null and are left out of that line's call).
    x0, x1 = -cut_mm - 0.1, (lines - 1) * line_pitch_mm + cut_mm + 0.1
    n_sc = int(round(density_mm2 * (x1 - x0) * 2 * zh_mm))
    xs = rng.uniform(x0, x1, n_sc)
    zs = rng.uniform(focus_mm - zh_mm, focus_mm + zh_mm, n_sc)
    rc = rng.standard_normal(n_sc)

    def frame(x_sc, z_sc=zs):
        cols = []
        for k in range(lines):
            x = x_sc - k * line_pitch_mm
            sel = np.abs(x) <= cut_mm
            cols.append(beamform(simus_rf(x[sel], z_sc[sel], rc[sel])))
        return np.stack(cols, axis=1)  # (depth, line)

    t = time.time()
    e0 = frame(xs)
    seconds = time.time() - t
    per_line = float(np.mean([np.count_nonzero(np.abs(xs - k * line_pitch_mm) <= cut_mm) for k in range(lines)]))
    out = {"mode": "focused", "fc_mhz": fc / 1e6, "pitch_mm": param.pitch * 1e3, "lambda_mm": round(lam_mm, 4),
           "elements": n_el, "aperture_mm": round(a_eff_mm, 2), "focus_mm": focus_mm,
           "lambda_f_over_a_mm": round(lam_mm * focus_mm / a_eff_mm, 4), "line_pitch_mm": line_pitch_mm,
           "lines": lines, "window_mm": [focus_mm - window_mm, focus_mm + window_mm], "depth_step_mm": round(dz_mm, 4),
           "scatterers_per_mm2": density_mm2, "scatterers_per_line": round(per_line), "line_cut_mm": cut_mm,
           "frequency_step": step, "frame_seconds": round(seconds, 1)}
    lat = half_width(e0, 1, line_pitch_mm)
    ax = half_width(e0, 0, dz_mm)
    out.update({"lateral_fwhm_mm": round(lat, 3), "axial_fwhm_mm": round(ax, 3),
                "lateral_fwhm_in_lambda_f_over_a": round(lat / out["lambda_f_over_a_mm"], 3),
                "scatterers_per_cell": round(density_mm2 * lat * ax, 1),
                "envelope_mean": float(e0.mean()), "envelope_sd": float(e0.std()),
                "mean_over_sd": round(float(e0.mean() / e0.std()), 2)})

    if rotations:
        xc = (lines - 1) / 2 * line_pitch_mm
        pivot, px = (window_mm / dz_mm, (lines - 1) / 2), (dz_mm, line_pitch_mm)  # (row, col)
        whole = np.ones_like(e0, dtype=bool)
        out["rotations"], out["ncc_aligned_floor"] = [], aligned_floor(e0, whole, px, (ax, lat))
        for deg in rotations:
            u, w = turned(xs - xc, zs - focus_mm, deg)
            e = frame(xc + u, focus_mm + w)
            out["rotations"].append(rotation_row(e0, e, whole, whole, deg, pivot, px, (ax, lat)))
            print(json.dumps({"simus_rotation": out["rotations"][-1]}), file=sys.stderr, flush=True)
    if not moves:
        out["total_seconds"] = round(time.time() - t, 1)
        return out

    # Lateral moves of the scatterers by d. Scanning by translation makes a move by a whole number m of line
    # pitches exactly the same frame shifted by m lines: "moves" (d = 0.1 .. 1 mm, line pitch 0.05 mm) are that;
    # "moves_offgrid" add r = 0.0137 mm, from a second simulated frame (scatterers moved by r) shifted by m lines.
    mmax = int(round(1.0 / line_pitch_mm)) + 3
    mask = np.zeros_like(e0, dtype=bool)
    mask[:, mmax:lines - 3] = True
    r = 0.0137
    e_r = frame(xs + r)
    out["moves"], out["moves_offgrid"] = [], []
    for d in (0.1, 0.25, 0.5, 1.0):
        m = int(round(d / line_pitch_mm))
        for key, src, dd in (("moves", e0, m * line_pitch_mm), ("moves_offgrid", e_r, m * line_pitch_mm + r)):
            b = np.roll(src, m, axis=1)  # b[:, k] = src[:, k - m]: the scatterers moved by +dd seen from line k
            out[key].append({"move_mm": round(dd, 4), "ncc": round(sm.ncc(e0, b, mask), 3),
                             "ncc_aligned": round(sm.best_1d(e0, b, mask, -dd / line_pitch_mm, 1), 3)})

    # One point scatterer at the focus: the pulse-echo RF spectrum (-6 dB fractional bandwidth), the envelope's
    # axial FWHM (element at the centre, and after DAS along the line), and the lateral PSF across lines.
    rf1 = simus_rf(np.array([0.0]), np.array([focus_mm]), np.array([1.0]))
    e_c = rf1[:, n_el // 2]
    nfft = 16 * len(e_c)
    spec = np.abs(np.fft.rfft(e_c, nfft))
    f = np.fft.rfftfreq(nfft, 1 / param.fs)
    ip = int(np.argmax(spec))
    above = spec >= spec[ip] / 2
    lo, hi = ip, ip
    while lo > 0 and above[lo - 1]:
        lo -= 1
    while hi < len(spec) - 1 and above[hi + 1]:
        hi += 1

    def edge(i0, i1):  # linear interpolation of the -6 dB crossing between bins i0 (above) and i1 (below)
        v0, v1, h = spec[i0], spec[i1], spec[ip] / 2
        return f[i0] + (f[i1] - f[i0]) * (v0 - h) / (v0 - v1)

    f1, f2 = edge(lo, lo - 1), edge(hi, hi + 1)
    env = np.abs(hilbert(e_c))

    def fwhm_1d(v, step):
        i = int(np.argmax(v))
        h = v[i] / 2
        a = i
        while a > 0 and v[a - 1] >= h:
            a -= 1
        b = i
        while b < len(v) - 1 and v[b + 1] >= h:
            b += 1
        if a == 0 or b == len(v) - 1:
            return float("nan")  # the profile does not fall to half within the samples (--psf-lines too few)
        left = a - 1 + (h - v[a - 1]) / (v[a] - v[a - 1])
        right = b + (v[b] - h) / (v[b] - v[b + 1])
        return (right - left) * step

    pz = beamform(rf1)
    out["point"] = {"centre_mhz": round((f1 + f2) / 2e6, 3), "peak_mhz": round(f[ip] / 1e6, 3),
                    "bw6_mhz": [round(f1 / 1e6, 3), round(f2 / 1e6, 3)],
                    "fractional_bandwidth": round((f2 - f1) / ((f1 + f2) / 2), 3),
                    "fractional_bandwidth_over_fc": round((f2 - f1) / fc, 3),
                    "param_bandwidth_pct": param.bandwidth,
                    "axial_env_fwhm_mm_element": round(float(fwhm_1d(env, c / param.fs / 2 * 1e3)), 3),
                    "axial_env_fwhm_mm_das": round(fwhm_1d(pz, dz_mm), 3)}
    xk = (np.arange(psf_lines) - psf_lines // 2) * line_pitch_mm
    prof = []
    for x in xk:
        prof.append(beamform(simus_rf(np.array([-x]), np.array([focus_mm]), np.array([1.0]))).max())
    prof = np.array(prof)
    lat_psf = fwhm_1d(prof, line_pitch_mm)
    out["point"].update({"lateral_psf_amp_fwhm_mm": round(lat_psf, 3),
                         "lateral_psf_amp_fwhm_in_lambda_f_over_a": round(lat_psf / out["lambda_f_over_a_mm"], 3),
                         "lateral_psf_int_fwhm_mm": round(fwhm_1d(prof ** 2, line_pitch_mm), 3)})
    out["total_seconds"] = round(time.time() - t, 1)
    return out


def sonovox(cli, out_dir, fc_mhz, pitch_mm, focus=45.0, extra=(), rotations=(), box_mm=(2.0, 2.5), moves=True):
    """The linear probe in the phantom's liver: the speckle FWHM and lateral moves (moves=False: none). rotations
    (deg): the probe turned about its elevation axis (the placement's; `turned`) through the pivot at the focus on
    its centre line, p = at0 + F beam: beam' = R beam, lateral' = R lateral, at' = p + R (at0 - p) (no
    --snap-to-skin); rotation_row's NCCs against the first frame, as is over +-box_mm = (lateral, depth) about the
    pivot (SIMUS's frame), aligned / de-rotated over the liver band."""
    lines = 128
    # The phantom's liver lies 34-60 mm below the skin in this view: focus there (--focus-mm, default 45), window
    # +-4 mm about it. `extra`: more probe options (--sonovox-extra), appended last so they win.
    probe = ["--probe", "linear", "--frequency-mhz", f"{fc_mhz}", "--lines", str(lines),
             "--depth-mm", str(max(60.0, focus + 15.0)), "--focal-depth-mm", str(focus), "--samples", "1024",
             "--image", "2048,2048", *extra]
    # The linear preset is 38 mm wide over 256 lines; 128 lines over it gives the L11-5v's 0.30 mm pitch.
    base = json.loads(subprocess.run([cli, "scan", "phantom", *probe, "--at", "250,-70,1150", "--beam", "-1,0,0",
                                      "--lateral", "0,0,1", "--snap-to-skin", "--out", os.path.join(out_dir, "s.png"),
                                      "--json"], check=True, capture_output=True, text=True).stdout)
    at0 = np.array(base["placement"]["position_mm"]) + np.array([0.0, 0.0137, 0.0291])
    lat = np.array(base["placement"]["lateral"])
    beam, elev = np.array(base["placement"]["beam"]), np.array(base["placement"]["elevation"])

    def one(tag, at, b=(-1.0, 0.0, 0.0), lt=(0.0, 0.0, 1.0)):
        out, lab = os.path.join(out_dir, tag + ".png"), os.path.join(out_dir, tag + "_labels.png")
        vec = lambda v: ",".join(f"{x:.9f}" for x in v)  # noqa: E731
        j = json.loads(subprocess.run([cli, "scan", "phantom", *probe, "--at", vec(at), "--beam", vec(b),
                                       "--lateral", vec(lt), "--out", out, "--labels", lab, "--json"],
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
    out = {"pitch_mm": round(38.0 / (lines - 1), 3), "fc_mhz": fc_mhz, "focus_mm": focus, "probe_args": probe,
           "mm_per_px": mmpx, "liver_px": int(m.sum()),
           "mean_over_sd": round(float(box[boxm].mean() / box[boxm].std()), 2),
           "lateral_fwhm_mm": round(half_width(np.where(boxm, box, box[boxm].mean()), 1, mmpx), 3),
           "axial_fwhm_mm": round(half_width(np.where(boxm, box, box[boxm].mean()), 0, mmpx), 3), "moves": []}
    if rotations:
        # Turning about the placement's elevation axis e (= lateral x beam): R v = v cos + (e x v) sin (v _|_ e).
        assert np.allclose(elev, np.cross(lat, beam), atol=1e-6), "elevation is not lateral x beam"
        rot = lambda v, d: v * np.cos(np.radians(d)) + np.cross(elev, v) * np.sin(np.radians(d))  # noqa: E731
        pivot_mm = at0 + focus * beam
        pivot = (focus / mmpx + ja["fan"]["y_px"][0], (ja["fan"]["x_px"][0] + ja["fan"]["x_px"][1]) / 2)  # (row, col)
        yy, xx = np.mgrid[0:a.shape[0], 0:a.shape[1]]
        near = m & (np.abs(yy - pivot[0]) * mmpx <= box_mm[1]) & (np.abs(xx - pivot[1]) * mmpx <= box_mm[0])
        out.update({"pivot_mm": [round(v, 4) for v in pivot_mm], "pivot_px": [round(v, 2) for v in pivot],
                    "box_px": int(near.sum()), "rotations": [],
                    "ncc_aligned_floor": aligned_floor(a, m, (mmpx, mmpx), (out["axial_fwhm_mm"], out["lateral_fwhm_mm"]))})
        for deg in rotations:
            b, _, jb = one("r", pivot_mm + rot(at0 - pivot_mm, deg), rot(beam, deg), rot(lat, deg))
            row = rotation_row(a, b, near, m, deg, pivot, (mmpx, mmpx), (out["axial_fwhm_mm"], out["lateral_fwhm_mm"]))
            row["placement"] = jb["placement"]
            out["rotations"].append(row)
            print(json.dumps({"sonovox_rotation": row}), file=sys.stderr, flush=True)
    if not moves:
        return out
    for d in (0.1, 0.25, 0.5, 1.0):
        b, _, _ = one("b", at0 + d * lat)
        out["moves"].append({"move_mm": d, "ncc": round(sm.ncc(a, b, m), 3), "ncc_aligned": round(sm.best_1d(a, b, m, d / mmpx, 1), 3)})
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cli", default="build/plugins/cli/sonovox")
    ap.add_argument("--simus-mode", choices=("plane", "focused"), default="focused")
    ap.add_argument("--scatterers", type=int, default=3000, help="plane: scatterers in the phantom")
    ap.add_argument("--aperture-mm", type=float, default=12.0, help="focused: active aperture A (N = round(A / pitch))")
    ap.add_argument("--focus-mm", type=float, default=45.0, help="focused: transmit focus F; sonovox's focal depth too")
    ap.add_argument("--density", type=float, default=80.0, help="focused: scatterers per mm^2")
    ap.add_argument("--line-pitch-mm", type=float, default=0.05, help="focused: line pitch dx")
    ap.add_argument("--lines", type=int, default=81, help="focused: lines")
    ap.add_argument("--window-mm", type=float, default=2.5, help="focused: depth window F +- this")
    ap.add_argument("--line-cut-mm", type=float, default=4.0, help="focused: scatterers within +- this of a line")
    ap.add_argument("--psf-lines", type=int, default=61, help="focused: lines across the point scatterer")
    ap.add_argument("--sonovox-extra", default="",
                    help='extra CLI args appended to sonovox\'s probe args; write --sonovox-extra="--aperture-mm 12"')
    ap.add_argument("--no-sonovox", action="store_true", help="SIMUS only")
    ap.add_argument("--rotations", action="store_true",
                    help="focused: also the probe turned in plane by 0.25, 0.5, 1, 2 deg (4 more SIMUS frames)")
    ap.add_argument("--rotations-only", action="store_true", help="--rotations without the lateral moves and point")
    ap.add_argument("--out", default=None)
    a = ap.parse_args()
    out_dir = a.out or tempfile.mkdtemp(prefix="pymust_compare_")
    os.makedirs(out_dir, exist_ok=True)
    turns = ROTATIONS_DEG if a.rotations or a.rotations_only else ()
    if turns and a.simus_mode != "focused":
        sys.exit("--rotations needs --simus-mode focused")
    if a.simus_mode == "plane":
        ref = simus(a.scatterers)
    else:
        ref = simus_focused(a.aperture_mm, a.focus_mm, a.density, a.line_pitch_mm, a.lines, a.window_mm, a.line_cut_mm,
                            a.psf_lines, turns, not a.rotations_only)
    res = {"simus": ref}
    if not a.no_sonovox:
        t = time.time()
        # The same aperture on both sides (sonovox's linear preset has 12 mm; --aperture-mm since 0.2).
        extra = (["--aperture-mm", str(a.aperture_mm)] if a.simus_mode == "focused" else []) + shlex.split(a.sonovox_extra)
        box = ((a.lines - 1) / 2 * a.line_pitch_mm, a.window_mm)  # SIMUS's frame about the pivot
        ours = sonovox(a.cli, out_dir, ref["fc_mhz"], ref["pitch_mm"], a.focus_mm, extra, turns, box,
                       not a.rotations_only)
        ours["seconds"] = round(time.time() - t, 1)
        res["sonovox"] = ours
        for k in ("lateral_fwhm_mm", "axial_fwhm_mm", "mean_over_sd"):
            res[f"ratio_{k}"] = round(ours[k] / ref[k], 3)
    for who in ("simus", "sonovox"):
        for key in ("moves", "moves_offgrid"):
            for mv in res.get(who, {}).get(key, []):
                mv["move_in_fwhm"] = round(mv["move_mm"] / res[who]["lateral_fwhm_mm"], 2)
    if turns:
        res["rotations"] = []
        for i, deg in enumerate(turns):
            row = {"deg": deg}
            for who in ("simus", "sonovox"):
                if who in res:
                    r = res[who]["rotations"][i]
                    row.update({f"{who}_ncc": r["ncc"], f"{who}_ncc_aligned": r["ncc_aligned"],
                                f"{who}_ncc_derotated": r["ncc_derotated"],
                                f"{who}_ncc_derotated_box": r["ncc_derotated_box"]})
            res["rotations"].append(row)
    print(json.dumps(res, indent=1, default=float))


if __name__ == "__main__":
    main()
