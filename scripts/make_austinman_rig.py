#!/usr/bin/env python3
"""Places the humanoid rig's joints (sonovox/rig/skeleton.h humanoid_joint_names) at AustinMan's real joints
and writes assets/rigs/austinman.gltf through `sonovox rig` (the rig format is the engine's own).

    scripts/make_austinman_rig.py [--data ../shared/austinman/2mm] [--sonovox build/plugins/cli/sonovox]
                                  [--out assets/rigs/austinman.gltf]

Reads the 2 mm PNG label slices (python3 + numpy; PNGs decoded with zlib), in the LabelVolume's world frame
(engine/volume/png_stack.cpp: voxel (col, row, slice k) at (col, row, first_number + k) * voxel_mm, i.e.
x = anterior, y = left, z = up, mm). Joints:
  - limbs: a first guess from the limb's own bone cross-sections at the anthropometric height (knee at the
    tibio-femoral gap, ankle at the talocrural gap, femoral head over the femur, humeral head at the top of
    the humerus, elbow and wrist in the arm's most lateral bone cluster), refined by mean shift on the bone
    voxels (labels 84 cortical / 92 marrow) within 20 mm;
  - spine: centroids of the vertebral bodies (bone near the midline, behind the trunk's centre) at L5/S1,
    L2/L3, T12/L1 and C7/T1, and the atlanto-occipital joint;
  - tails: finger tips, toe tips, the skull's vertex.
Breathing: the diaphragm's dome top is the highest liver voxel; the trunk ellipse is measured at the chest.
Writes only the .gltf (joint coordinates); nothing of the data goes into the repository.
"""
import argparse
import json
import os
import struct
import subprocess
import sys
import tempfile
import zlib
from multiprocessing import Pool

import numpy as np

BONE = (84, 92)
LIVER = 108


def decode_png(path):
    data = open(path, 'rb').read()
    pos, idat, w = 8, [], None
    while pos < len(data):
        n, = struct.unpack('>I', data[pos:pos + 4])
        kind = data[pos + 4:pos + 8]
        body = data[pos + 8:pos + 8 + n]
        if kind == b'IHDR':
            w, h, depth, ctype, _, _, interlace = struct.unpack('>IIBBBBB', body)
            if depth != 8 or ctype != 0 or interlace:
                raise SystemExit(f'{path}: expected 8-bit gray, not interlaced')
        elif kind == b'IDAT':
            idat.append(body)
        pos += 12 + n
    raw = np.frombuffer(zlib.decompress(b''.join(idat)), dtype=np.uint8).reshape(h, w + 1)
    out = np.zeros((h, w), dtype=np.uint8)
    prev = np.zeros(w, dtype=np.int32)
    for r in range(h):
        f, line = raw[r, 0], raw[r, 1:].astype(np.int32)
        if f == 0:
            cur = line
        elif f == 1:
            cur = np.cumsum(line) % 256
        elif f == 2:
            cur = (line + prev) % 256
        else:
            cur = np.zeros(w, dtype=np.int32)
            a = 0
            lp = prev.tolist()
            ll = line.tolist()
            cl = [0] * w
            for i in range(w):
                b = lp[i]
                c = lp[i - 1] if i else 0
                if f == 3:
                    v = (ll[i] + ((a + b) >> 1)) & 255
                else:
                    p = a + b - c
                    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                    pr = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                    v = (ll[i] + pr) & 255
                cl[i] = v
                a = v
            cur = np.array(cl, dtype=np.int32)
        out[r] = cur
        prev = cur
    return out


def load_volume(folder):
    files = sorted((int(f[:-4]), f) for f in os.listdir(folder) if f.endswith('.png'))
    with Pool(max(1, os.cpu_count() or 1)) as pool:
        slices = pool.map(decode_png, [os.path.join(folder, f) for _, f in files])
    vol = np.stack(slices)  # [k][row][col]
    voxel = files[1][0] - files[0][0]
    return vol, float(voxel), float(files[0][0])


class Body:
    def __init__(self, vol, voxel, z0):
        self.v, self.s, self.z0 = vol, voxel, z0
        self.bone = np.isin(vol, BONE)
        self.body = vol != 0

    def k(self, z):
        return int(round((z - self.z0) / self.s))

    def world(self, k, row, col):
        return np.array([col * self.s, row * self.s, self.z0 + k * self.s])

    def points(self, mask, k0, k1):
        """World points (N x 3) of mask voxels in slices k0..k1."""
        k0, k1 = max(k0, 0), min(k1, mask.shape[0] - 1)
        kk, rr, cc = np.nonzero(mask[k0:k1 + 1])
        return np.stack([cc * self.s, rr * self.s, self.z0 + (kk + k0) * self.s], axis=1)

    def bone_near(self, p, radius):
        pts = self.points(self.bone, self.k(p[2] - radius), self.k(p[2] + radius))
        return pts[np.linalg.norm(pts - p, axis=1) <= radius]

    def mean_shift(self, p, radius=20.0, iters=8):
        p = np.asarray(p, dtype=float)
        for _ in range(iters):
            near = self.bone_near(p, radius)
            if len(near) == 0:
                break
            p = near.mean(axis=0)
        return p

    def label(self, p):
        k, r, c = self.k(p[2]), int(round(p[1] / self.s)), int(round(p[0] / self.s))
        return int(self.v[k, r, c])


def find_joints(b):
    zs = np.nonzero(b.body.any(axis=(1, 2)))[0]
    z_floor, z_top = b.z0 + zs[0] * b.s, b.z0 + zs[-1] * b.s
    H = z_top - z_floor
    at = lambda f: z_floor + f * H
    # Midline and trunk centre from the body at the chest.
    chest = b.points(b.body, b.k(at(0.72)), b.k(at(0.72)))
    y_mid = 0.5 * (chest[:, 1].min() + chest[:, 1].max())
    trunk = chest[np.abs(chest[:, 1] - y_mid) < 30]
    x_mid = 0.5 * (trunk[:, 0].min() + trunk[:, 0].max())
    J = {}

    def spine_at(z):  # vertebral body: bone near the midline, behind the trunk's centre, the most anterior blob
        pts = b.points(b.bone, b.k(z) - 2, b.k(z) + 2)
        pts = pts[(np.abs(pts[:, 1] - y_mid) < 22) & (pts[:, 0] < x_mid + 20)]
        if len(pts) == 0:
            raise SystemExit(f'no vertebra near z = {z:.0f}')
        front = pts[pts[:, 0] > np.percentile(pts[:, 0], 55)]  # the body, not the spinous process
        return b.mean_shift(front.mean(axis=0), 12.0)

    J['spine_lower'] = spine_at(at(0.575))
    J['spine_upper'] = spine_at(at(0.636))
    J['chest'] = spine_at(at(0.675))
    J['neck'] = spine_at(at(0.846))
    head = spine_at(at(0.905))
    J['head'] = head
    top = b.points(b.body, b.k(z_top) - 1, b.k(z_top))
    J['head_end'] = np.array([top[:, 0].mean(), top[:, 1].mean(), z_top - 2 * b.s])

    for side, sfx in ((1, '.L'), (-1, '.R')):
        def lateral(pts):
            return side * (pts[:, 1] - y_mid)

        # Legs: bone of this side below the pelvis.
        def leg_bone(z, dz=2):
            pts = b.points(b.bone, b.k(z) - dz, b.k(z) + dz)
            lat = lateral(pts)
            return pts[(lat > 20) & (lat < 220)]

        def gap_height(z_lo, z_hi):  # the slice of least bone area between two bone ends (the joint space)
            best, best_z = None, None
            for z in np.arange(z_lo, z_hi, b.s):
                n = len(leg_bone(z, 0))
                if n and (best is None or n < best):
                    best, best_z = n, z
            return best_z

        zk = gap_height(at(0.25), at(0.31))
        J['shin' + sfx] = b.mean_shift(leg_bone(zk, 3).mean(axis=0), 20.0)
        za = gap_height(at(0.035), at(0.065))
        above = leg_bone(za + 6, 2)
        J['foot' + sfx] = b.mean_shift(above.mean(axis=0), 14.0)
        # Femoral head: up the femur shaft to the hip height, then medially into the head.
        shaft = leg_bone(at(0.45), 2)
        hip_z = at(0.52)
        near = leg_bone(hip_z, 3)
        near = near[np.abs(lateral(near) - (lateral(shaft).mean() - 25)) < 35]
        J['thigh' + sfx] = b.mean_shift(near.mean(axis=0), 20.0)
        # Toe tips: the most anterior body voxels of this foot near the floor.
        foot = b.points(b.body, b.k(z_floor), b.k(z_floor + 40))
        foot = foot[lateral(foot) > 20]
        tip = foot[foot[:, 0] > np.percentile(foot[:, 0], 99.5)]
        J['foot_end' + sfx] = np.array([tip[:, 0].mean() - 4, tip[:, 1].mean(), tip[:, 2].mean()])

        # Arms: the most lateral bone cluster at a height.
        def arm_bone(z, dz=2):
            pts = b.points(b.bone, b.k(z) - dz, b.k(z) + dz)
            lat = lateral(pts)
            pts, lat = pts[lat > 0], lat[lat > 0]
            order = np.sort(lat)
            gaps = np.nonzero(np.diff(order) > 12)[0]
            cut = order[gaps[-1] + 1] if len(gaps) else order[0]
            return pts[lat >= cut]

        # The arm: from the humeral head, follow the arm's bone down slice by slice (AustinMan's forearms
        # reach forward and in, hands on the groin); the wrist is 62 % of the way from the elbow to the end
        # of the bone track (forearm ~ 0.62 of forearm + hand), the finger tips where the track ends.
        shoulder = b.mean_shift(arm_bone(at(0.805), 3).mean(axis=0), 20.0)
        J['upper_arm' + sfx] = shoulder
        track, p = [], shoulder.copy()
        for k in range(b.k(shoulder[2]) - 10, 0, -1):
            pts = b.points(b.bone, k, k)
            near = pts[np.linalg.norm(pts[:, :2] - p[:2], axis=1) < 22]
            if len(near) < 2:
                break
            p = np.array([near[:, 0].mean(), near[:, 1].mean(), b.z0 + k * b.s])
            track.append(p)
        track = np.array(track)
        seg = np.linalg.norm(np.diff(track, axis=0), axis=1)
        along = np.concatenate([[0], np.cumsum(seg)])
        def at_len(d):
            return track[min(np.searchsorted(along, d), len(track) - 1)]
        # Elbow: the arm's most lateral bone at elbow height (humeral epicondyles), placed on the track.
        elbow = b.mean_shift(arm_bone(at(0.628), 3).mean(axis=0), 18.0)
        elbow_d = along[np.argmin(np.linalg.norm(track - elbow, axis=1))]
        J['forearm' + sfx] = elbow
        end_d = along[-1]
        J['hand' + sfx] = b.mean_shift(at_len(elbow_d + 0.62 * (end_d - elbow_d)), 10.0)
        J['hand_end' + sfx] = track[-1]
        # Sternoclavicular joint: bone beside the midline in front, at the top of the sternum.
        sc_z = at(0.825)
        pts = b.points(b.bone, b.k(sc_z) - 3, b.k(sc_z) + 3)
        lat = lateral(pts)
        pts = pts[(lat > 12) & (lat < 45) & (pts[:, 0] > x_mid)]
        J['clavicle' + sfx] = b.mean_shift(pts.mean(axis=0), 10.0)

    # Root: the sacrum, on the spine between the hips' and L5/S1's heights.
    J['pelvis'] = spine_at(0.5 * (0.5 * (J['thigh.L'][2] + J['thigh.R'][2]) + J['spine_lower'][2]))

    # Breathing: diaphragm dome top = highest liver voxel; trunk ellipse at the diaphragm.
    liver = np.nonzero((b.v == LIVER).any(axis=(1, 2)))[0]
    diaphragm_z = b.z0 + liver[-1] * b.s
    ribs = b.points(b.bone, b.k(diaphragm_z - 30) - 2, b.k(diaphragm_z - 30) + 2)
    shoulder_half = 0.5 * abs(J['upper_arm.L'][1] - J['upper_arm.R'][1])
    ribs = ribs[np.abs(ribs[:, 1] - y_mid) < 0.8 * shoulder_half]
    wall = b.points(b.body, b.k(diaphragm_z - 30), b.k(diaphragm_z - 30))
    wall = wall[np.abs(wall[:, 1] - y_mid) < 30]
    breathing = {
        'diaphragm_z_mm': float(diaphragm_z),
        'trunk_center_x_mm': float(0.5 * (wall[:, 0].min() + wall[:, 0].max())),
        'trunk_center_y_mm': float(y_mid),
        'trunk_half_depth_mm': float(0.5 * (wall[:, 0].max() - wall[:, 0].min())),
        'trunk_half_width_mm': float(np.abs(ribs[:, 1] - y_mid).max() + 12),
    }
    return J, breathing, H


def main():
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--data', default=os.path.join(root, '..', 'shared', 'austinman', '2mm'))
    ap.add_argument('--sonovox', default=os.path.join(root, 'build', 'plugins', 'cli', 'sonovox'))
    ap.add_argument('--out', default=os.path.join(root, 'assets', 'rigs', 'austinman.gltf'))
    ap.add_argument('--print', action='store_true', help='print the joints and their labels')
    ap.add_argument('--cache', help='keep the decoded slices in this .npz (outside the repository) for reruns')
    args = ap.parse_args()
    if args.cache and os.path.exists(args.cache):
        c = np.load(args.cache)
        vol, voxel, z0 = c['vol'], float(c['voxel']), float(c['z0'])
    else:
        vol, voxel, z0 = load_volume(args.data)
        if args.cache:
            np.savez(args.cache, vol=vol, voxel=voxel, z0=z0)
    b = Body(vol, voxel, z0)
    joints, breathing, H = find_joints(b)
    for name, p in sorted(joints.items()):
        if args.print:
            print(f'{name:12s} ({p[0]:7.1f}, {p[1]:7.1f}, {p[2]:7.1f}) label {b.label(p)}')
    spec = {'name': 'austinman',
            'source': f'generated: scripts/make_austinman_rig.py from {os.path.basename(os.path.normpath(args.data))} '
                      f'AustinMan v2.6 labels (height {H:.0f} mm)',
            'joints': {n: [float(c) for c in p] for n, p in joints.items()},
            'breathing': breathing}
    if not os.path.exists(args.sonovox):
        print(json.dumps(spec, indent=1))
        raise SystemExit(f'{args.sonovox} not found: build it (scripts/build sonovox) or pass --sonovox')
    with tempfile.NamedTemporaryFile('w', suffix='.json', delete=False) as f:
        json.dump(spec, f, indent=1)
        tmp = f.name
    try:
        subprocess.run([args.sonovox, 'rig', 'make', '--joints', tmp, '--out', args.out], check=True)
    finally:
        os.unlink(tmp)


if __name__ == '__main__':
    sys.exit(main())
