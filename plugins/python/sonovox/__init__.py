"""sonovox: B-mode ultrasound of a posable, breathing body, over the C ABI of libsonovox.so."""
from ._capi import SonovoxError, library_path, version
from .simulator import DEFAULT_PLACEMENT, Simulator, probe_preset

__all__ = ["Simulator", "SonovoxError", "probe_preset", "version", "library_path", "DEFAULT_PLACEMENT"]
__version__ = "0.2.0"
