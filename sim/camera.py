"""Pinhole cameras rendered by an exact, vectorised ray caster (numpy; no rospy).

The pixel loops run in C++ (sim.raycast_native) when its library is built; the numpy code here
is their reference and fallback.

Why not pybullet's renderer: TinyRenderer and EGL each take ~20 ms per 320x240 frame here, which
caps the simulator near RTF 3 with one 15 Hz camera. The world is made of boxes, so this module
casts one ray per pixel centre and intersects it exactly with every visual shape in the Bullet
world: boxes (slab test in the box's own frame), spheres (quadratic), the floor (plane z = 0 for
any camera at z >= 0) and, when the camera is inside the arena, the arena's inner wall faces in
one slab test. Each box is first culled to the bounding rectangle of its projection (its corners
in front of the camera and the points where its edges cross the near plane), each sphere to the
projection of its bounding sphere, so a shape costs only the pixels it can cover — also for a
camera above the walls or outside the arena, where the walls are drawn as boxes. Cylinders and
capsules are drawn as their bounding box; meshes are not drawn.

Camera model: pixel (u, v) (column, row; row 0 at the top) has its centre on the ray
``((u - cx) / fx, (v - cy) / fy, 1)`` in the optical frame (z forward, x right, y down), with
``fx = (w / 2) / tan(hfov / 2)``, ``fy = (h / 2) / tan(vfov / 2)``, ``cx = (w - 1) / 2``,
``cy = (h - 1) / 2`` (ROS camera_info convention: pixel centres at integer coordinates). No lens
distortion (plumb_bob with D = 0).

Colours (`Photometric`): with ``ideal`` every face is flat-shaded with one scalar,
``0.6 + 0.4 * max(0, n . l)`` (spheres 0.8), which scales R, G and B together, and nothing else
happens: exact, repeatable images. Otherwise (the default) an image goes through a model of a
small camera module (RPi camera v2) in a room lit from above, in the 0..255 output units (DN):

1. shading per face, ``albedo * (ambient + (1 - ambient) n.l) + highlight * (n.l)^8`` (white):
   faces turned to the light get brighter *and* less saturated, faces turned away keep their
   saturation at a lower value;
2. times the exposure gain ``gain * exp(e)`` and per-channel white-balance gains ``exp(b_c)``,
   where e and b_c are seeded Ornstein-Uhlenbeck random walks (stationary std, time constant
   ``drift_tau_s``): the slow wandering of auto-exposure and auto white balance;
3. motion blur: the image-plane motion of the image centre over the exposure time, from the
   camera's own linear and angular velocity and the scene's median depth, smears the image with
   a line kernel (one cv2.filter2D; nothing at all below 0.75 px, so a still camera pays nothing);
4. noise per pixel and channel, ``sigma^2 = shot * I + read^2`` (Poisson shot noise in DN units
   plus read noise), drawn every frame from the camera's seeded stream: random bytes index a
   256-level table of Gaussian quantiles (unit variance, truncated at 2.9 sigma), which costs a
   tenth of numpy's float normal generator.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from sar_common.frames import quat_to_matrix  # (x, y, z, w); sim.engine imports it from here
from sim import raycast_native

SKY_RGB = (0.78, 0.82, 0.86)
FLOOR_RGB = (0.93, 0.93, 0.93)
WALL_RGB = (0.88, 0.88, 0.88)
LIGHT_DIR = np.array([0.35, 0.25, 1.0]) / np.linalg.norm([0.35, 0.25, 1.0])
AMBIENT, DIFFUSE = 0.6, 0.4  # the ideal camera's flat shading
SPHERE_SHADE = 0.8
HIGHLIGHT_EXPONENT = 8.0
BLUR_MIN_PX = 0.75  # image motion over the exposure below which no blur is applied
BLUR_MAX_PX = 40.0
_EPS = 1e-6
_NEAR = 1e-3  # [m] near plane of the culling
_FLOOR_MIN_Z = 1e-4  # [m] a camera lying on the floor sees it this far away
# the 8 corner signs of a box (bit 0: x, bit 1: y, bit 2: z) and its 12 edges (corner pairs)
_CORNER_SIGNS = np.array([[1 if k & 1 else -1, 1 if k & 2 else -1, 1 if k & 4 else -1] for k in range(8)],
                         float)
_EDGES = np.array([(a, a | bit) for bit in (1, 2, 4) for a in range(8) if not a & bit])


def shade(normal_world) -> float:
    """Flat-shading factor of a face with this outward normal (world frame)."""
    n, lt = normal_world, LIGHT_DIR
    return AMBIENT + DIFFUSE * max(0.0, float(n[0] * lt[0] + n[1] * lt[1] + n[2] * lt[2]))


@dataclass(frozen=True)
class Photometric:
    """The camera's photometric model (module docstring); `from_config` reads the simulator's
    camera_* parameters (sim/config/sim.yaml, where each is documented)."""
    ideal: bool = False
    gain: float = 0.85
    ambient: float = 0.5
    highlight: float = 0.2
    exposure_ms: float = 20.0
    read_noise_dn: float = 1.0
    shot_noise_dn: float = 0.05
    exposure_drift: float = 0.08
    wb_drift: float = 0.03
    drift_tau_s: float = 5.0

    @classmethod
    def from_config(cls, cfg) -> Photometric:
        return cls(ideal=cfg["camera_ideal"], gain=cfg["camera_gain"], ambient=cfg["camera_ambient"],
                   highlight=cfg["camera_highlight"], exposure_ms=cfg["camera_exposure_ms"],
                   read_noise_dn=cfg["camera_read_noise_dn"], shot_noise_dn=cfg["camera_shot_noise_dn"],
                   exposure_drift=cfg["camera_exposure_drift"], wb_drift=cfg["camera_wb_drift"],
                   drift_tau_s=cfg["camera_drift_tau_s"])


IDEAL = Photometric(ideal=True)


def _gaussian_table() -> np.ndarray:
    """(256, 1) float32: N(0, 1) quantiles at (i + 0.5) / 256, rescaled to unit variance."""
    from statistics import NormalDist
    q = np.array([NormalDist().inv_cdf((i + 0.5) / 256) for i in range(256)])
    return (q / q.std()).astype(np.float32).reshape(256, 1)


def line_kernel(dx: float, dy: float) -> np.ndarray:
    """Normalised float32 kernel of a uniform motion over the segment (-d/2, d/2) [px]: points
    every half pixel along it, each spread bilinearly on its 4 neighbours."""
    length = math.hypot(dx, dy)
    half = int(math.ceil(length / 2)) + 1
    k = np.zeros((2 * half + 1, 2 * half + 1), np.float32)
    n = max(2, int(math.ceil(2 * length)) + 1)
    for s in np.linspace(-0.5, 0.5, n):
        x, y = half + s * dx, half + s * dy
        x0, y0 = int(math.floor(x)), int(math.floor(y))
        fx, fy = x - x0, y - y0
        k[y0, x0] += (1 - fx) * (1 - fy)
        k[y0, x0 + 1] += fx * (1 - fy)
        k[y0 + 1, x0] += (1 - fx) * fy
        k[y0 + 1, x0 + 1] += fx * fy
    rows, cols = np.nonzero(k.any(axis=1))[0], np.nonzero(k.any(axis=0))[0]
    dr = min(rows[0], 2 * half - rows[-1])  # the kernel is symmetric about its centre: crop it so
    dc = min(cols[0], 2 * half - cols[-1])  # (filter2D's cost grows with the kernel's area)
    k = k[dr:2 * half + 1 - dr, dc:2 * half + 1 - dc]
    return k / k.sum()


@dataclass(frozen=True)
class CameraModel:
    width: int
    height: int
    hfov_deg: float
    vfov_deg: float

    @property
    def fx(self) -> float:
        return (self.width / 2) / math.tan(math.radians(self.hfov_deg) / 2)

    @property
    def fy(self) -> float:
        return (self.height / 2) / math.tan(math.radians(self.vfov_deg) / 2)

    @property
    def cx(self) -> float:
        return (self.width - 1) / 2

    @property
    def cy(self) -> float:
        return (self.height - 1) / 2

    @property
    def K(self) -> list[float]:
        return [self.fx, 0.0, self.cx, 0.0, self.fy, self.cy, 0.0, 0.0, 1.0]

    @property
    def P(self) -> list[float]:
        return [self.fx, 0.0, self.cx, 0.0, 0.0, self.fy, self.cy, 0.0, 0.0, 0.0, 1.0, 0.0]

    def rays(self) -> np.ndarray:
        """(h, w, 3) float32 ray directions in the optical frame, z = 1."""
        u = (np.arange(self.width, dtype=np.float64) - self.cx) / self.fx
        v = (np.arange(self.height, dtype=np.float64) - self.cy) / self.fy
        d = np.empty((self.height, self.width, 3), np.float32)
        d[..., 0] = u[None, :]
        d[..., 1] = v[:, None]
        d[..., 2] = 1.0
        return d

    def project(self, p_optical) -> tuple[float, float]:
        """Pixel (u, v) of a point given in the optical frame (z > 0)."""
        x, y, z = p_optical
        return self.fx * x / z + self.cx, self.fy * y / z + self.cy


class BulletScene:
    """The visual shapes of a Bullet world, posed at the current instant.

    `room` = (size_x, size_y, wall_height) and `walls` (the bodies of the walls at x = 0,
    x = size_x, y = 0, y = size_y) let the caster replace the walls by one inside-out slab test
    while the camera is inside the arena; `floor_body` is drawn as the plane z = 0. The shapes of
    `static` bodies (which never move: the walls, the world's boxes) are posed once."""

    def __init__(self, client, room: tuple[float, float, float] | None = None,
                 walls: tuple[int, int, int, int] | None = None, floor_body: int | None = None,
                 static: set[int] = frozenset()):
        self.client = client
        self.room = room if walls is not None else None
        self.walls = tuple(walls) if walls is not None else (-1, -1, -1, -1)
        self.floor_body = floor_body
        self.static = frozenset(static)
        self._shapes = None
        self._nbodies = -1
        self._static_poses: dict[int, tuple] = {}   # box index -> (centre, rotation) of a static body

    def _collect(self) -> None:
        c = self.client
        boxes, spheres = [], []
        n = c.getNumBodies()
        for i in range(n):
            body = c.getBodyUniqueId(i)
            if body == self.floor_body:
                continue
            for shape in c.getVisualShapeData(body):
                _, link, geom, dims, _, lpos, lorn, rgba = shape[:8]
                if rgba[3] <= 0.0:
                    continue
                if geom == c.GEOM_BOX:
                    half = (dims[0] / 2, dims[1] / 2, dims[2] / 2)
                elif geom in (c.GEOM_CYLINDER, c.GEOM_CAPSULE):
                    length, radius = dims[0], dims[1]
                    half = (radius, radius, length / 2 + (radius if geom == c.GEOM_CAPSULE else 0.0))
                elif geom == c.GEOM_SPHERE:
                    spheres.append((body, link, dims[0], tuple(lpos), tuple(rgba[:3])))
                    continue
                else:
                    continue
                boxes.append((body, link, half, tuple(lpos), tuple(lorn), tuple(rgba[:3])))
        self._shapes = (boxes, spheres)
        self._nbodies = n
        self._static_poses = {}
        for k, (body, link, _half, lpos, lorn, _rgb) in enumerate(boxes):
            if body in self.static:
                base = self.link_pose(body, link)
                pos, orn = c.multiplyTransforms(base[0], base[1], lpos, lorn)
                self._static_poses[k] = (pos, quat_to_matrix(orn))

    def shapes(self):
        if self._shapes is None or self.client.getNumBodies() != self._nbodies:
            self._collect()
        return self._shapes

    def link_pose(self, body: int, link: int):
        if link < 0:
            return self.client.getBasePositionAndOrientation(body)
        st = self.client.getLinkState(body, link, computeForwardKinematics=True)
        return st[4], st[5]

    def posed(self, skip_bodies: set[int]):
        """(boxes, spheres) as arrays in world coordinates, without `skip_bodies`."""
        boxes, spheres = self.shapes()
        c = self.client
        poses = {}
        bc, br, bh, brgb, bid = [], [], [], [], []
        static = self._static_poses
        for k, (body, link, half, lpos, lorn, rgb) in enumerate(boxes):
            if body in skip_bodies:
                continue
            fixed = static.get(k)
            if fixed is not None:
                pos, rot = fixed
            else:
                key = (body, link)
                if key not in poses:
                    poses[key] = self.link_pose(body, link)
                pos, orn = c.multiplyTransforms(poses[key][0], poses[key][1], lpos, lorn)
                rot = quat_to_matrix(orn)
            bc.append(pos)
            br.append(rot)
            bh.append(half)
            brgb.append(rgb)
            bid.append(body)
        sc, sr, srgb, sid = [], [], [], []
        for body, link, radius, lpos, rgb in spheres:
            if body in skip_bodies:
                continue
            key = (body, link)
            if key not in poses:
                poses[key] = self.link_pose(body, link)
            pos, _ = c.multiplyTransforms(poses[key][0], poses[key][1], lpos, (0, 0, 0, 1))
            sc.append(pos)
            sr.append(radius)
            srgb.append(rgb)
            sid.append(body)
        return ((np.array(bc, float).reshape(-1, 3), np.array(br, float).reshape(-1, 3, 3),
                 np.array(bh, float).reshape(-1, 3), np.array(brgb, float).reshape(-1, 3), bid),
                (np.array(sc, float).reshape(-1, 3), np.array(sr, float),
                 np.array(srgb, float).reshape(-1, 3), sid))


@dataclass
class Frame:
    bgr: np.ndarray  # (h, w, 3) uint8
    depth: np.ndarray  # (h, w) float32, along the optical axis [m]; inf where nothing is hit
    code: np.ndarray  # (h, w) int32 face index into `ids`
    ids: np.ndarray  # body id of each face index; -1 sky

    @property
    def seg(self) -> np.ndarray:
        """(h, w) int32 Bullet body id per pixel; -1 where nothing is hit."""
        return self.ids[self.code]


class RayCaster:
    """Renders a CameraModel from a pose against a BulletScene, through a Photometric model.

    A pixel ray in the optical frame is (u_c, v_r, 1) with u_c depending only on the column and
    v_r only on the row, so in any frame F its components are ``M[a, 0] u_c + M[a, 1] v_r + M[a, 2]``
    (M = rotation optical -> F): one broadcast add per axis instead of a matrix product per pixel.
    `rng` (seeded by the caller) drives the noise and the exposure / white-balance walks.
    """

    def __init__(self, model: CameraModel, scene: BulletScene, photometric: Photometric = IDEAL,
                 rng: np.random.Generator | None = None, native: bool = True):
        self.model = model
        self.native = native   # cast the pixels with sim.raycast_native when it is loaded
        self.scene = scene
        self.photometric = photometric
        rng = rng if rng is not None else np.random.default_rng(0)
        # one stream for the walks, one for the noise: either's settings leave the other's draws
        self._walk_rng, self.rng = (np.random.default_rng(s) for s in rng.integers(0, 2 ** 63, 2))
        self._u = ((np.arange(model.width) - model.cx) / model.fx).astype(np.float32)
        self._v = ((np.arange(model.height) - model.cy) / model.fy).astype(np.float32)
        ph = photometric
        self._drift_t = None
        self._log_gain = 0.0
        self._log_wb = np.zeros(3)
        if not ph.ideal:  # the walks start from their stationary distribution
            self._log_gain = float(self._walk_rng.normal(0.0, ph.exposure_drift))
            self._log_wb = self._walk_rng.normal(0.0, ph.wb_drift, 3)
        self._noisy = not ph.ideal and (ph.read_noise_dn > 0 or ph.shot_noise_dn > 0)
        if self._noisy:
            shape = (model.height, model.width, 3)
            self._gauss = _gaussian_table()
            self._sigma = np.sqrt(ph.shot_noise_dn * np.arange(256) + ph.read_noise_dn ** 2) \
                .astype(np.float32).reshape(256, 1)
            self._z = np.empty(shape, np.float32)
            self._s = np.empty(shape, np.float32)
            # (256, 256) uint8: the noisy value of each (value, random byte), for the native path
            levels = np.arange(256, dtype=np.uint8)
            self._noise_table = self._opencv_noise(*np.meshgrid(levels, levels, indexing="ij"))

    def _use_native(self) -> bool:
        return self.native and raycast_native.load() is not None

    def _dirs(self, m: np.ndarray, r0=0, r1=None, c0=0, c1=None) -> list[np.ndarray]:
        """The 3 components (each (rows, cols) float32) of the window's ray directions in the
        frame F, where m (3x3) maps optical-frame vectors to F."""
        u = self._u[c0:c1][None, :]
        v = self._v[r0:r1][:, None]
        m = m.astype(np.float32)
        return [m[a, 0] * u + (m[a, 1] * v + m[a, 2]) for a in range(3)]

    def render(self, cam_pos, cam_rot: np.ndarray, skip_bodies: set[int] = frozenset(),
               t_s: float | None = None, twist=None, out: np.ndarray | None = None) -> Frame:
        """`cam_rot`: 3x3 whose columns are the optical x, y, z axes in the world. `t_s` (sim
        time) advances the exposure and white-balance walks; `twist` = (linear, angular) velocity
        of the camera in the world [m/s, rad/s] gives the motion blur (None: still). `out`: a
        (height, width, 3) uint8 array the image is written into (the camera worker's shared
        memory), which is then the frame's bgr."""
        o = np.asarray(cam_pos, float)
        rot = np.asarray(cam_rot, float)
        depth, code, faces, ids = self._geometry(o, rot, set(skip_bodies))
        ph = self.photometric
        if ph.ideal:
            table = np.array([rgb * (SPHERE_SHADE if n is None else shade(n)) if n is not False else rgb
                              for rgb, n in faces])
        else:
            self.advance_drift(t_s)
            table = self._shade(faces)
        table = np.clip(np.round(table[:, ::-1] * 255.0), 0, 255).astype(np.uint8)
        if len(table) <= 256:  # colour look-up with OpenCV's LUT (much faster than indexing)
            lut256 = np.zeros((256, 1, 3), np.uint8)
            lut256[:len(table), 0] = table
            c8 = code.astype(np.uint8)
            bgr = cv2.LUT(cv2.merge([c8, c8, c8]), lut256)
        else:
            bgr = np.take(table, code, axis=0)
        if not ph.ideal:
            if twist is not None and ph.exposure_ms > 0:
                bgr = self._blur(bgr, depth, rot, twist)
            if self._noisy:
                bgr = self._noise(bgr, out)
        if out is not None and bgr is not out:
            out[...] = bgr
            bgr = out
        return Frame(bgr=bgr, depth=depth, code=code, ids=np.array(ids, np.int32))

    # ---- photometrics ---------------------------------------------------------------------
    def advance_drift(self, t_s: float | None) -> None:
        """Advances the Ornstein-Uhlenbeck walks of log exposure and log white balance to t_s."""
        ph = self.photometric
        if t_s is None or self._drift_t is None or t_s <= self._drift_t or ph.drift_tau_s <= 0:
            if t_s is not None and (self._drift_t is None or t_s > self._drift_t):
                self._drift_t = t_s
            return
        a = math.exp(-(t_s - self._drift_t) / ph.drift_tau_s)
        k = math.sqrt(1.0 - a * a)
        n = self._walk_rng.standard_normal(4)
        self._log_gain = a * self._log_gain + ph.exposure_drift * k * n[0]
        self._log_wb = a * self._log_wb + ph.wb_drift * k * n[1:]
        self._drift_t = t_s

    def _shade(self, faces) -> np.ndarray:
        """(n, 3) RGB in [0, 1+] of each face: Lambert with ambient, a white highlight, gains."""
        ph = self.photometric
        rgb = np.array([f[0] for f in faces], float).reshape(-1, 3)
        sky = np.array([n is False for _, n in faces])
        ball = np.array([n is None for _, n in faces])
        normals = np.array([(0.0, 0.0, 0.0) if n is None or n is False else n for _, n in faces],
                           float).reshape(-1, 3)
        ndl = np.maximum(normals @ LIGHT_DIR, 0.0)
        lit = rgb * (ph.ambient + (1.0 - ph.ambient) * ndl)[:, None] + \
            (ph.highlight * ndl ** HIGHLIGHT_EXPONENT)[:, None]
        lit[sky] = rgb[sky]                    # the sky: emitted, not lit
        lit[ball] = rgb[ball] * SPHERE_SHADE   # spheres: one shade
        return lit * (ph.gain * math.exp(self._log_gain) * np.exp(self._log_wb))[None, :]

    @property
    def gains(self) -> tuple[float, np.ndarray]:
        """(exposure gain, RGB white-balance gains) of the last frame."""
        return self.photometric.gain * math.exp(self._log_gain), np.exp(self._log_wb)

    def image_motion(self, depth: np.ndarray, rot: np.ndarray, twist) -> tuple[float, float]:
        """Image-plane velocity [px/s] of the image centre for a static scene at the frame's
        median depth (optical flow of a moving camera: u' = fx (-v_x / Z - w_y),
        v' = fy (-v_y / Z + w_x), v and w in the optical frame)."""
        m = self.model
        v = rot.T @ np.asarray(twist[0], float)
        w = rot.T @ np.asarray(twist[1], float)
        sample = depth[::8, ::8]
        finite = sample[np.isfinite(sample)]
        z = float(np.median(finite)) if finite.size else np.inf
        z = max(z, 0.05)
        return m.fx * (-v[0] / z - w[1]), m.fy * (-v[1] / z + w[0])

    def _blur(self, bgr, depth, rot, twist):
        du, dv = self.image_motion(depth, rot, twist)
        t = self.photometric.exposure_ms * 1e-3
        dx, dy = du * t, dv * t
        length = math.hypot(dx, dy)
        if length < BLUR_MIN_PX:
            return bgr
        if length > BLUR_MAX_PX:
            dx, dy = dx * BLUR_MAX_PX / length, dy * BLUR_MAX_PX / length
        # a component under half a pixel is dropped: a one-row (column) kernel costs half
        dx, dy = (0.0 if abs(dx) < 0.5 else dx), (0.0 if abs(dy) < 0.5 else dy)
        return cv2.filter2D(bgr, -1, line_kernel(dx, dy), borderType=cv2.BORDER_REPLICATE)

    def _noise(self, bgr, out: np.ndarray | None = None):
        """bgr + sqrt(shot * bgr + read^2) * z, z ~ N(0, 1) per pixel and channel, rounded (into
        `out` if given)."""
        # the frame's random bytes: whole 64-bit draws (a quarter of the cost of rng.bytes)
        words = self.rng.integers(0, 1 << 64, -(-bgr.size // 8), dtype=np.uint64, endpoint=False)
        u = words.view(np.uint8)[:bgr.size].reshape(bgr.shape)
        if self._use_native():
            return raycast_native.lut2(np.ascontiguousarray(bgr), u, self._noise_table, out)
        return self._opencv_noise(bgr, u, out)

    def _opencv_noise(self, bgr, u, out: np.ndarray | None = None):
        """The noise of pixel values bgr with random bytes u (one shape), in OpenCV's float32
        arithmetic; the native path looks up a table of all 256 x 256 (value, byte) pairs made with
        it, so both give the same bytes."""
        z, sigma = ((self._z, self._s) if self._z.shape == bgr.shape   # (the frame's buffers)
                    else (np.empty(bgr.shape, np.float32), np.empty(bgr.shape, np.float32)))
        cv2.LUT(u, self._gauss, dst=z)
        cv2.LUT(bgr, self._sigma, dst=sigma)
        cv2.multiply(sigma, z, dst=sigma)
        return cv2.add(bgr, sigma, dst=out, dtype=cv2.CV_8U)

    # ---- geometry -------------------------------------------------------------------------
    def _geometry(self, o, rot, skip):
        """(depth, code, faces, ids): per face code, (albedo RGB, world normal; None for a
        sphere, False for the sky) and its body id. The pixels are cast by the native library
        (sim.raycast_native) when it is loaded and `native` is on, else by numpy."""
        h, w = self.model.height, self.model.width
        scene = self.scene
        sky = np.array(SKY_RGB)
        floor = (np.array(FLOOR_RGB), (0.0, 0.0, 1.0))
        faces = [(sky, False), floor]
        inside = scene.room is not None and 0 < o[0] < scene.room[0] and 0 < o[1] < scene.room[1] \
            and 0 <= o[2] < scene.room[2]
        if inside:
            mode = raycast_native.MODE_ROOM
            skip |= set(scene.walls)
            for n in ((1.0, 0.0, 0.0), (-1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, -1.0, 0.0)):
                faces.append((np.array(WALL_RGB), n))
            ids = [-1, scene.floor_body, *scene.walls]
        else:
            floor_seen = scene.floor_body is not None and o[2] >= 0
            mode = raycast_native.MODE_FLOOR if floor_seen else raycast_native.MODE_EMPTY
            faces += [(np.zeros(3), False)] * 4
            ids = [-1, scene.floor_body, -1, -1, -1, -1]
        (bc, br, bh, brgb, bid), (sc, sr, srgb, sid) = scene.posed(skip)
        box_codes = []
        for k in range(len(bid)):
            box_codes.append(len(faces))
            for axis in range(3):
                n = br[k][:, axis]
                faces.append((brgb[k], n))
                faces.append((brgb[k], -n))
            ids += [bid[k]] * 6
        sphere_codes = []
        for k in range(len(sid)):
            faces.append((srgb[k], None))
            ids.append(sid[k])
            sphere_codes.append(len(faces) - 1)
        if self._use_native():
            depth = np.empty((h, w), np.float32)
            code = np.empty((h, w), np.int32)
            raycast_native.cast(self.model, o, rot, mode, scene.room, (bc, br, bh, box_codes),
                                (sc, sr, sphere_codes), depth, code)
            return depth, code, faces, ids
        depth = np.full((h, w), np.inf, np.float32)
        code = np.zeros((h, w), np.int32)
        if mode == raycast_native.MODE_ROOM:
            self._room(o, self._dirs(rot), depth, code)
        elif mode == raycast_native.MODE_FLOOR:
            self._floor(o, rot, depth, code)
        windows = self._box_windows(o, rot, bc, br, bh)
        for k in range(len(bid)):
            if windows[k] is not None:
                self._box(o, rot, depth, code, bc[k], br[k], bh[k], box_codes[k], windows[k])
        for k in range(len(sid)):
            self._sphere(o, rot, depth, code, sc[k], sr[k], sphere_codes[k])
        return depth, code, faces, ids

    def _floor(self, o, rot, depth, code):
        """The plane z = 0 seen from a camera at o[2] >= 0 (outside the arena's box)."""
        m = rot.astype(np.float32)
        dz = m[2, 0] * self._u[None, :] + (m[2, 1] * self._v[:, None] + m[2, 2])
        down = dz < 0
        with np.errstate(divide="ignore"):
            t = np.float32(-max(o[2], _FLOOR_MIN_Z)) / dz
        np.copyto(depth, t, where=down)
        np.copyto(code, down.view(np.int8))

    def _box_windows(self, o, rot, centers, rots, halves) -> list:
        """Per box, (row0, row1, col0, col1) of the image its projection can cover, or None:
        the bounding rectangle of its corners in front of the near plane and of the points
        where its edges cross it (the vertices of the box clipped by the near plane)."""
        n = len(centers)
        if n == 0:
            return []
        m = self.model
        local = _CORNER_SIGNS[None, :, :] * halves[:, None, :]  # (n, 8, 3)
        corners = centers[:, None, :] + np.einsum("nij,nkj->nki", rots, local)
        p = (corners - o) @ rot  # optical frame
        z = p[..., 2]
        za, zb = z[:, _EDGES[:, 0]], z[:, _EDGES[:, 1]]
        cross = (za - _NEAR) * (zb - _NEAR) < 0
        with np.errstate(divide="ignore", invalid="ignore"):
            s = np.where(cross, (_NEAR - za) / (zb - za), 0.0)
        pa, pb = p[:, _EDGES[:, 0]], p[:, _EDGES[:, 1]]
        pts = np.concatenate([p, pa + s[..., None] * (pb - pa)], axis=1)
        valid = np.concatenate([z >= _NEAR, cross], axis=1)
        zz = np.maximum(pts[..., 2], _NEAR)
        u = np.where(valid, m.fx * pts[..., 0] / zz + m.cx, np.nan)
        v = np.where(valid, m.fy * pts[..., 1] / zz + m.cy, np.nan)
        any_valid = valid.any(axis=1)
        out = []
        with np.errstate(invalid="ignore"):
            umin, umax = np.nanmin(np.where(any_valid[:, None], u, 0), axis=1), \
                np.nanmax(np.where(any_valid[:, None], u, 0), axis=1)
            vmin, vmax = np.nanmin(np.where(any_valid[:, None], v, 0), axis=1), \
                np.nanmax(np.where(any_valid[:, None], v, 0), axis=1)
        for k in range(n):
            if not any_valid[k]:
                out.append(None)
                continue
            c0 = max(0, int(math.floor(max(-1e6, umin[k]))))
            c1 = min(m.width, int(math.ceil(min(1e6, umax[k]))) + 1)
            r0 = max(0, int(math.floor(max(-1e6, vmin[k]))))
            r1 = min(m.height, int(math.ceil(min(1e6, vmax[k]))) + 1)
            out.append((r0, r1, c0, c1) if c0 < c1 and r0 < r1 else None)
        return out

    # ---- primitives ---------------------------------------------------------------------
    def _room(self, o, dirs, depth, code):
        """Exit point of each ray from the arena's inside: floor, a wall, or the open top. With
        the origin strictly inside, the exit along an axis is max((0 - o) / d, (size - o) / d)
        (d = 0 gives +inf, never NaN)."""
        size = self.scene.room
        o = (o[0], o[1], max(o[2], _FLOOR_MIN_Z))
        ts = []
        with np.errstate(divide="ignore", invalid="ignore"):
            for axis in range(3):
                inv = np.reciprocal(dirs[axis])
                ts.append(np.maximum(np.float32(-o[axis]) * inv, np.float32(size[axis] - o[axis]) * inv))
        tx, ty, tz = ts
        best = np.minimum(np.minimum(tx, ty), tz)
        # Branch-free face choice (masked numpy writes cost several times more): z wins ties,
        # then x, then y; a ray runs out through the -axis face when its component is negative.
        on_z = tz <= best
        on_x = (tx <= best) & ~on_z
        fy = (dirs[1] >= 0).view(np.int8) + np.int8(4)  # 4: y = 0 wall, 5: y = size_y wall
        fx = (dirs[0] >= 0).view(np.int8) + np.int8(2)  # 2: x = 0 wall, 3: x = size_x wall
        fz = (dirs[2] < 0).view(np.int8)  # 1: floor, 0: open top
        face = fy + on_x.view(np.int8) * (fx - fy) + on_z.view(np.int8) * (fz - fy)
        np.copyto(code, face)
        with np.errstate(divide="ignore"):
            np.divide(best, face != 0, out=depth)  # the open top (face 0) stays at +inf

    def _cull(self, o, rot, center, radius):
        """(row0, row1, col0, col1) of the image a sphere can cover, or None."""
        m = self.model
        p = rot.T @ (np.asarray(center) - o)
        if p[2] + radius <= 1e-3:
            return None
        if p[2] - radius <= 1e-3:
            return 0, m.height, 0, m.width
        zs = (p[2] - radius, p[2] + radius)
        xs = [(p[0] + sx) / z for sx in (-radius, radius) for z in zs]
        ys = [(p[1] + sy) / z for sy in (-radius, radius) for z in zs]
        c0 = max(0, int(math.floor(m.fx * min(xs) + m.cx)))
        c1 = min(m.width, int(math.ceil(m.fx * max(xs) + m.cx)) + 1)
        r0 = max(0, int(math.floor(m.fy * min(ys) + m.cy)))
        r1 = min(m.height, int(math.ceil(m.fy * max(ys) + m.cy)) + 1)
        if c0 >= c1 or r0 >= r1:
            return None
        return r0, r1, c0, c1

    def _box(self, o, rot, depth, code, center, brot, half, base_code, win):
        """Slab test in the box's frame over the image window `win`; the face entered sets the
        colour code."""
        ol = brot.T @ (o - center)
        if np.all(np.abs(ol) < half):
            return  # the camera is inside this box: it does not see it
        r0, r1, c0, c1 = win
        d = self._dirs(brot.T @ rot, r0, r1, c0, c1)
        tmins, tfar = [], None
        with np.errstate(divide="ignore", invalid="ignore"):
            for a in range(3):
                inv = np.float32(1.0) / d[a]
                t1 = np.float32(-half[a] - ol[a]) * inv
                t2 = np.float32(half[a] - ol[a]) * inv
                tmins.append(np.minimum(t1, t2))
                tmax = np.maximum(t1, t2)
                tfar = tmax if tfar is None else np.minimum(tfar, tmax)
        tnear = np.maximum(np.maximum(tmins[0], tmins[1]), tmins[2])
        sub = depth[r0:r1, c0:c1]
        hit = (tnear <= tfar) & (tnear > _EPS) & (tnear < sub)
        if not hit.any():
            return
        # entering through the -axis face when the ray runs along +axis (normal -axis: odd code)
        face = np.where(tmins[0] >= tnear, 0 + (d[0] > 0),
                        np.where(tmins[1] >= tnear, 2 + (d[1] > 0), 4 + (d[2] > 0)))
        sub[hit] = tnear[hit]
        code[r0:r1, c0:c1][hit] = base_code + face[hit]

    def _sphere(self, o, rot, depth, code, center, radius, face_code):
        win = self._cull(o, rot, center, radius)
        if win is None:
            return
        oc = o - center
        cc = float(oc @ oc - radius * radius)
        if cc < 0:
            return  # the camera is inside the sphere
        r0, r1, c0, c1 = win
        d = self._dirs(rot, r0, r1, c0, c1)
        a = d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
        b = 2.0 * (d[0] * oc[0] + d[1] * oc[1] + d[2] * oc[2])
        disc = b * b - 4 * a * cc
        with np.errstate(invalid="ignore"):
            t = (-b - np.sqrt(disc)) / (2 * a)
        sub = depth[r0:r1, c0:c1]
        hit = (disc >= 0) & (t > _EPS) & (t < sub)
        sub[hit] = t[hit]
        code[r0:r1, c0:c1][hit] = face_code


def opengl_matrices(model: CameraModel, cam_pos, cam_rot, near: float = 0.02, far: float = 30.0):
    """(view, projection) as pybullet's column-major 16-lists for the same camera, so that
    ``getCameraImage`` renders exactly this pinhole model (used to check the ray caster)."""
    rot = np.asarray(cam_rot, float)
    gl = np.column_stack([rot[:, 0], -rot[:, 1], -rot[:, 2]])  # OpenGL camera: x right, y up, z back
    view = np.eye(4)
    view[:3, :3] = gl.T
    view[:3, 3] = -gl.T @ np.asarray(cam_pos, float)
    w, h = model.width, model.height
    proj = np.zeros((4, 4))
    proj[0, 0] = 2 * model.fx / w
    proj[0, 2] = 1 - (2 * model.cx + 1) / w
    proj[1, 1] = 2 * model.fy / h
    proj[1, 2] = -(1 - (2 * model.cy + 1) / h)
    proj[2, 2] = -(far + near) / (far - near)
    proj[2, 3] = -2 * far * near / (far - near)
    proj[3, 2] = -1.0
    return view.T.flatten().tolist(), proj.T.flatten().tolist()
