"""ctypes mirror of plugins/capi/include/sonovox/sonovox.h (structs field for field, same order)."""
import ctypes as C
import os
from pathlib import Path

c_double3 = C.c_double * 3
c_double2 = C.c_double * 2

# svx_status
OK, INVALID_ARGUMENT, NOT_FOUND, IO, UNSUPPORTED, OUT_OF_MEMORY, DEVICE_LOST, BUFFER_TOO_SMALL, INTERNAL, TIMEOUT = range(10)
CONTEXT_VALIDATION, CONTEXT_VALIDATION_ENV = 0x1, 0x2
PLACEMENT_SNAP_TO_SKIN = 0x1
PROBE_TYPES = {"convex": 0, "linear": 1, "phased": 2}
MAPPINGS = {"identity": 0, "sphere": 1, "hull": 2, "inverse": 3}
BREATH_MODELS = {"organ_motion": 0, "bone_scale": 1, "none": 2}
MESH_METHODS = {"greedy": 0, "cubes": 1, "mc": 2, "mc_cpu": 3}


class SonovoxError(RuntimeError):
    """A failed libsonovox call: `status` (svx_status name) and the library's message."""

    def __init__(self, status, message):
        super().__init__(f"{status}: {message}")
        self.status = status
        self.message = message


class ContextDesc(C.Structure):
    _fields_ = [("struct_size", C.c_uint32), ("flags", C.c_uint32), ("app_name", C.c_char_p),
                ("device_filter", C.c_char_p), ("vulkan", C.c_void_p)]


class BodyInfo(C.Structure):
    _fields_ = [("struct_size", C.c_uint32), ("reserved", C.c_uint32), ("voxel_mm", C.c_double),
                ("origin_mm", c_double3), ("bbox_mm", C.c_double * 6), ("active_voxels", C.c_uint64)]


class ProbeDesc(C.Structure):
    _fields_ = [("struct_size", C.c_uint32), ("type", C.c_int32), ("radius_mm", C.c_double),
                ("field_of_view_deg", C.c_double), ("width_mm", C.c_double), ("aperture_mm", C.c_double),
                ("depth_mm", C.c_double), ("frequency_mhz", C.c_double), ("gain_db", C.c_double),
                ("tgc_db", C.c_double * 8), ("dynamic_range_db", C.c_double), ("focal_depth_mm", C.c_double),
                ("slice_thickness_mm", C.c_double), ("lines", C.c_uint32), ("samples", C.c_uint32),
                ("elevation_samples", C.c_uint32), ("seed", C.c_uint32), ("image_width", C.c_uint32),
                ("image_height", C.c_uint32), ("bandwidth", C.c_double)]


class Placement(C.Structure):
    _fields_ = [("struct_size", C.c_uint32), ("flags", C.c_uint32), ("position_mm", c_double3),
                ("beam", c_double3), ("lateral", c_double3)]


class SimulatorDesc(C.Structure):
    _fields_ = [("struct_size", C.c_uint32), ("mapping", C.c_int32), ("body", C.c_void_p), ("rig", C.c_void_p)]


class FrameInfo(C.Structure):
    _fields_ = [("struct_size", C.c_uint32), ("width", C.c_uint32), ("height", C.c_uint32), ("lines", C.c_uint32),
                ("samples", C.c_uint32), ("reserved", C.c_uint32), ("position_mm", c_double3), ("beam", c_double3),
                ("lateral", c_double3), ("elevation", c_double3), ("mm_per_px", C.c_double),
                ("apex_px", c_double2), ("radius_px", c_double2), ("angle_deg", c_double2), ("x_px", c_double2),
                ("y_px", c_double2), ("gpu_ms_total", C.c_double)]


class ScanOutput(C.Structure):
    _fields_ = [("struct_size", C.c_uint32), ("reserved", C.c_uint32),
                ("image", C.c_void_p), ("image_size", C.c_size_t), ("labels", C.c_void_p), ("labels_size", C.c_size_t),
                ("mask", C.c_void_p), ("mask_size", C.c_size_t), ("envelope", C.c_void_p),
                ("envelope_size", C.c_size_t), ("info", C.POINTER(FrameInfo))]


class SliceDesc(C.Structure):
    _fields_ = [("struct_size", C.c_uint32), ("width_px", C.c_uint32), ("height_px", C.c_uint32),
                ("reserved", C.c_uint32), ("origin_mm", c_double3), ("normal", c_double3), ("up", c_double3),
                ("pixel_mm", C.c_double)]


class MeshDesc(C.Structure):
    _fields_ = [("struct_size", C.c_uint32), ("method", C.c_int32), ("skin_only", C.c_uint32),
                ("label_count", C.c_uint32), ("labels", C.POINTER(C.c_uint8))]


class MeshStats(C.Structure):
    _fields_ = [("struct_size", C.c_uint32), ("layers", C.c_uint32), ("triangles", C.c_uint64),
                ("vertices", C.c_uint64)]


def library_path():
    """libsonovox.so beside this package, else $SONOVOX_LIBRARY."""
    beside = Path(__file__).resolve().parent / "libsonovox.so"
    if beside.is_file():
        return str(beside)
    env = os.environ.get("SONOVOX_LIBRARY")
    if env:
        if not Path(env).is_file():
            raise OSError(f"SONOVOX_LIBRARY={env}: no such file")
        return env
    raise OSError("libsonovox.so not found: it is neither installed beside the sonovox package "
                  f"({beside}) nor named by the environment variable SONOVOX_LIBRARY")


_P = C.c_void_p
_SIGNATURES = {
    "svx_version": (C.c_uint32, []),
    "svx_version_string": (C.c_char_p, []),
    "svx_status_string": (C.c_char_p, [C.c_int]),
    "svx_last_error": (C.c_char_p, [_P]),
    "svx_context_desc_init": (C.c_int, [C.POINTER(ContextDesc)]),
    "svx_context_create": (C.c_int, [C.POINTER(ContextDesc), C.POINTER(_P)]),
    "svx_context_destroy": (C.c_int, [_P]),
    "svx_body_load": (C.c_int, [_P, C.c_char_p, C.POINTER(_P)]),
    "svx_body_destroy": (C.c_int, [_P]),
    "svx_body_get_info": (C.c_int, [_P, C.POINTER(BodyInfo)]),
    "svx_body_export_mesh": (C.c_int, [_P, C.POINTER(MeshDesc), C.c_char_p, C.POINTER(MeshStats)]),
    "svx_mesh_desc_init": (C.c_int, [C.POINTER(MeshDesc)]),
    "svx_rig_load": (C.c_int, [_P, C.c_char_p, C.POINTER(_P)]),
    "svx_rig_destroy": (C.c_int, [_P]),
    "svx_probe_preset": (C.c_int, [C.c_int, C.POINTER(ProbeDesc)]),
    "svx_placement_init": (C.c_int, [C.POINTER(Placement)]),
    "svx_simulator_desc_init": (C.c_int, [C.POINTER(SimulatorDesc)]),
    "svx_simulator_create": (C.c_int, [_P, C.POINTER(SimulatorDesc), C.POINTER(_P)]),
    "svx_simulator_destroy": (C.c_int, [_P]),
    "svx_simulator_set_pose_json": (C.c_int, [_P, C.c_char_p]),
    "svx_simulator_set_pose_file": (C.c_int, [_P, C.c_char_p]),
    "svx_simulator_set_breath": (C.c_int, [_P, C.c_double, C.c_int]),
    "svx_simulator_set_mapping": (C.c_int, [_P, C.c_int]),
    "svx_simulator_snap_to_skin": (C.c_int, [_P, C.POINTER(Placement), C.c_double, C.POINTER(Placement)]),
    "svx_scan_output_init": (C.c_int, [C.POINTER(ScanOutput)]),
    "svx_simulator_scan": (C.c_int, [_P, C.POINTER(ProbeDesc), C.POINTER(Placement), C.POINTER(ScanOutput)]),
    "svx_simulator_stage_count": (C.c_int, [_P, C.POINTER(C.c_uint32)]),
    "svx_simulator_stage": (C.c_int, [_P, C.c_uint32, C.POINTER(C.c_char_p), C.POINTER(C.c_double)]),
    "svx_slice_desc_init": (C.c_int, [C.POINTER(SliceDesc)]),
    "svx_simulator_slice": (C.c_int, [_P, C.POINTER(SliceDesc), _P, C.c_size_t]),
}

_lib = None


def lib():
    """The loaded library with every function's signature declared (loaded on first use)."""
    global _lib
    if _lib is None:
        handle = C.CDLL(library_path())
        for name, (res, args) in _SIGNATURES.items():
            fn = getattr(handle, name)
            fn.restype = res
            fn.argtypes = args
        _lib = handle
    return _lib


def check(status, ctx=None):
    """Raises SonovoxError with the library's last error text for a failed status."""
    if status != OK:
        L = lib()
        raise SonovoxError(L.svx_status_string(status).decode(), L.svx_last_error(ctx).decode(errors="replace"))


def version():
    """The library's version string, e.g. "0.2.0"."""
    return lib().svx_version_string().decode()
