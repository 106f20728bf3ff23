#!/usr/bin/env python3
"""Benchmark: meshing the AustinMan 1 mm body, sonovox beside VTK (vtkFlyingEdges3D skin, vtkSurfaceNets3D
all labels) and OpenVDB (tools::volumeToMesh skin), each measurement in its own process, one run.
Prints a markdown table (seconds, triangles, peak RSS, ratio to the peer) and the raw JSON.

    python3 bench/mesh/bench_mesh.py [--body ../shared/austinman/1mm] [--build build-mesh] [--python PY]
    python3 bench/mesh/bench_mesh.py --skin-rounds 5 ...   # the skin only: sonovox, OpenVDB and
                                                           # vtkFlyingEdges3D alternating, medians
    python3 bench/mesh/bench_mesh.py --all-rounds 3 ...    # all tissues: sonovox and vtkSurfaceNets3D alternating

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
ap.add_argument("--skin-rounds", type=int, default=0,
                help="only the skin: this many alternating rounds of sonovox mc, OpenVDB and vtkFlyingEdges3D")
ap.add_argument("--all-rounds", type=int, default=0,
                help="only all tissue surfaces: this many alternating rounds of sonovox mc and vtkSurfaceNets3D")
a = ap.parse_args()
exe = Path(a.build) / "bench" / "mesh" / "bench_mesh"


def run(cmd):
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def alternate(n, runs):
    """n rounds of the runs, one after another in each round; `runs(raw, dims)` names each run's command
    (raw: the body's labels exported for VTK, dims: its size)."""
    with tempfile.TemporaryDirectory() as tmp:
        raw = run([str(exe), a.body, "export-raw", f"{tmp}/labels.raw"])
        cmds = runs(f"{tmp}/labels.raw", [str(d) for d in raw["dims"]])
        rounds = []
        for i in range(n):
            r = {k: run(c) for k, c in cmds.items()}
            rounds.append(r)
            print(json.dumps(r), file=sys.stderr)
    return rounds


def vtk(peer, raw, dims):
    return [a.python, str(Path(__file__).with_name("vtk_peers.py")), peer, raw, *dims]


def skin_rounds(n):
    """Alternating rounds of the three skin meshers on a quiet machine; medians and their ratios."""
    import statistics
    rounds = alternate(n, lambda raw, dims: {"mc-skin": [str(exe), a.body, "mc-skin"],
                                             "openvdb-skin": [str(exe), a.body, "openvdb-skin"],
                                             "flying-edges": vtk("flying-edges", raw, dims)})
    print("| round | sonovox mc skin s [GPU ms] | OpenVDB volumeToMesh s | vtkFlyingEdges3D s |\n|---|---|---|---|")
    for i, r in enumerate(rounds):
        print(f"| {i + 1} | {r['mc-skin']['seconds']:.3f} [{r['mc-skin']['gpu_ms']:.0f}] | "
              f"{r['openvdb-skin']['seconds']:.3f} | {r['flying-edges']['seconds']:.3f} |")
    med = {k: statistics.median(r[k]["seconds"] for r in rounds) for k in rounds[0]}
    tri = {k: rounds[0][k]["triangles"] for k in rounds[0]}
    print(f"| median | {med['mc-skin']:.3f} | {med['openvdb-skin']:.3f} | {med['flying-edges']:.3f} |")
    faster = min(("openvdb-skin", "flying-edges"), key=lambda k: med[k])
    print(f"\nsonovox / {faster} (the faster peer): {med['mc-skin'] / med[faster]:.2f}x; "
          f"/ OpenVDB {med['mc-skin'] / med['openvdb-skin']:.2f}x, / vtkFlyingEdges3D "
          f"{med['mc-skin'] / med['flying-edges']:.2f}x; triangles {tri['mc-skin']:,} vs vtkFlyingEdges3D "
          f"{tri['flying-edges']:,} ({100 * (tri['mc-skin'] / tri['flying-edges'] - 1):+.3f} %), "
          f"OpenVDB {tri['openvdb-skin']:,}; peak RSS MiB {rounds[0]['mc-skin']['peak_rss_bytes'] / 2**20:,.0f} / "
          f"{rounds[0]['openvdb-skin']['peak_rss_bytes'] / 2**20:,.0f} / {rounds[0]['flying-edges']['peak_rss_bytes'] / 2**20:,.0f}; "
          f"OpenVDB on TBB with {rounds[0]['openvdb-skin'].get('threads')} threads, vtkFlyingEdges3D on "
          f"{rounds[0]['flying-edges'].get('smp_backend')} with {rounds[0]['flying-edges'].get('threads')} threads")


def all_rounds(n):
    """Alternating rounds of sonovox's all-tissue marching cubes and vtkSurfaceNets3D; medians, ratio."""
    import statistics
    rounds = alternate(n, lambda raw, dims: {"mc-all": [str(exe), a.body, "mc-all"],
                                             "surface-nets": vtk("surface-nets", raw, dims)})
    print("| round | sonovox mc all tissues s [GPU ms] | vtkSurfaceNets3D s |\n|---|---|---|")
    for i, r in enumerate(rounds):
        print(f"| {i + 1} | {r['mc-all']['seconds']:.3f} [{r['mc-all']['gpu_ms']:.0f}] | {r['surface-nets']['seconds']:.3f} |")
    med = {k: statistics.median(r[k]["seconds"] for r in rounds) for k in rounds[0]}
    ratios = sorted(r["mc-all"]["seconds"] / r["surface-nets"]["seconds"] for r in rounds)
    print(f"| median | {med['mc-all']:.3f} | {med['surface-nets']:.3f} |")
    print(f"\nsonovox / vtkSurfaceNets3D: {med['mc-all'] / med['surface-nets']:.2f}x (medians; per-round ratios "
          f"{ratios[0]:.2f}-{ratios[-1]:.2f}x); triangles {rounds[0]['mc-all']['triangles']:,} vs "
          f"{rounds[0]['surface-nets']['triangles']:,}; peak RSS MiB {rounds[0]['mc-all']['peak_rss_bytes'] / 2**20:,.0f} / "
          f"{rounds[0]['surface-nets']['peak_rss_bytes'] / 2**20:,.0f}; vtkSurfaceNets3D on "
          f"{rounds[0]['surface-nets'].get('smp_backend')} with {rounds[0]['surface-nets'].get('threads')} threads")


if a.skin_rounds:
    skin_rounds(a.skin_rounds)
    sys.exit(0)
if a.all_rounds:
    all_rounds(a.all_rounds)
    sys.exit(0)

res = {}
for r in ("mc-skin", "mc-all", "openvdb-skin", "mc-cpu-skin", "greedy-all", "cubes-count"):
    res[r] = run([str(exe), a.body, r])
    print(json.dumps(res[r]), file=sys.stderr)
with tempfile.TemporaryDirectory() as tmp:
    raw = run([str(exe), a.body, "export-raw", f"{tmp}/labels.raw"])
    dims = [str(d) for d in raw["dims"]]
    for r in ("flying-edges", "surface-nets"):
        try:
            res[r] = run(vtk(r, f"{tmp}/labels.raw", dims))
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
def threads(r):
    x = res.get(r, {})
    return f"{x.get('smp_backend', 'TBB')}, {x.get('threads', '?')} threads"


row(f"vtkFlyingEdges3D skin ({threads('flying-edges')})", "flying-edges")
row(f"vtkSurfaceNets3D all labels ({threads('surface-nets')})", "surface-nets")
row(f"OpenVDB volumeToMesh skin ({threads('openvdb-skin')})", "openvdb-skin")
