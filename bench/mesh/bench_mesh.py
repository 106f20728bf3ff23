#!/usr/bin/env python3
"""Benchmark: meshing the AustinMan 1 mm body, sonovox beside VTK (vtkFlyingEdges3D skin, vtkSurfaceNets3D
all labels) and OpenVDB (tools::volumeToMesh skin), each measurement in its own process, one run.
Prints a markdown table (seconds, triangles, peak RSS, ratio to the peer) and the raw JSON.

    python3 bench/mesh/bench_mesh.py [--body ../shared/austinman/1mm] [--build build-mesh] [--python PY]

PY is a Python with the `vtk` wheel (pip install vtk numpy); without it the VTK rows are skipped.
"""
import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

root = Path(__file__).resolve().parent.parent.parent
ap = argparse.ArgumentParser()
ap.add_argument("--body", default=str(root.parent / "shared/austinman/1mm"))
ap.add_argument("--build", default=str(root / "build"))
ap.add_argument("--python", default=sys.executable)
a = ap.parse_args()
exe = Path(a.build) / "bench" / "mesh" / "bench_mesh"


def run(cmd):
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


res = {}
for r in ("mc-skin", "mc-all", "openvdb-skin", "mc-cpu-skin", "greedy-all", "cubes-count"):
    res[r] = run([str(exe), a.body, r])
    print(json.dumps(res[r]), file=sys.stderr)
with tempfile.TemporaryDirectory() as tmp:
    raw = run([str(exe), a.body, "export-raw", f"{tmp}/labels.raw"])
    dims = [str(d) for d in raw["dims"]]
    for r in ("flying-edges", "surface-nets"):
        try:
            res[r] = run([a.python, str(Path(__file__).with_name("vtk_peers.py")), r, f"{tmp}/labels.raw", *dims])
            print(json.dumps(res[r]), file=sys.stderr)
        except subprocess.CalledProcessError as e:
            print(f"{r}: skipped ({e.stderr.strip().splitlines()[-1] if e.stderr else e})", file=sys.stderr)


def row(name, r, peer=None):
    if r not in res:
        return
    x = res[r]
    ratio = ""
    if peer and peer in res:
        ratio = f"{x['seconds'] / res[peer]['seconds']:.2f}x {peer}"
        ratio += f", triangles {100 * (x['triangles'] / res[peer]['triangles'] - 1):+.2f} %"
    gpu = f" (GPU {x['gpu_ms']:.0f} ms)" if "gpu_ms" in x else ""
    print(f"| {name} | {x['seconds']:.2f}{gpu} | {x.get('triangles', x.get('faces', 0)):,} | "
          f"{x['peak_rss_bytes'] / 2**20:,.0f} | {ratio} |")


print("| run | seconds | triangles | peak RSS MiB | ratio |\n|---|---|---|---|---|")
row("sonovox mc skin (GPU)", "mc-skin", "flying-edges")
row("sonovox mc skin (GPU) vs OpenVDB", "mc-skin", "openvdb-skin")
row("sonovox mc all tissues (GPU)", "mc-all", "surface-nets")
row("sonovox mc skin (CPU reference)", "mc-cpu-skin", "flying-edges")
row("sonovox greedy all labels", "greedy-all")
row("sonovox raw cube faces, count", "cubes-count")
row("vtkFlyingEdges3D skin (1 thread)", "flying-edges")
row("vtkSurfaceNets3D all labels", "surface-nets")
row("OpenVDB volumeToMesh skin", "openvdb-skin")
