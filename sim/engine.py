"""The simulator core: a Bullet world built from a World file, the Rover(s), the distressed
persons, the sensors on their own rates in sim time, and plugins. No rospy: outputs go to a
callback (`sink`) as sim.outputs objects; sim/sim_node.py turns them into ROS messages.

Time: the physics step is fixed (1 / physics_rate_hz). Step k ends at t = k * dt. A sensor with
rate f fires at the first step end at or after each multiple of 1 / f, and is stamped with that
step's time.
"""
from __future__ import annotations

import math
import tempfile
import time
import zlib
from collections import deque
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from sar_common.params import ParamSchema
from sim.bullet import BulletClient
from sim.camera import BulletScene, CameraModel, Photometric, RayCaster, quat_to_matrix
from sim.camera_worker import CameraWorker
from sim.lidar import Lidar, LidarParams
from sim.outputs import ImageOut, ImuOut, OdomOut, PosesOut, ScanOut, StaticTransform
from sim.person_driver import PersonDriver
from sim.persons import PersonBody
from sim.plugins import SimPlugin, load_plugin_class
from sim.rover import GRAVITY, DriveParams, OdomCovariance, OdomDrift, RoverBody, RoverParams, WheelOdometry
from sim.world import World, load_world

SCHEMA_PATH = Path(__file__).resolve().parent / "config" / "sim.yaml"
WALL_THICKNESS_M = 0.1
BOX_RGBA = (0.62, 0.57, 0.50, 1.0)  # low-saturation cardboard, far from the persons' hues
WALL_RGBA = (0.88, 0.88, 0.88, 1.0)
FLOOR_RGBA = (0.93, 0.93, 0.93, 1.0)


def config(**overrides) -> dict[str, Any]:
    """The simulator's parameters: defaults of sim/config/sim.yaml overlaid with `overrides`
    (checked; an unknown name raises ParamError)."""
    return ParamSchema.from_yaml(SCHEMA_PATH).resolve(overrides)


class ComponentTimer:
    """Wall time [s] (time.perf_counter) and calls accumulated per component of the simulation:
    `physics`, `control` (drive models, persons), each periodic sensor by name (`lidar`,
    `camera:/rover1/camera`, ...), each plugin (`plugin:<name>`), and whatever the node or a plugin
    adds (`ros_publish`, `mavlink`, ...). Costs about 1 us per entry; always on."""

    clock = staticmethod(time.perf_counter)

    def __init__(self):
        self.wall_s: dict[str, float] = {}
        self.calls: dict[str, int] = {}

    def add(self, key: str, wall_s: float, calls: int = 1) -> None:
        self.wall_s[key] = self.wall_s.get(key, 0.0) + wall_s
        self.calls[key] = self.calls.get(key, 0) + calls

    def timed(self, key: str, fn: Callable, clock: Callable[[], float] | None = None) -> Callable:
        """fn wrapped so that each call adds its time to `key`: wall time, or `clock`'s (e.g.
        time.thread_time for a function running on another thread: its CPU time, without the
        waits for the interpreter lock that its wall time would include)."""
        clock = clock or self.clock

        def wrapper(*args, **kwargs):
            t0 = clock()
            try:
                return fn(*args, **kwargs)
            finally:
                self.add(key, clock() - t0)
        return wrapper

    def snapshot(self) -> dict[str, dict]:
        """{"wall_s": {key: s}, "calls": {key: n}} (copies; safe to read from another thread)."""
        return {"wall_s": dict(self.wall_s), "calls": dict(self.calls)}


class _Periodic:
    """Fires at the first step end at or after each multiple of its period (+ its phase)."""

    def __init__(self, rate_hz: float, fn: Callable[[float], None], name: str, phase_s: float = 0.0):
        self.period = 1.0 / rate_hz
        self.next_s = phase_s
        self.fn = fn
        self.name = name

    def poll(self, t_s: float, timer: ComponentTimer) -> None:
        if t_s + 1e-9 >= self.next_s:
            t0 = timer.clock()
            self.fn(t_s)
            timer.add(self.name, timer.clock() - t0)
            while self.next_s <= t_s + 1e-9:
                self.next_s += self.period


def _spread(k: int) -> float:
    """The k-th fraction of 0, 1/2, 1/4, 3/4, 1/8, ... (van der Corput): any first n of them lie
    spread over [0, 1)."""
    f, base = 0.0, 0.5
    while k:
        f += base * (k & 1)
        k >>= 1
        base /= 2
    return f


class KinematicBody:
    """A body with no dynamics that its owner moves (mass 0; dynamic bodies collide with it)."""

    def __init__(self, sim: Simulator, name: str, body: int):
        self.sim, self.name, self.body = sim, name, body

    def set_pose(self, xyz, quat_xyzw=(0.0, 0.0, 0.0, 1.0), linear=None, angular=None) -> None:
        """Puts the body at (xyz, quat_xyzw) in map; it stays there through the physics step.
        `linear`/`angular` [m/s, rad/s in map] are only reported (ground truth, body_twist)."""
        self.sim.bullet.resetBasePositionAndOrientation(self.body, list(xyz), list(quat_xyzw))
        self.sim._kinematic_twist[self.name] = (tuple(linear or (0.0, 0.0, 0.0)),
                                                tuple(angular or (0.0, 0.0, 0.0)))


class CameraSensor:
    """A pinhole camera fixed to a body (or one of its links), rendered by the ray caster."""

    def __init__(self, sim: Simulator, topic: str, frame_id: str, body: int, link: int,
                 xyz, quat_xyzw, model: CameraModel, photometric: Photometric, rng):
        self.sim, self.topic, self.frame_id = sim, topic, frame_id
        self.body, self.link = body, link
        self.xyz, self.quat = tuple(xyz), tuple(quat_xyzw)
        self.model = model
        self.caster = RayCaster(model, sim.scene, photometric=photometric, rng=rng)
        self._body_name = sim.bullet.body_name(body)
        self.index = len(sim.cameras)   # in the camera worker

    def pose(self) -> tuple[np.ndarray, np.ndarray]:
        """(position, rotation with the optical axes as columns) in map."""
        pos, orn = self.sim.scene.link_pose(self.body, self.link)
        p, q = self.sim.bullet.multiplyTransforms(pos, orn, self.xyz, self.quat)
        return np.array(p), quat_to_matrix(q)

    def twist(self, cam_pos) -> tuple[np.ndarray, np.ndarray]:
        """True (linear, angular) velocity of the camera in map [m/s, rad/s] (motion blur)."""
        c = self.sim.bullet
        if self.link >= 0:
            st = c.getLinkState(self.body, self.link, computeLinkVelocity=1, computeForwardKinematics=1)
            origin, lin, ang = st[4], st[6], st[7]
        else:
            origin = c.getBasePositionAndOrientation(self.body)[0]
            lin, ang = self.sim._kinematic_twist.get(self._body_name) or c.getBaseVelocity(self.body)
        ang = np.asarray(ang, float)
        return np.asarray(lin, float) + np.cross(ang, np.asarray(cam_pos) - np.asarray(origin)), ang

    def render(self, t_s: float | None = None):
        """The camera's Frame now; `t_s` (default: the sim time) advances its exposure drift."""
        pos, rot = self.pose()
        ph = self.caster.photometric
        twist = self.twist(pos) if not ph.ideal and ph.exposure_ms > 0 else None
        return self.caster.render(pos, rot, skip_bodies={self.body},
                                  t_s=self.sim.time_s if t_s is None else t_s, twist=twist)

    def sample(self, t_s: float) -> None:
        """Captures a frame at t_s; it is emitted (stamped t_s) `camera_latency_ms` later, rendered
        meanwhile by the camera worker (`camera_process`) or at once in this process."""
        sim = self.sim
        due = t_s + sim.cfg["camera_latency_ms"] * 1e-3
        if sim.cfg["camera_process"]:
            pos, rot = self.pose()
            ph = self.caster.photometric
            twist = self.twist(pos) if not ph.ideal and ph.exposure_ms > 0 else None
            skip = {self.body}
            sim.camera_worker().request(self.index, pos, rot, sim.scene.posed(skip), skip, t_s, twist)
            sim._frames.append((due, self, t_s, None))
        else:
            sim._frames.append((due, self, t_s, self.render(t_s).bgr))
        sim._deliver_frames(t_s)


class RoverSim:
    """One Rover with its sensors: laser, camera, wheel odometry, IMU."""

    def __init__(self, sim: Simulator, name: str, start):
        cfg = sim.cfg
        self.sim, self.name = sim, name
        self.params = RoverParams(camera_pitch_rad=math.radians(cfg["camera_pitch_deg"]))
        self.drive_params = DriveParams.from_config(cfg)
        self.body = RoverBody(sim.bullet, name, start, self.params, self.drive_params, sim._tmp.name)
        self.frame = f"{name}/base_link"
        c = sim.bullet
        for child in ("laser", "camera"):
            xyz, quat = self.body.mount(child)
            sim.static_transforms.append(StaticTransform(self.frame, f"{name}/{child}", xyz, quat))
        self.lidar = Lidar(c, LidarParams(cfg["lidar_beams"], cfg["lidar_range_min_m"],
                                          cfg["lidar_range_max_m"], cfg["lidar_noise_std_m"]),
                           sim.rng(f"{name}/lidar"))
        model = CameraModel(cfg["camera_width"], cfg["camera_height"], cfg["camera_hfov_deg"],
                            cfg["camera_vfov_deg"])
        self.camera = sim.add_camera(f"/{name}/camera", f"{name}/camera", name, model,
                                     rate_hz=cfg["camera_rate_hz"], link="camera", publish_tf=False)
        drift = OdomDrift(cfg["odom_scale_std"], cfg["odom_gauge_std"], cfg["odom_speed_noise_mps"])
        self.odom = WheelOdometry(self.params.track_gauge_m, drift, sim.rng(f"{name}/odom"))
        self.odom_cov = OdomCovariance(cfg["odom_cov_dist_per_m"], cfg["odom_cov_yaw_per_m"],
                                       cfg["odom_cov_yaw_per_rad"])
        self.imu_rng = sim.rng(f"{name}/imu")
        self.gyro_bias = self.imu_rng.normal(0.0, cfg["imu_gyro_bias_std"], 3)
        self.accel_bias = self.imu_rng.normal(0.0, cfg["imu_accel_bias_std"], 3)
        self._imu_prev = (0.0, np.zeros(3))
        sim.periodic(cfg["lidar_rate_hz"], self.sample_scan, "lidar")
        sim.periodic(cfg["odom_rate_hz"], self.sample_odom, "odom")
        sim.periodic(cfg["imu_rate_hz"], self.sample_imu, "imu")

    def before_step(self, t_s: float, dt_s: float) -> None:
        timeout = self.sim.cfg["motor_timeout_s"]
        if timeout > 0 and t_s - self.body.cmd_time_s > timeout + 1e-9:
            self.body.cmd = (0.0, 0.0)
        self.body.apply(dt_s)

    def after_step(self, dt_s: float) -> None:
        self.odom.update(*self.body.drive.speeds, dt_s)  # the encoders: track speeds, no Bullet call

    def sample_scan(self, t_s: float) -> None:
        c = self.sim.bullet
        st = c.getLinkState(self.body.body, self.body.laser_link, computeForwardKinematics=True)
        p = self.lidar.p
        ranges = self.lidar.scan(st[4], quat_to_matrix(st[5]))
        self.sim.emit(ScanOut(f"/{self.name}/scan", t_s, f"{self.name}/laser", ranges, p.angle_min,
                              p.angle_increment, p.range_min_m, p.range_max_m,
                              1.0 / self.sim.cfg["lidar_rate_hz"]))

    def sample_odom(self, t_s: float) -> None:
        o, cfg = self.odom, self.sim.cfg
        q = (0.0, 0.0, math.sin(o.yaw / 2), math.cos(o.yaw / 2))
        self.odom_cov.update(o)
        x_var, y_var, yaw_var = self.odom_cov.pose_var()
        # twist: encoder noise (one sample) plus the relative errors of slip and gauge
        noise_var = cfg["odom_speed_noise_mps"] ** 2
        v_var = max(1e-6, noise_var / 2 + (cfg["odom_twist_v_rel_std"] * o.v) ** 2)
        w_var = max(1e-6, 2 * noise_var / o.assumed_gauge ** 2 + (cfg["odom_twist_w_rel_std"] * o.w) ** 2)
        self.sim.emit(OdomOut(f"/{self.name}/wheel_odom", t_s, f"{self.name}/odom", self.frame,
                              (o.x, o.y, 0.0), q, (o.v, 0.0, 0.0), (0.0, 0.0, o.w),
                              (x_var, y_var, 1e6, 1e6, 1e6, yaw_var),
                              (v_var, 1e-6, 1e6, 1e6, 1e6, w_var)))

    def sample_imu(self, t_s: float) -> None:
        c, cfg = self.sim.bullet, self.sim.cfg
        _, orn = self.body.pose()
        rot = quat_to_matrix(orn)
        lin, ang = c.getBaseVelocity(self.body.body)
        lin = np.array(lin)
        t_prev, v_prev = self._imu_prev
        acc = (lin - v_prev) / (t_s - t_prev) if t_s > t_prev else np.zeros(3)
        self._imu_prev = (t_s, lin)
        specific = rot.T @ (acc + np.array([0.0, 0.0, GRAVITY])) + self.accel_bias
        gyro = rot.T @ np.array(ang) + self.gyro_bias
        if cfg["imu_accel_noise"] > 0:
            specific = specific + self.imu_rng.normal(0.0, cfg["imu_accel_noise"], 3)
        if cfg["imu_gyro_noise"] > 0:
            gyro = gyro + self.imu_rng.normal(0.0, cfg["imu_gyro_noise"], 3)
        self.sim.emit(ImuOut(f"/{self.name}/imu", t_s, self.frame, tuple(gyro), tuple(specific),
                             max(1e-8, cfg["imu_gyro_noise"] ** 2), max(1e-6, cfg["imu_accel_noise"] ** 2)))


class Simulator:
    """The whole simulation. `sink(output)` receives every sensor output; `step()` advances one
    physics step. Close with `close()` (or use as a context manager)."""

    def __init__(self, cfg: dict[str, Any] | None = None, world: World | None = None,
                 sink: Callable[[Any], None] | None = None, plugin_context: Any = None):
        self.cfg = cfg if cfg is not None else config()
        self.world = world if world is not None else load_world(self.cfg["world"])
        self.seed = self.world.seed if self.cfg["seed"] < 0 else self.cfg["seed"]
        self.sink = sink or (lambda out: None)
        self.plugin_context = plugin_context  # e.g. the ROS adapter, for plugins that need it
        self.dt_s = 1.0 / self.cfg["physics_rate_hz"]
        self.steps = 0
        self.static_transforms: list[StaticTransform] = []
        self.cameras: list[CameraSensor] = []
        self._periodic: list[_Periodic] = []
        self._frames: deque = deque()   # captured frames waiting for delivery: (due, camera, stamp, bgr)
        self._camera_worker: CameraWorker | None = None
        self.timer = ComponentTimer()   # wall time per component (benchmark, /sim/profile)
        self._kinematic_twist: dict[str, tuple] = {}
        self._tmp = tempfile.TemporaryDirectory(prefix="sar-sim-")
        self.bullet = BulletClient()
        self.plugins: list[SimPlugin] = []
        try:
            self._build()
        except Exception:
            self.close()
            raise

    # ---- construction ---------------------------------------------------------------------
    def _build(self) -> None:
        c, w = self.bullet, self.world
        c.setGravity(0, 0, -GRAVITY)
        c.setPhysicsEngineParameter(fixedTimeStep=self.dt_s,
                                    numSolverIterations=self.cfg["solver_iterations"],
                                    deterministicOverlappingPairs=1)
        sx, sy = w.arena.size
        hgt = w.arena.wall_height
        floor = self._static_box("floor", (sx / 2, sy / 2, -0.05), (sx + 2, sy + 2, 0.1), 0.0, FLOOR_RGBA)
        c.changeDynamics(floor, -1, lateralFriction=0.8)
        t = WALL_THICKNESS_M
        walls = tuple(self._static_box(name, center, size, 0.0, WALL_RGBA) for name, center, size in (
            ("wall_x0", (-t / 2, sy / 2, hgt / 2), (t, sy + 2 * t, hgt)),
            ("wall_x1", (sx + t / 2, sy / 2, hgt / 2), (t, sy + 2 * t, hgt)),
            ("wall_y0", (sx / 2, -t / 2, hgt / 2), (sx, t, hgt)),
            ("wall_y1", (sx / 2, sy + t / 2, hgt / 2), (sx, t, hgt))))
        boxes = [self._static_box(f"box{i}", (box.center[0], box.center[1], box.size[2] / 2), box.size,
                                  box.yaw, BOX_RGBA) for i, box in enumerate(w.obstacles)]
        self.scene = BulletScene(c, room=(sx, sy, hgt), walls=walls, floor_body=floor,
                                 static={floor, *walls, *boxes})
        self.rovers = {name: RoverSim(self, name, a.start) for name, a in w.agents.items()
                       if name.startswith("rover")}
        self.persons = {p.name: PersonBody(c, p) for p in w.persons}
        self.drivers = {p.name: PersonDriver(p) for p in w.persons} \
            if self.cfg["person_driver"] == "internal" else {}
        self.ground_truth_bodies = list(self.rovers) + list(self.persons)
        self.periodic(self.cfg["ground_truth_rate_hz"], self._sample_ground_truth, "ground_truth")
        for spec in self.cfg["plugins"]:
            cls = load_plugin_class(spec)
            plugin = cls(**self.cfg["plugin_params"].get(spec, {}))
            self.plugins.append(plugin)
            plugin.attach(self)

    def _static_box(self, name, center, size, yaw, rgba) -> int:
        c = self.bullet
        half = [s / 2 for s in size]
        col = c.createCollisionShape(c.GEOM_BOX, halfExtents=half)
        vis = c.createVisualShape(c.GEOM_BOX, halfExtents=half, rgbaColor=list(rgba))
        body = c.createMultiBody(0.0, col, vis, list(center), c.getQuaternionFromEuler([0, 0, yaw]))
        return c.add_body(name, body)

    # ---- the plugin interface -------------------------------------------------------------
    @property
    def time_s(self) -> float:
        """Sim time [s] at the end of the last step."""
        return self.steps * self.dt_s

    def rng(self, stream: str) -> np.random.Generator:
        """An independent random stream, fixed by the seed and the stream's name."""
        return np.random.default_rng([self.seed, zlib.crc32(stream.encode())])

    def body_pose(self, name: str) -> tuple[tuple[float, float, float], tuple[float, float, float, float]]:
        """True pose of a named body in map (ENU): (xyz, quat_xyzw)."""
        pos, orn = self.bullet.getBasePositionAndOrientation(self.bullet.body(name))
        return tuple(pos), tuple(orn)

    def body_twist(self, name: str) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        """True (linear, angular) velocity of a named body in map."""
        if name in self._kinematic_twist:
            return self._kinematic_twist[name]
        lin, ang = self.bullet.getBaseVelocity(self.bullet.body(name))
        return tuple(lin), tuple(ang)

    def register_body(self, name: str, body_id: int, ground_truth: bool = True) -> int:
        """Gives a body created directly through `bullet` a name (and ground truth)."""
        self.bullet.add_body(name, body_id)
        if ground_truth:
            self.ground_truth_bodies.append(name)
        return body_id

    def add_kinematic_body(self, name: str, half_extents, rgba=(0.2, 0.2, 0.2, 1.0), xyz=(0.0, 0.0, 0.0),
                           quat_xyzw=(0.0, 0.0, 0.0, 1.0), collide: bool = True,
                           ground_truth: bool = True) -> KinematicBody:
        """A box body (mass 0) that the caller moves with `KinematicBody.set_pose`."""
        c = self.bullet
        col = c.createCollisionShape(c.GEOM_BOX, halfExtents=list(half_extents)) if collide else -1
        vis = c.createVisualShape(c.GEOM_BOX, halfExtents=list(half_extents), rgbaColor=list(rgba))
        body = c.createMultiBody(0.0, col, vis, list(xyz), list(quat_xyzw))
        self.register_body(name, body, ground_truth)
        self._kinematic_twist[name] = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
        return KinematicBody(self, name, body)

    def add_camera(self, topic: str, frame_id: str, body: str, model: CameraModel, rate_hz: float,
                   xyz=(0.0, 0.0, 0.0), quat_xyzw=(0.0, 0.0, 0.0, 1.0), link: str | None = None,
                   photometric: Photometric | None = None, parent_frame: str | None = None,
                   publish_tf: bool = True) -> CameraSensor:
        """A camera on body `body` (optionally its link `link`), whose optical frame (z forward,
        x right, y down) is at (xyz, quat_xyzw) in that body's (link's) frame. It emits an
        ImageOut on `topic` (the node publishes `<topic>/image_raw` and `<topic>/camera_info`,
        frame `frame_id`) at `rate_hz` sim time, and, with publish_tf, the static transform
        parent_frame -> frame_id (parent_frame defaults to '<body>/base_link'). `photometric`
        defaults to the simulator's camera_* parameters (sim.camera.IDEAL: exact images).
        The cameras are not synchronised, as separate devices are not: the k-th camera added
        captures at a phase of its period spread from the others' (0, 1/2, 1/4, 3/4, ... of it; the
        camera worker then renders one frame at a time)."""
        c = self.bullet
        bid = c.body(body)
        link_index = c.link_index(bid, link) if link else -1
        if photometric is None:
            photometric = Photometric.from_config(self.cfg)
        cam = CameraSensor(self, topic, frame_id, bid, link_index, xyz, quat_xyzw, model, photometric,
                           self.rng(topic))
        phase = _spread(len(self.cameras)) / rate_hz
        self.cameras.append(cam)
        self.periodic(rate_hz, cam.sample, f"camera:{topic}", phase)
        if publish_tf:
            self.static_transforms.append(StaticTransform(parent_frame or f"{body}/base_link", frame_id,
                                                          tuple(xyz), tuple(quat_xyzw)))
        return cam

    def periodic(self, rate_hz: float, fn: Callable[[float], None], name: str | None = None,
                 phase_s: float = 0.0) -> None:
        """Calls fn(t_s) at `rate_hz` in sim time from `phase_s` on, after the step; its wall time
        is accounted under `name` in `timer` (default: the function's name)."""
        self._periodic.append(_Periodic(rate_hz, fn, name or getattr(fn, "__name__", "periodic"), phase_s))

    def emit(self, output) -> None:
        self.sink(output)

    def camera_worker(self) -> CameraWorker:
        """The process rendering the cameras' frames (`camera_process`), started at the first frame,
        when every camera exists, with a copy of each camera's caster."""
        if self._camera_worker is None:
            self._camera_worker = CameraWorker([cam.caster for cam in self.cameras])
        return self._camera_worker

    def _deliver_frames(self, now: float) -> None:
        """Emits the captured frames due by `now` (their stamp: the capture time)."""
        frames = self._frames
        while frames and frames[0][0] <= now + 1e-9:
            _, cam, stamp, bgr = frames.popleft()
            if bgr is None:
                t0 = self.timer.clock()
                bgr, cpu_s = self._camera_worker.result()
                self.timer.add("camera_wait", self.timer.clock() - t0)
                self.timer.add(f"camera_worker:{cam.topic}", cpu_s)
            self.emit(ImageOut(cam.topic, stamp, cam.frame_id, bgr, cam.model))

    # ---- inputs ---------------------------------------------------------------------------
    def set_motor_cmd(self, rover: str, left: float, right: float) -> None:
        """Track commands in [-1, 1] (clipped), as the Arduino receives them: the only input to
        the Rover's motors (`/<rover>/motor_cmd`)."""
        body = self.rovers[rover].body
        body.cmd = (max(-1.0, min(1.0, float(left))), max(-1.0, min(1.0, float(right))))
        body.cmd_time_s = self.time_s

    def set_person_cmd_vel(self, person: str, v: float, w: float) -> None:
        self.persons[person].cmd = (float(v), float(w))

    # ---- running --------------------------------------------------------------------------
    def step(self) -> None:
        t, dt = self.time_s, self.dt_s
        timer = self.timer
        clock = timer.clock
        t0 = clock()
        for plugin in self.plugins:
            plugin.step(t, dt)
            t1 = clock()
            timer.add(f"plugin:{plugin.name}", t1 - t0)
            t0 = t1
        drivers = self.drivers
        for name, person in self.persons.items():
            state = person.state()
            driver = drivers.get(name)
            if driver is not None:
                pos, yaw = state
                person.cmd = driver.command(pos[0], pos[1], yaw)
            person.apply(dt, state)
        for rover in self.rovers.values():
            rover.before_step(t, dt)
        t1 = clock()
        self.bullet.stepSimulation()
        t2 = clock()
        self.steps += 1
        for rover in self.rovers.values():
            rover.after_step(dt)
        t3 = clock()
        timer.add("physics", t2 - t1)
        timer.add("control", (t1 - t0) + (t3 - t2))
        now = self.time_s
        for plugin in self.plugins:   # after Bullet, before the sensors sample the new state
            t0 = clock()
            plugin.after_step(now)
            timer.add(f"plugin:{plugin.name}", clock() - t0)
        if self._frames:
            self._deliver_frames(now)
        for p in self._periodic:
            p.poll(now, timer)

    def run_for(self, sim_s: float) -> None:
        for _ in range(int(round(sim_s / self.dt_s))):
            self.step()

    def _sample_ground_truth(self, t_s: float) -> None:
        """Each body's pose and twist on /sim/ground_truth/<body>, and every pose in one message on
        /sim/ground_truth (what the mission records: one message a sample, not one per body)."""
        poses = []
        for name in self.ground_truth_bodies:
            pos, orn = self.body_pose(name)
            lin, ang = self.body_twist(name)
            self.emit(OdomOut(f"/sim/ground_truth/{name}", t_s, "map", name, pos, orn, lin, ang,
                              (0.0,) * 6, (0.0,) * 6))
            poses.append((name, pos, orn))
        self.emit(PosesOut("/sim/ground_truth", t_s, "map", poses))

    def close(self) -> None:
        for plugin in self.plugins:
            try:
                plugin.close()
            except Exception as err:  # keep closing the others
                print(f"sim: plugin {type(plugin).__name__} failed to close: {err}")
        self.plugins = []
        if self._camera_worker is not None:
            self._camera_worker.close()
            self._camera_worker = None
        self.bullet.close()
        self._tmp.cleanup()

    def __enter__(self) -> Simulator:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
