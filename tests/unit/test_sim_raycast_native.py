"""The camera's native ray caster (cpp_nodes/render via sim.raycast_native) against the numpy one
it replaces (sim.camera.RayCaster with native=False), on random scenes seen from inside the arena,
above its walls, outside it and from the floor, with the degenerate cases among them."""
import math

import numpy as np
import pytest

from sar_common.frames import euler_to_matrix
from sim import raycast_native
from sim.camera import CameraModel, RayCaster
from sim.camera_worker import _PosedScene

ROOM = (8.0, 6.0, 1.0)
WALLS = (101, 102, 103, 104)
FLOOR = 100


def scene(rng, n_boxes: int, n_spheres: int) -> _PosedScene:
    s = _PosedScene(ROOM, WALLS, FLOOR)
    rots = [euler_to_matrix(*rng.uniform(-math.pi, math.pi, 3)) if k % 3 else np.eye(3)
            for k in range(n_boxes)]
    boxes = (rng.uniform((-1, -1, 0), (9, 7, 1.5), (n_boxes, 3)), np.array(rots).reshape(-1, 3, 3),
             rng.uniform(0.05, 1.5, (n_boxes, 3)), rng.uniform(0, 1, (n_boxes, 3)), list(range(n_boxes)))
    spheres = (rng.uniform((-1, -1, 0), (9, 7, 1.5), (n_spheres, 3)), rng.uniform(0.05, 1.0, n_spheres),
               rng.uniform(0, 1, (n_spheres, 3)), list(range(50, 50 + n_spheres)))
    s.arrays = (boxes, spheres)
    return s


def view(forward, up=(0.0, 0.0, 1.0)) -> np.ndarray:
    """Columns: optical x (right), y (down), z (forward) in the world."""
    z = np.asarray(forward, float) / np.linalg.norm(forward)
    x = np.cross(z, up)
    if np.linalg.norm(x) < 1e-9:
        x = np.cross(z, (1.0, 0.0, 0.0))
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def both(caster: RayCaster, o, rot):
    caster.native = True
    a = caster._geometry(np.asarray(o, float), rot, set())
    caster.native = False
    b = caster._geometry(np.asarray(o, float), rot, set())
    return a, b


@pytest.fixture(scope="module")
def lib():
    lib = raycast_native.load()
    assert lib is not None, f"{raycast_native.library_path()} did not load (./sar setup builds it)"
    return lib


def assert_same(a, b, where):
    (d1, k1, f1, i1), (d2, k2, f2, i2) = a, b
    assert i1 == i2 and len(f1) == len(f2), where
    assert np.array_equal(k1, k2), f"{where}: {np.count_nonzero(k1 != k2)} pixels with another face"
    finite = np.isfinite(d2)
    assert np.array_equal(finite, np.isfinite(d1)), where
    np.testing.assert_allclose(d1[finite], d2[finite], rtol=1e-6, err_msg=where)


@pytest.mark.parametrize("seed", range(6))
def test_native_caster_equals_numpy_on_random_scenes(lib, seed):
    rng = np.random.default_rng(seed)
    model = CameraModel(160 + 16 * seed, 120 + 12 * seed, 62.2, 48.8)
    caster = RayCaster(model, scene(rng, n_boxes=8 + seed, n_spheres=3))
    origins = [(*rng.uniform((0.1, 0.1), (7.9, 5.9)), z) for z in (0.0, 0.05, 0.3, 0.95)]   # inside
    origins += [(4.0, 3.0, 2.5), (4.0, 3.0, 1.0), (-2.0, 3.0, 0.4), (10.0, -3.0, 1.2), (3.0, 2.0, -0.2)]
    for o in origins:
        forwards = ((1, 0, 0), (0, -1, 0), (0.3, 0.2, -1), (0, 0, -1), (0, 0, 1), tuple(rng.normal(size=3)))
        for forward in forwards:
            assert_same(*both(caster, o, view(forward)), f"seed {seed} origin {o} forward {forward}")


def test_native_caster_equals_numpy_in_the_degenerate_cases(lib):
    """Rays in a face's plane (0 * inf), the camera inside a box or a sphere, on the floor, and a
    box straddling the near plane."""
    model = CameraModel(96, 72, 62.2, 48.8)
    s = _PosedScene(ROOM, WALLS, FLOOR)
    boxes = (np.array([[2.0, 3.0, 0.5], [5.0, 3.0, 0.2], [1.0, 1.0, 0.25]]), np.array([np.eye(3)] * 3),
             np.array([[0.5, 0.5, 0.5], [1.0, 1.0, 0.2], [0.3, 0.3, 0.25]]), np.ones((3, 3)), [1, 2, 3])
    spheres = (np.array([[6.0, 2.0, 0.3], [1.0, 1.0, 0.25]]), np.array([0.3, 1.0]), np.ones((2, 3)), [4, 5])
    s.arrays = (boxes, spheres)
    caster = RayCaster(model, s)
    cases = [((1.5, 3.0, 0.5), view((1, 0, 0))),     # the centre row in the plane of the box's faces
             ((2.0, 3.0, 0.5), view((1, 0, 0))),     # inside box 1
             ((6.0, 2.0, 0.3), view((0, 1, 0))),     # inside sphere 4
             ((3.0, 3.0, 0.0), view((1, 0, 0))),     # on the floor
             ((4.2, 3.0, 0.2), view((1, 0, 0))),     # box 2 across the near plane
             ((4.0, 3.0, 0.2), np.eye(3)[:, [1, 2, 0]])]   # axis-aligned rays everywhere
    for o, rot in cases:
        assert_same(*both(caster, o, rot), f"origin {o}")


def test_cast_refuses_wrong_buffers(lib):
    model = CameraModel(32, 24, 60.0, 45.0)
    empty_boxes = (np.zeros((0, 3)), np.zeros((0, 3, 3)), np.zeros((0, 3)), [])
    empty_spheres = (np.zeros((0, 3)), np.zeros(0), [])
    with pytest.raises(ValueError, match="depth"):
        raycast_native.cast(model, (1, 1, 1), np.eye(3), raycast_native.MODE_EMPTY, None, empty_boxes,
                            empty_spheres, np.empty((24, 32), np.float64), np.empty((24, 32), np.int32))
    with pytest.raises(ValueError, match="boxes"):
        raycast_native.cast(model, (1, 1, 1), np.eye(3), raycast_native.MODE_EMPTY, None,
                            (np.zeros((1, 3)), np.zeros((1, 3)), np.zeros((1, 3)), [6]), empty_spheres,
                            np.empty((24, 32), np.float32), np.empty((24, 32), np.int32))
    with pytest.raises(ValueError, match="refused"):
        raycast_native.cast(model, (1, 1, 1), np.eye(3), 7, None, empty_boxes, empty_spheres,
                            np.empty((24, 32), np.float32), np.empty((24, 32), np.int32))


def test_native_pixel_noise_equals_opencvs_arithmetic(lib):
    """The noise through the native (value, random byte) table gives the bytes of OpenCV's LUT,
    multiply and add it replaces, frame after frame from the same seed, in the dark and bright
    ends (saturation) too, and in place."""
    from sim.camera import Photometric
    ph = Photometric(read_noise_dn=3.0, shot_noise_dn=0.5)
    native, opencv = (RayCaster(CameraModel(64, 48, 60.0, 45.0), _PosedScene(None, None, None), ph,
                                np.random.default_rng(3), native=flag) for flag in (True, False))
    rng = np.random.default_rng(4)
    for _ in range(3):
        bgr = rng.integers(0, 256, (48, 64, 3), dtype=np.uint8)
        bgr[:4] = 0
        bgr[-4:] = 255
        want = opencv._noise(bgr)
        got = native._noise(bgr.copy())
        assert np.array_equal(got, want)
        assert np.count_nonzero(got != bgr) > bgr.size // 2
        inplace = bgr.copy()
        native.rng = np.random.default_rng(9)
        opencv.rng = np.random.default_rng(9)
        native._noise(inplace, out=inplace)
        assert np.array_equal(inplace, opencv._noise(bgr))
    table = native._noise_table
    with pytest.raises(ValueError, match="shape"):
        raycast_native.lut2(bgr, bgr[:10], table)
    with pytest.raises(ValueError, match="table"):
        raycast_native.lut2(bgr, bgr, table[:100])
