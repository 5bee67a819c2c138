"""Sensor fusion around the planar EKF (robot_localization's dual-EKF pattern, TR §5.2.2). No rospy.

- `BufferedFilter`: one EKF that honours time stamps. Measurements are applied in stamp order;
  one that arrives late (motion capture is ~4 ms old when it arrives, after IMU samples taken
  later) is inserted into a short history: the filter is rolled back to the state just before
  its stamp and the later measurements are replayed (robot_localization's smooth_lagged_data).
  Measurements older than the history are rejected and counted. Pose measurements pass a
  Mahalanobis gate; if every pose is gated for longer than `gate_reset_s` the filter is taken to
  be lost and is reset to the measured pose.
- `StampOrder`: the node's three subscriptions run in three threads; a thread that falls behind
  delivers a burst of old measurements after the others' newer ones, and each of them would roll
  the filters back and replay everything after it (measured: ~3 000 replays per second of sensor
  time in a loaded process, which made it fall further behind). StampOrder holds each
  measurement until every live stream has passed its stamp (delivered a later one, or its next
  is not due before it) and releases them in stamp order; only a measurement later than
  `window_s` still goes through the filters' replay.
- `Estimator`: the odom-frame filter (wheel twist + gyro: continuous, never jumps) and, when
  motion capture is the localisation source, the map-frame filter (the same + mocap pose), and
  the transform map ← odom = map_T_base · (odom_T_base)^-1 of the two at one stamp.
"""
from __future__ import annotations

import bisect
import heapq
import itertools
import math
from collections import Counter
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np

from py_nodes.estimation.ekf import BG, N, PlanarEkf, ProcessNoise, V, W, h_gyro, h_speed, h_yaw_rate
from sar_common.frames import wrap_pi
from sar_common.params import ParamSchema

SCHEMA = Path(__file__).resolve().parents[1] / "config" / "state_estimator.yaml"

SOURCES = ("mocap", "slam", "none")
CLOCK_JUMP_S = 5.0  # a measurement this much older than the filter's time: the clock went back


@dataclass(frozen=True)
class Measurement:
    stamp: float          # [s] the sensor's time stamp
    kind: str             # twist (z = [v, w]), gyro (z = [w_z]), pose (z = [x, y, yaw])
    z: tuple
    R: tuple              # its covariance, rows of nested sequences (diagonal for twist)


class BufferedFilter:
    """An EKF with a history of measurements and states for delayed measurements."""

    def __init__(self, ekf: PlanarEkf, history_s: float, pose_gate_chi2: float = 0.0,
                 gate_reset_s: float = 0.0, pose_initialised: bool = True):
        self.ekf = ekf
        self.history_s = history_s
        self.pose_gate_chi2 = pose_gate_chi2
        self.gate_reset_s = gate_reset_s
        self.pose_initialised = pose_initialised
        self.counts: Counter = Counter()
        self.last_pose_stamp: float | None = None   # stamp of the last accepted pose
        self._gated_since: float | None = None
        self._stamps: list[float] = []
        # (measurement, state after it, pose_initialised after it)
        self._hist: list[tuple[Measurement, PlanarEkf, bool]] = []
        self._base = (ekf.copy(), pose_initialised)  # the state before the first one in the history

    @property
    def t(self) -> float:
        return self.ekf.t

    def add(self, m: Measurement) -> str:
        """Fuses m; returns what happened: applied, gated, too_old, initialised or reset."""
        if m.stamp < self._base[0].t:
            self.counts["too_old"] += 1
            return "too_old"
        if m.stamp >= self.ekf.t:
            out = self._apply(m)
            self._record(m)
            self._prune()
            return out
        # delayed: roll back to the state before m.stamp, apply m, replay what came after it
        i = bisect.bisect_right(self._stamps, m.stamp)
        later = self._hist[i:]
        before, self.pose_initialised = self._hist[i - 1][1:] if i > 0 else self._base
        self.ekf.restore(before)
        del self._hist[i:], self._stamps[i:]
        out = self._apply(m)
        self._record(m)
        for later_m, _, _ in later:
            self._apply(later_m, replay=True)
            self._record(later_m)
        self.counts["delayed"] += 1
        self.counts["replayed"] += len(later)
        return out

    def _record(self, m: Measurement) -> None:
        self._stamps.append(m.stamp)
        self._hist.append((m, self.ekf.copy(), self.pose_initialised))

    def _apply(self, m: Measurement, replay: bool = False) -> str:
        self.ekf.predict(m.stamp)
        if m.kind == "pose" and not self.pose_initialised:  # the first pose: taken as it is
            self.ekf.set_pose(*m.z, m.R)
            self.pose_initialised = True
            self.last_pose_stamp = m.stamp
            self.counts["pose_initialised"] += 0 if replay else 1
            return "initialised"
        out = "applied"
        if m.kind == "gyro":
            self.ekf.update_scalar(m.z[0], h_gyro, m.R[0][0])
        elif m.kind == "twist":  # R diagonal: two scalar updates
            self.ekf.update_scalar(m.z[0], h_speed, m.R[0][0])
            self.ekf.update_scalar(m.z[1], h_yaw_rate, m.R[1][1])
        else:
            res = self.ekf.update_pose(m.z, m.R, self.pose_gate_chi2)
            if res.accepted:
                self._gated_since = None
                self.last_pose_stamp = m.stamp if self.last_pose_stamp is None else max(
                    self.last_pose_stamp, m.stamp)
            else:
                out = "gated"
                if self._gated_since is None:
                    self._gated_since = m.stamp
                elif self.gate_reset_s > 0 and m.stamp - self._gated_since > self.gate_reset_s:
                    self.ekf.set_pose(*m.z, m.R)
                    self._gated_since = None
                    self.last_pose_stamp = m.stamp
                    out = "reset"
        if not replay:
            self.counts[f"{m.kind}_{out}"] += 1
        return out

    def _prune(self) -> None:
        cut = bisect.bisect_left(self._stamps, self.ekf.t - self.history_s)
        if cut > 0:
            self._base = self._hist[cut - 1][1:]
            del self._hist[:cut], self._stamps[:cut]


class StampOrder:
    """A reorder buffer for measurements of several streams (see the module's docstring).

    A measurement is released once every live stream has passed its stamp: the stream has
    delivered a later one, or its next one is not due before it (newest stamp + 3/4 of the
    stream's period, learnt from its stamps: periodic sensors are not waited for a period; a
    stream whose period is not known yet is waited for). A stream is live if it has delivered
    within `window_s` of the newest stamp of all, so one that stalls or stops (motion capture out
    of sight) holds the others back by at most `window_s`; what it delivers later goes through
    the filters' replay. A stamp more than `jump_s` older than the newest is a clock that went
    back: everything held is released and the buffer starts over."""

    DUE_FRACTION = 0.75   # of a stream's period: its next stamp is taken to come no earlier

    def __init__(self, window_s: float, jump_s: float = CLOCK_JUMP_S):
        self.window_s = window_s
        self.jump_s = jump_s
        self._heap: list = []
        self._seq = itertools.count()   # ties in stamp keep arrival order; items are never compared
        self._latest: dict[str, float] = {}
        self._period: dict[str, float] = {}
        self._ready: list = []

    def push(self, stream: str, stamp: float, item) -> None:
        newest = max(self._latest.values(), default=-math.inf)
        if stamp < newest - self.jump_s:
            self._ready = self.release_all()
            self._latest.clear()
            self._period.clear()
        last = self._latest.get(stream)
        if last is None or stamp > last:
            gap = None if last is None else stamp - last
            period = self._period.get(stream)
            # the mean of gaps up to 1.5 periods: a sample lost now and then, or a dropout, is no period
            if gap is not None and gap < self.window_s:
                if period is None:
                    self._period[stream] = gap
                elif gap <= 1.5 * period:
                    self._period[stream] = 0.9 * period + 0.1 * gap
            self._latest[stream] = stamp
        heapq.heappush(self._heap, (stamp, next(self._seq), item))

    def pop_ready(self) -> list:
        """The released items, in stamp order."""
        out, self._ready = self._ready, []
        if not self._heap:
            return out
        newest = max(self._latest.values())
        horizon = min(t + self.DUE_FRACTION * self._period.get(s, 0.0)
                      for s, t in self._latest.items() if t >= newest - self.window_s)
        while self._heap and self._heap[0][0] <= horizon:
            out.append(heapq.heappop(self._heap)[2])
        return out

    def release_all(self) -> list:
        """Everything held, in stamp order (the end of a recording)."""
        out, self._ready = self._ready, []
        out.extend(heapq.heappop(self._heap)[2] for _ in range(len(self._heap)))
        return out

    def __len__(self) -> int:
        return len(self._heap) + len(self._ready)


def compose_map_odom(map_pose, odom_pose) -> tuple[float, float, float]:
    """map_T_odom = map_T_base · (odom_T_base)^-1 for planar poses (x, y, yaw)."""
    xm, ym, tm = map_pose
    xo, yo, to = odom_pose
    th = wrap_pi(tm - to)
    c, s = math.cos(th), math.sin(th)
    return xm - (c * xo - s * yo), ym - (s * xo + c * yo), th


def apply_pose(a, b) -> tuple[float, float, float]:
    """a · b for planar poses (x, y, yaw): b expressed in a's parent frame."""
    c, s = math.cos(a[2]), math.sin(a[2])
    return a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], wrap_pi(a[2] + b[2])


@dataclass(frozen=True)
class EstimatorConfig:
    """The estimator's settings; the defaults and their reasons are declared once, in the node's
    schema (py_nodes/config/state_estimator.yaml): build it with `from_params`."""
    localization_source: str
    noise: ProcessNoise
    history_s: float
    mocap_gate_chi2: float
    gate_reset_s: float
    publish_rate_hz: float
    init_speed_var: float
    init_bias_var: float
    odom_yaw_rate_min_std: float
    gyro_min_std: float
    mocap_min_position_std: float
    mocap_min_yaw_std: float
    init_pose_var: float = 1e-9   # the odom frame's origin is the start pose, exactly

    def __post_init__(self):
        if self.localization_source not in SOURCES:
            raise ValueError(f"localization_source {self.localization_source!r} is not one of {SOURCES}")

    @classmethod
    def from_params(cls, p: dict) -> EstimatorConfig:
        """From the node's resolved parameters (sar_common.params.ParamSchema.resolve)."""
        noise = ProcessNoise(**{f.name: p[f.name] for f in fields(ProcessNoise)})
        names = [f.name for f in fields(cls) if f.name not in ("noise", "init_pose_var")]
        return cls(noise=noise, **{n: p[n] for n in names})


def default_params(**overrides) -> dict:
    """The schema's defaults, overlaid with `overrides` (checked against the schema)."""
    return ParamSchema.from_yaml(SCHEMA).resolve(overrides)


@dataclass(frozen=True)
class Output:
    """What the node publishes, all at one stamp."""
    stamp: float
    odom_pose: tuple[float, float, float]      # odom_T_base
    twist: tuple[float, float]                 # (v, w) in base_link, from the odom filter
    odom_cov: np.ndarray                       # 6x6 covariance of the odom filter
    map_pose: tuple[float, float, float] | None   # map_T_base (mocap source only)
    map_cov: np.ndarray | None
    map_odom: tuple[float, float, float] | None   # map_T_odom to publish; None: not ours (slam)


class Estimator:
    """Both filters and the choice of who owns map → odom (`localization_source`):
    mocap: the map filter's map_T_odom; slam: none (SLAM publishes it); none: identity (odom
    anchored to the map at start), so that the TF tree is complete without any localisation."""

    def __init__(self, cfg: EstimatorConfig):
        self.cfg = cfg
        self.odom: BufferedFilter | None = None
        self.map: BufferedFilter | None = None
        self._last_output = -math.inf
        self.restarts = 0   # how often the clock went back and the filters started over

    def _start(self, t: float) -> None:
        self._last_output = -math.inf
        c = self.cfg
        cov = np.diag([c.init_pose_var] * 3 + [c.init_speed_var] * 2 + [c.init_bias_var])
        self.odom = BufferedFilter(PlanarEkf(c.noise, t, np.zeros(N), cov), c.history_s)
        if c.localization_source == "mocap":
            # until the first motion-capture pose the map is anchored at the odom origin
            self.map = BufferedFilter(PlanarEkf(c.noise, t, np.zeros(N), cov.copy()), c.history_s,
                                      c.mocap_gate_chi2, c.gate_reset_s, pose_initialised=False)

    def _add(self, m: Measurement) -> None:
        if self.odom is not None and m.stamp < self.odom.t - max(CLOCK_JUMP_S, 2 * self.cfg.history_s):
            self.odom = self.map = None  # the clock went back (simulator or bag restarted): start over
            self.restarts += 1
        if self.odom is None:
            self._start(m.stamp)
        self.odom.add(m)
        if self.map is not None:
            self.map.add(m)

    # ------------------------------------------------------------------------------ inputs
    def add_twist(self, stamp: float, v: float, w: float, var_v: float, var_w: float) -> None:
        """Wheel odometry's twist (forward speed, yaw rate) and its variances."""
        var_w = max(var_w, self.cfg.odom_yaw_rate_min_std ** 2)
        self._add(Measurement(stamp, "twist", (v, w), ((max(var_v, 1e-8), 0.0), (0.0, var_w))))

    def add_gyro(self, stamp: float, wz: float, var: float) -> None:
        """The IMU's yaw rate (gyro z, base_link) and its variance."""
        var = max(var, self.cfg.gyro_min_std ** 2)
        self._add(Measurement(stamp, "gyro", (wz,), ((var,),)))

    def add_mocap(self, stamp: float, x: float, y: float, yaw: float, cov3) -> str:
        """A motion-capture pose in the map frame with its 3x3 covariance (x, y, yaw); returns
        the outcome (see BufferedFilter.add), or 'unused' when mocap is not the source."""
        if self.map is None:
            return "unused"
        c = self.cfg
        floor = (c.mocap_min_position_std ** 2, c.mocap_min_position_std ** 2, c.mocap_min_yaw_std ** 2)
        cov3 = tuple(tuple(max(float(cov3[i][j]), floor[i]) if i == j else float(cov3[i][j])
                           for j in range(3)) for i in range(3))
        return self.map.add(Measurement(stamp, "pose", (x, y, yaw), cov3))

    # ------------------------------------------------------------------------------ output
    def output_due(self) -> bool:
        """True when a new output is due at the publish rate (driven by measurement stamps)."""
        if self.odom is None:
            return False
        return self.odom.t - self._last_output >= 1.0 / self.cfg.publish_rate_hz - 1e-6

    def output(self) -> Output | None:
        if self.odom is None:
            return None
        t = self.odom.t if self.map is None else max(self.odom.t, self.map.t)
        odom = self.odom.ekf.copy()
        odom.predict(t)
        map_pose = map_cov = None
        if self.map is not None:
            mp = self.map.ekf.copy()
            mp.predict(t)
            map_pose, map_cov = mp.pose(), mp.P
            map_odom = compose_map_odom(map_pose, odom.pose())
        elif self.cfg.localization_source == "none":
            map_odom = (0.0, 0.0, 0.0)
        else:
            map_odom = None
        self._last_output = self.odom.t
        return Output(t, odom.pose(), (float(odom.s[V]), float(odom.s[W])), odom.P, map_pose, map_cov,
                      map_odom)

    def gyro_bias(self) -> float:
        f = self.map if self.map is not None and self.map.pose_initialised else self.odom
        return float(f.ekf.s[BG]) if f is not None else 0.0

    def stats(self) -> dict:
        out = {}
        for name, f in (("odom", self.odom), ("map", self.map)):
            if f is not None:
                out[name] = dict(f.counts)
        if self.map is not None and self.map.last_pose_stamp is not None:
            out["mocap_age_s"] = round(self.map.t - self.map.last_pose_stamp, 3)  # dropout so far
        return out
