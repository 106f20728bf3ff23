"""Simulator: a body (and optionally a rig) on a Vulkan device, scanned with a virtual probe."""
import ctypes as C
import json
import math

import numpy as np

from . import _capi as K

# The default view (scripts/demo's liver view): a convex probe on the right upper quadrant, beam posterior,
# image plane sagittal, slid onto the skin. Body frame: +x anterior, +y left, +z up (mm).
DEFAULT_PLACEMENT = {"position_mm": (250.0, -70.0, 1150.0), "beam": (-1.0, 0.0, 0.0), "lateral": (0.0, 0.0, 1.0),
                     "snap_to_skin": True}
DEFAULT_DEPTH_MM = 180.0

_PROBE_FIELDS = {name for name, _ in K.ProbeDesc._fields_} - {"struct_size", "type"}


def probe_preset(probe_type="convex"):
    """The preset of a probe type ("convex", "linear", "phased") as a dict of every ProbeDesc field."""
    return _probe_to_dict(_preset(probe_type))


def _preset(probe_type):
    if probe_type not in K.PROBE_TYPES:
        raise ValueError(f"probe type {probe_type!r}: expected one of {sorted(K.PROBE_TYPES)}")
    d = K.ProbeDesc()
    d.struct_size = C.sizeof(K.ProbeDesc)
    K.check(K.lib().svx_probe_preset(K.PROBE_TYPES[probe_type], C.byref(d)))
    return d


def _probe_to_dict(d):
    out = {"type": {v: k for k, v in K.PROBE_TYPES.items()}[d.type]}
    for name in sorted(_PROBE_FIELDS):
        v = getattr(d, name)
        out[name] = list(v) if name == "tgc_db" else v
    return out


def _probe_desc(probe):
    if probe is None:  # the default view's probe: the convex preset, deep enough for the liver
        d = _preset("convex")
        d.depth_mm = DEFAULT_DEPTH_MM
        return d
    probe = dict(probe)
    d = _preset(probe.pop("type", "convex"))
    if "image_size" in probe:
        d.image_width, d.image_height = (int(v) for v in probe.pop("image_size"))
    for name, value in probe.items():
        if name not in _PROBE_FIELDS:
            raise ValueError(f"probe field {name!r}: expected one of {sorted(_PROBE_FIELDS | {'type', 'image_size'})}")
        if name == "tgc_db":
            values = list(value)
            if len(values) != 8:
                raise ValueError(f"tgc_db needs 8 values, got {len(values)}")
            d.tgc_db = (C.c_double * 8)(*values)
        elif isinstance(getattr(d, name), int):
            if int(value) != value or value < 0:
                raise ValueError(f"probe field {name!r} must be a non-negative integer, got {value!r}")
            setattr(d, name, int(value))
        else:
            setattr(d, name, float(value))
    return d


def _vec3(name, v):
    try:
        x = [float(c) for c in v]
    except TypeError:
        raise ValueError(f"{name} must be three numbers, got {v!r}") from None
    if len(x) != 3:
        raise ValueError(f"{name} must be three numbers, got {v!r}")
    return K.c_double3(*x)


def _placement(placement):
    p = dict(DEFAULT_PLACEMENT if placement is None else placement)
    unknown = set(p) - {"position_mm", "beam", "lateral", "snap_to_skin"}
    if unknown:
        raise ValueError(f"placement keys {sorted(unknown)}: expected position_mm, beam, lateral, snap_to_skin")
    d = K.Placement()
    K.lib().svx_placement_init(C.byref(d))
    if "position_mm" in p:
        d.position_mm = _vec3("position_mm", p["position_mm"])
    if "beam" in p:
        d.beam = _vec3("beam", p["beam"])
    if "lateral" in p:
        d.lateral = _vec3("lateral", p["lateral"])
    d.flags = K.PLACEMENT_SNAP_TO_SKIN if p.get("snap_to_skin", False) else 0
    return d


def _ptr(a):
    return C.c_void_p(a.ctypes.data)


class Simulator:
    """A body (and optionally a rig) ready to scan.

    body: "phantom", "phantom:VOXEL_MM", a folder of PNG label slices or a .vdb file.
    rig: None (rest pose only), "phantom" (the built-in phantom's rig) or a .gltf/.glb path.
    mapping: how posed points find rest tissue ("inverse", "hull", "sphere").
    validation: turn the Vulkan validation layer on (None: env SONOVOX_VALIDATION decides).
    """

    def __init__(self, body="phantom", rig=None, *, mapping="inverse", validation=None, device=None):
        L = K.lib()
        self._ctx = self._body = self._rig = self._sim = None
        cd = K.ContextDesc()
        L.svx_context_desc_init(C.byref(cd))
        if validation is not None:
            cd.flags = K.CONTEXT_VALIDATION if validation else 0
        cd.app_name = b"sonovox-python"
        if device:
            cd.device_filter = str(device).encode()
        ctx = C.c_void_p()
        K.check(L.svx_context_create(C.byref(cd), C.byref(ctx)))
        self._ctx = ctx
        try:
            handle = C.c_void_p()
            self._check(L.svx_body_load(self._ctx, str(body).encode(), C.byref(handle)))
            self._body = handle
            if rig is not None:
                handle = C.c_void_p()
                self._check(L.svx_rig_load(self._ctx, str(rig).encode(), C.byref(handle)))
                self._rig = handle
            sd = K.SimulatorDesc()
            L.svx_simulator_desc_init(C.byref(sd))
            sd.body = self._body
            sd.rig = self._rig
            sd.mapping = self._mapping(mapping)
            handle = C.c_void_p()
            self._check(L.svx_simulator_create(self._ctx, C.byref(sd), C.byref(handle)))
            self._sim = handle
        except Exception:
            self.close()
            raise
        self.frame_info = None

    # -- lifetime ---------------------------------------------------------------------------------
    def close(self):
        """Frees the simulator, rig, body and context (also done on garbage collection)."""
        L = K._lib
        if L is None:
            return
        for attr, fn in (("_sim", L.svx_simulator_destroy), ("_rig", L.svx_rig_destroy),
                         ("_body", L.svx_body_destroy), ("_ctx", L.svx_context_destroy)):
            h = getattr(self, attr, None)
            if h:
                fn(h)
            setattr(self, attr, None)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass

    def _check(self, status):
        K.check(status, self._ctx)

    @staticmethod
    def _mapping(mode):
        if mode not in K.MAPPINGS:
            raise ValueError(f"mapping {mode!r}: expected one of {sorted(K.MAPPINGS)}")
        return K.MAPPINGS[mode]

    # -- body -------------------------------------------------------------------------------------
    @property
    def body_info(self):
        """voxel_mm, origin_mm, bbox_mm ((min xyz), (max xyz)), active_voxels."""
        i = K.BodyInfo()
        i.struct_size = C.sizeof(K.BodyInfo)
        self._check(K.lib().svx_body_get_info(self._body, C.byref(i)))
        return {"voxel_mm": i.voxel_mm, "origin_mm": tuple(i.origin_mm),
                "bbox_mm": (tuple(i.bbox_mm[0:3]), tuple(i.bbox_mm[3:6])), "active_voxels": i.active_voxels}

    def set_pose(self, pose=None):
        """A pose: a dict (assets/poses JSON form), JSON text, a file path or a shipped pose's name; None: rest."""
        L = K.lib()
        if pose is None:
            self._check(L.svx_simulator_set_pose_json(self._sim, None))
        elif isinstance(pose, dict):
            self._check(L.svx_simulator_set_pose_json(self._sim, json.dumps(pose).encode()))
        elif isinstance(pose, str) and pose.lstrip().startswith("{"):
            self._check(L.svx_simulator_set_pose_json(self._sim, pose.encode()))
        else:
            self._check(L.svx_simulator_set_pose_file(self._sim, str(pose).encode()))

    def set_breath(self, phase, model="organ_motion"):
        """Breathing phase (0..1 over a cycle, wraps; 0.5 = full inhalation)."""
        if model not in K.BREATH_MODELS:
            raise ValueError(f"breath model {model!r}: expected one of {sorted(K.BREATH_MODELS)}")
        self._check(K.lib().svx_simulator_set_breath(self._sim, float(phase), K.BREATH_MODELS[model]))

    def set_mapping(self, mode):
        self._check(K.lib().svx_simulator_set_mapping(self._sim, self._mapping(mode)))

    # -- imaging ----------------------------------------------------------------------------------
    def snap_to_skin(self, placement):
        """The placement slid along its beam onto the skin."""
        src = _placement(placement)
        dst = K.Placement()
        dst.struct_size = C.sizeof(K.Placement)
        self._check(K.lib().svx_simulator_snap_to_skin(self._sim, C.byref(src), 0.0, C.byref(dst)))
        return {"position_mm": tuple(dst.position_mm), "beam": tuple(dst.beam), "lateral": tuple(dst.lateral)}

    def scan(self, probe=None, placement=None, *, envelope=True, mask=False):
        """One B-mode frame -> (image, labels, envelope) as numpy arrays.

        probe: None (convex preset, 180 mm deep) or a dict: "type" ("convex" | "linear" | "phased") and any
        ProbeDesc field (depth_mm, frequency_mhz, bandwidth, gain_db, tgc_db[8], dynamic_range_db, focal_depth_mm,
        lines, samples, seed, image_width, image_height or image_size=(w, h), ...).
        placement: None (DEFAULT_PLACEMENT: on the skin over the liver) or a dict with position_mm, beam,
        lateral (posed-space mm) and snap_to_skin.
        image, labels: uint8 (height, width); envelope: float32 (lines, samples) or None. With mask=True a
        fourth array, the fan mask, is returned. self.frame_info holds the probe frame and fan geometry.
        """
        d = _probe_desc(probe)
        p = _placement(placement)
        shape = (d.image_height, d.image_width)
        image = np.zeros(shape, np.uint8)
        labels = np.zeros(shape, np.uint8)
        fan = np.zeros(shape, np.uint8) if mask else None
        env = np.zeros((d.lines, d.samples), np.float32) if envelope else None
        info = K.FrameInfo()
        info.struct_size = C.sizeof(K.FrameInfo)
        out = K.ScanOutput()
        K.lib().svx_scan_output_init(C.byref(out))
        out.image, out.image_size = _ptr(image), image.size
        out.labels, out.labels_size = _ptr(labels), labels.size
        if fan is not None:
            out.mask, out.mask_size = _ptr(fan), fan.size
        if env is not None:
            out.envelope, out.envelope_size = _ptr(env), env.size
        out.info = C.pointer(info)
        self._check(K.lib().svx_simulator_scan(self._sim, C.byref(d), C.byref(p), C.byref(out)))
        self.frame_info = {
            "position_mm": tuple(info.position_mm), "beam": tuple(info.beam), "lateral": tuple(info.lateral),
            "elevation": tuple(info.elevation), "mm_per_px": info.mm_per_px, "apex_px": tuple(info.apex_px),
            "radius_px": tuple(info.radius_px), "angle_deg": tuple(info.angle_deg), "x_px": tuple(info.x_px),
            "y_px": tuple(info.y_px), "gpu_ms_total": info.gpu_ms_total, "probe": _probe_to_dict(d)}
        return (image, labels, env, fan) if mask else (image, labels, env)

    @property
    def timings(self):
        """The last scan's stage times in ms: GPU stages, then host_scan (wall time of the call)."""
        L = K.lib()
        n = C.c_uint32()
        self._check(L.svx_simulator_stage_count(self._sim, C.byref(n)))
        out = {}
        for k in range(n.value):
            name, ms = C.c_char_p(), C.c_double()
            self._check(L.svx_simulator_stage(self._sim, k, C.byref(name), C.byref(ms)))
            out[name.value.decode()] = ms.value
        return out

    def slice(self, origin_mm=(0.0, 0.0, 900.0), normal=(1.0, 0.0, 0.0), up=(0.0, 0.0, 1.0), size=(256, 256),
              pixel_mm=1.0):
        """Tissue labels of a plane in any orientation: uint8 (height, width), row 0 at the top (`up`)."""
        d = K.SliceDesc()
        K.lib().svx_slice_desc_init(C.byref(d))
        d.origin_mm = _vec3("origin_mm", origin_mm)
        d.normal = _vec3("normal", normal)
        d.up = _vec3("up", up)
        w, h = (int(v) for v in size)
        if w <= 0 or h <= 0:
            raise ValueError(f"size must be two positive integers, got {size!r}")
        d.width_px, d.height_px = w, h
        if not math.isfinite(float(pixel_mm)):
            raise ValueError("pixel_mm must be finite")
        d.pixel_mm = float(pixel_mm)
        labels = np.zeros((h, w), np.uint8)
        self._check(K.lib().svx_simulator_slice(self._sim, C.byref(d), _ptr(labels), labels.size))
        return labels

    def export_mesh(self, path, method="greedy", labels=None):
        """Meshes the rest body (skin, or tissue `labels`; [] = every label) into .glb/.ply; returns stats."""
        if method not in K.MESH_METHODS:
            raise ValueError(f"mesh method {method!r}: expected one of {sorted(K.MESH_METHODS)}")
        d = K.MeshDesc()
        K.lib().svx_mesh_desc_init(C.byref(d))
        d.method = K.MESH_METHODS[method]
        keep = None
        if labels is not None:
            d.skin_only = 0
            keep = (C.c_uint8 * max(1, len(labels)))(*labels)
            d.label_count = len(labels)
            d.labels = C.cast(keep, C.POINTER(C.c_uint8))
        s = K.MeshStats()
        s.struct_size = C.sizeof(K.MeshStats)
        self._check(K.lib().svx_body_export_mesh(self._body, C.byref(d), str(path).encode(), C.byref(s)))
        return {"layers": s.layers, "triangles": s.triangles, "vertices": s.vertices}
