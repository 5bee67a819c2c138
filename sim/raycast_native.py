"""The camera's per-pixel ray casting in C++ (cpp_nodes/render, `libsar_raycast.so`), loaded with
ctypes: the same depth and face codes as sim.camera's numpy caster, which stays the reference
(tests/unit/test_sim_raycast_native.py compares them) and the fallback.

The library is built by `./sar setup` (catkin) into catkin_ws/devel/lib/sar/; `SAR_RAYCAST_LIB`
names another file, `SAR_RAYCAST_LIB=numpy` turns it off. Without it the simulator says so once
and renders with numpy (about 5 times slower per frame).
"""
from __future__ import annotations

import ctypes
import os
import sys
from pathlib import Path

import numpy as np

VERSION = 3
MODE_EMPTY, MODE_ROOM, MODE_FLOOR = 0, 1, 2
DEFAULT_PATH = Path(__file__).resolve().parents[1] / "catkin_ws/devel/lib/sar/libsar_raycast.so"

_lib = None
_tried = False
_dbl = ctypes.POINTER(ctypes.c_double)
_i32 = ctypes.POINTER(ctypes.c_int32)
_f32 = ctypes.POINTER(ctypes.c_float)
_u8 = ctypes.POINTER(ctypes.c_uint8)


def library_path() -> Path | None:
    """The library to load (None: turned off by SAR_RAYCAST_LIB=numpy)."""
    env = os.environ.get("SAR_RAYCAST_LIB", "")
    if env.lower() == "numpy":
        return None
    return Path(env) if env else DEFAULT_PATH


def load(warn: bool = True):
    """The loaded library, or None (no library, another version, or turned off); tried once."""
    global _lib, _tried
    if _tried:
        return _lib
    _tried = True
    path = library_path()
    if path is None:
        return None
    why = None
    try:
        lib = ctypes.CDLL(str(path))
        lib.sar_raycast_version.restype = ctypes.c_int
        version = lib.sar_raycast_version()
        if version != VERSION:
            why = f"{path} has interface version {version}, this simulator needs {VERSION} (run ./sar setup)"
        else:
            lib.sar_raycast.restype = ctypes.c_int
            lib.sar_raycast.argtypes = [ctypes.c_int, ctypes.c_int, ctypes.c_double, ctypes.c_double,
                                        ctypes.c_double, ctypes.c_double, _dbl, _dbl, ctypes.c_int, _dbl,
                                        ctypes.c_int, _dbl, _dbl, _dbl, _i32,
                                        ctypes.c_int, _dbl, _dbl, _i32, _f32, _i32]
            lib.sar_lut2.restype = ctypes.c_int
            lib.sar_lut2.argtypes = [ctypes.c_int64, _u8, _u8, _u8, _u8]
            _lib = lib
    except OSError as err:
        why = f"cannot load {path}: {err} (run ./sar setup)"
    if why and warn:
        print(f"[sim] camera: native ray caster not available, rendering with numpy: {why}", file=sys.stderr)
    return _lib


def _ptr(a: np.ndarray, kind):
    return a.ctypes.data_as(kind)


def cast(model, origin, rot, mode: int, room, boxes, spheres, depth: np.ndarray, code: np.ndarray) -> None:
    """Fills depth ((h, w) float32) and code ((h, w) int32) for a camera at `origin` with the
    rotation `rot` (columns: optical axes in the world). `boxes` = (centres (n, 3), rotations
    (n, 3, 3), half extents (n, 3), code of each box's first face (n,)); `spheres` = (centres (m, 3),
    radii (m,), codes (m,))."""
    lib = load()
    if lib is None:
        raise RuntimeError("the native ray caster is not loaded")
    h, w = model.height, model.width
    if depth.shape != (h, w) or depth.dtype != np.float32 or not depth.flags.c_contiguous:
        raise ValueError("depth must be a C-contiguous (height, width) float32 array")
    if code.shape != (h, w) or code.dtype != np.int32 or not code.flags.c_contiguous:
        raise ValueError("code must be a C-contiguous (height, width) int32 array")
    o = np.ascontiguousarray(origin, np.float64).reshape(3)
    r = np.ascontiguousarray(rot, np.float64).reshape(3, 3)
    rm = np.ascontiguousarray(room if room is not None else (0.0, 0.0, 0.0), np.float64).reshape(3)
    bc, br, bh, bk = (np.ascontiguousarray(a, t) for a, t in zip(boxes, (np.float64, np.float64, np.float64,
                                                                           np.int32), strict=True))
    sc, sr, sk = (np.ascontiguousarray(a, t) for a, t in zip(spheres, (np.float64, np.float64, np.int32),
                                                             strict=True))
    nb, ns = len(bk), len(sk)
    if bc.shape != (nb, 3) or br.shape != (nb, 3, 3) or bh.shape != (nb, 3):
        raise ValueError("boxes: centres (n, 3), rotations (n, 3, 3), halves (n, 3), codes (n,)")
    if sc.shape != (ns, 3) or sr.shape != (ns,):
        raise ValueError("spheres: centres (m, 3), radii (m,), codes (m,)")
    rc = lib.sar_raycast(w, h, model.fx, model.fy, model.cx, model.cy, _ptr(o, _dbl), _ptr(r, _dbl),
                         int(mode), _ptr(rm, _dbl), nb, _ptr(bc, _dbl), _ptr(br, _dbl), _ptr(bh, _dbl),
                         _ptr(bk, _i32), ns, _ptr(sc, _dbl), _ptr(sr, _dbl), _ptr(sk, _i32),
                         _ptr(depth, _f32), _ptr(code, _i32))
    if rc != 0:
        raise ValueError(f"sar_raycast refused its arguments (mode {mode}, {nb} boxes, {ns} spheres)")


def lut2(a: np.ndarray, b: np.ndarray, table: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """out = table[a, b] for uint8 images a and b of one shape and a (256, 256) uint8 table (the
    camera's pixel noise in one pass, RayCaster._noise); into `out` (which may be a or b) if given."""
    lib = load()
    if lib is None:
        raise RuntimeError("the native ray caster is not loaded")
    for name, x in (("a", a), ("b", b)):
        if x.dtype != np.uint8 or not x.flags.c_contiguous:
            raise ValueError(f"{name} must be a C-contiguous uint8 array")
    if b.shape != a.shape:
        raise ValueError(f"b has the shape {b.shape}, a {a.shape}")
    if table.shape != (256, 256) or table.dtype != np.uint8 or not table.flags.c_contiguous:
        raise ValueError("table must be a C-contiguous (256, 256) uint8 array")
    if out is None:
        out = np.empty_like(a)
    elif out.shape != a.shape or out.dtype != np.uint8 or not out.flags.c_contiguous:
        raise ValueError("out must be a C-contiguous uint8 array of a's shape")
    if lib.sar_lut2(a.size, _ptr(a, _u8), _ptr(b, _u8), _ptr(table, _u8), _ptr(out, _u8)) != 0:
        raise ValueError("sar_lut2 refused its arguments")
    return out
