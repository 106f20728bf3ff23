#!/usr/bin/env python3
"""VTK's peers for bench/mesh/bench_mesh.py, one per process (peak RSS is its own):
    vtk_peers.py flying-edges RAW DX DY DZ   vtkFlyingEdges3D, iso 0.5 on the 0/1 body mask
    vtk_peers.py surface-nets RAW DX DY DZ   vtkSurfaceNets3D over every label present (triangles)
RAW is bench_mesh's export-raw (dense uint8 labels, x fastest, padded by one voxel). Prints JSON.
The peers run at their best: vtkSMPTools on its fastest threaded backend present in the wheel (STDThread,
else TBB, else OpenMP) with every core of the machine; the backend and thread count are in the JSON.
VTK comes from the PyPI wheel for the benchmark only; it is not a dependency of sonovox."""
import json
import os
import resource
import sys
import time

import numpy as np
import vtk
from vtk.util import numpy_support

kind, raw, dims = sys.argv[1], sys.argv[2], [int(v) for v in sys.argv[3:6]]
labels = np.fromfile(raw, dtype=np.uint8)
assert labels.size == dims[0] * dims[1] * dims[2], "raw size does not match dims"


def best_smp_backend():
    """The first threaded vtkSMPTools backend this VTK build has, with all cores; 'Sequential' if none."""
    for name in ("STDThread", "TBB", "OpenMP"):
        if vtk.vtkSMPTools.SetBackend(name) and vtk.vtkSMPTools.GetBackend() == name:
            vtk.vtkSMPTools.Initialize(os.cpu_count() or 1)
            return name
    vtk.vtkSMPTools.SetBackend("Sequential")
    return "Sequential"


backend = best_smp_backend()


def image(values):
    img = vtk.vtkImageData()
    img.SetDimensions(*dims)
    img.GetPointData().SetScalars(numpy_support.numpy_to_vtk(values, deep=False, array_type=vtk.VTK_UNSIGNED_CHAR))
    return img


if kind == "flying-edges":
    mask = (labels != 0).astype(np.uint8)
    alg = vtk.vtkFlyingEdges3D()
    alg.SetInputData(image(mask))
    alg.SetValue(0, 0.5)
    alg.ComputeNormalsOn()
    alg.ComputeGradientsOff()
    alg.ComputeScalarsOff()
else:
    present = np.unique(labels)
    alg = vtk.vtkSurfaceNets3D()
    alg.SetInputData(image(labels))
    for i, g in enumerate(v for v in present if v != 0):
        alg.SetLabel(i, float(g))
    alg.SetOutputMeshTypeToTriangles()
t0 = time.perf_counter()
alg.Update()
seconds = time.perf_counter() - t0
out = alg.GetOutput()
print(json.dumps({"run": kind, "seconds": seconds, "triangles": out.GetNumberOfPolys(),
                  "vertices": out.GetNumberOfPoints(), "vtk": vtk.vtkVersion.GetVTKVersion(),
                  "smp_backend": backend, "threads": vtk.vtkSMPTools.GetEstimatedNumberOfThreads(),
                  "peak_rss_bytes": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024}))
