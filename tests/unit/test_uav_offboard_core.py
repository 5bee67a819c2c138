"""The offboard logic (py_nodes/uav: core, MAVLink link, mocap health, TIMESYNC) against the
simulated flight controller over real MAVLink/UDP, in lock-step on sim time (no ROS, faster than
real time): take-off, refused setpoints, velocity setpoints, supply signal, landing at a site,
mocap degraded and lost. Every bound is in sim time; the truth is the FC model's state."""
import collections
import math

import numpy as np
import pytest

from py_nodes.uav.conversions import MAP_FRD, mocap_to_local, setpoint_to_local
from py_nodes.uav.fcu_url import parse_fcu_url
from py_nodes.uav.link import STREAM_RETRY_S, FcLink, message_id
from py_nodes.uav.mocap_health import DEGRADED, LOST, OK, HealthConfig, MocapHealth
from py_nodes.uav.nofly import Bounds, NoFlyMap
from py_nodes.uav.offboard import OffboardConfig, OffboardCore, Telemetry
from sar_common.frames import LocalFrame, enu_to_map_frd, yaw_of_quat
from sim.uav.fc import FlightController
from tests.support.uav_pilot import free_udp_port

START = (2.0, 2.0, 0.05)


class Rig:
    """FC (sim time) + FcLink + MocapHealth + OffboardCore wired as the node wires them."""

    def __init__(self, nofly: NoFlyMap, cfg: OffboardConfig | None = None, frame="frd",
                 vision_message="odometry", streams_off=(), **fc_params):
        comp_port = free_udp_port()
        self.fc = FlightController.from_params({
            "onboard_port": 0, "gcs_enabled": False, "companion_port": comp_port, "start_x": START[0],
            "start_y": START[1], "start_z": 0.0, **fc_params})
        fc_port = self.fc.endpoint.onboard_port
        self.frame = LocalFrame(frame)
        self.link = FcLink(parse_fcu_url(f"udp://127.0.0.1:{comp_port}@127.0.0.1:{fc_port}"),
                           lambda: self.fc.time_s, vision_message=vision_message, local_frame=frame,
                           streams_off=streams_off)
        self.health = MocapHealth(HealthConfig())
        self.core = OffboardCore(cfg or OffboardConfig(), nofly, log=lambda lvl, t: self.logs.append(t))
        self.logs: list[str] = []
        self.mocap_period = 0.01           # 100 Hz, as the simulated QTM
        self.mocap_on = True
        self.sent_setpoints: list = []
        self._next_mocap = self._next_tick = self._next_hb = self._next_ts = 0.0

    def close(self):
        self.link.close()
        self.fc.close()

    def truth(self) -> np.ndarray:
        return self.fc.vehicle.model.state.p.copy()

    def telemetry(self) -> Telemetry:
        from py_nodes.uav.conversions import local_to_map_state
        st = self.link.status
        s = local_to_map_state(st.position, st.velocity, st.quaternion, st.rates, self.frame)
        return Telemetry(connected=self.link.connected(3.0), armed=st.armed, mode=st.mode,
                         landed_state=st.landed_state, position_valid=self.link.position_valid(0.5),
                         position=s.position, velocity=s.velocity_map, yaw=yaw_of_quat(s.orientation))

    def step(self, dt=0.01):
        t = self.fc.time_s
        if self.mocap_on and t + 1e-9 >= self._next_mocap:
            self._next_mocap = t + self.mocap_period
            st = self.fc.vehicle.model.state
            pos, quat = enu_to_map_frd(st.p), MAP_FRD.quat_to_local(st.q)
            if self.health.check(t, pos, quat, t) is None:
                t_us = self.link.timesync.to_fc_us(t)
                if t_us is not None:
                    self.link.send_vision(t_us, *mocap_to_local(pos, quat, self.frame))
        if t + 1e-9 >= self._next_hb:
            self._next_hb = t + 1.0
            self.link.send_heartbeat()
        if t + 1e-9 >= self._next_ts:
            self._next_ts = t + 0.2
            self.link.send_timesync()
        if t + 1e-9 >= self._next_tick:
            self._next_tick = t + 0.05
            out = self.core.tick(t, self.telemetry(), self.health.update(t))
            if out.setpoint is not None:
                self.sent_setpoints.append(out.setpoint)
                self.link.send_setpoint(setpoint_to_local(out.setpoint, self.frame))
            for c in out.commands:
                self.link.send_command(c)
        self.fc.step(dt)
        self.link.poll(0.0)

    def run(self, seconds, until=None) -> bool:
        end = self.fc.time_s + seconds
        while self.fc.time_s < end:
            self.step()
            if until is not None and until():
                return True
        return until is None

    def call(self, result, seconds=60.0):
        assert self.run(seconds, until=result.done.is_set), "no result"
        return result.success, result.message


@pytest.fixture
def rig():
    made = []

    def make(nofly=None, cfg=None, **kwargs):
        r = Rig(nofly or NoFlyMap.empty(Bounds(0.0, 0.0, 10.0, 8.0)), cfg, **kwargs)
        made.append(r)
        assert r.run(5.0, until=lambda: r.core.health == OK and r.link.position_valid(0.5)
                     and r.link.timesync.synced)
        return r

    yield make
    for r in made:
        r.close()


def nofly_zone(x0, y0, x1, y1) -> NoFlyMap:
    blocked = np.zeros((80, 100), bool)
    blocked[int(y0 / 0.1):int(y1 / 0.1), int(x0 / 0.1):int(x1 / 0.1)] = True
    return NoFlyMap(blocked, 0.1, (0.0, 0.0))


def test_streams_it_does_not_read_are_switched_off_and_asked_again_when_they_come_back(rig):
    r = rig(streams_off=("ATTITUDE", "ODOMETRY"))
    seen = collections.Counter()
    r.link.listeners.append(lambda m: seen.update([m.get_type()]))
    r.run(3.0)
    assert seen["ATTITUDE"] == 0 and seen["ODOMETRY"] == 0, seen
    assert seen["ATTITUDE_QUATERNION"] >= 120 and seen["LOCAL_POSITION_NED"] >= 60, seen  # the rest kept
    assert r.link.sent["stream_off"] == 2
    # the FC back at its default rate (as after a reboot, or a request lost): asked again, once
    r.link.conn.mav.command_long_send(1, 1, 511, 0, float(message_id("ATTITUDE")), 0, 0, 0, 0, 0, 0)
    r.run(STREAM_RETRY_S + 1.0)
    seen.clear()
    r.run(2.0)
    assert seen["ATTITUDE"] == 0 and r.link.sent["stream_off"] == 3
    with pytest.raises(ValueError, match="NO_SUCH_MESSAGE"):
        message_id("NO_SUCH_MESSAGE")


def test_take_off_reaches_the_altitude_then_replies(rig):
    r = rig()
    z0 = r.truth()[2]
    ok, text = r.call(r.core.takeoff(0.0))
    assert ok, text
    assert abs(r.truth()[2] - z0 - 2.0) < 0.1 and r.link.status.mode == "OFFBOARD" and r.link.status.armed
    ok, text = r.call(r.core.takeoff(0.0))
    assert not ok and "already flying" in text
    # TIMESYNC: the FC's clock (sim time) is the rig's clock here: offset ~0, within the round trip
    assert abs(r.link.timesync.offset_s()) <= r.link.timesync.rtt_s() / 2 + 0.006


def test_refused_setpoints_never_become_the_target(rig):
    r = rig(nofly=nofly_zone(4.0, 4.0, 6.0, 6.0))
    assert r.call(r.core.takeoff(2.0))[0]
    here = tuple(r.truth())
    t = r.fc.time_s
    assert r.core.on_pose(t, (math.nan, 2.0, 2.0), math.nan) == "nan"
    assert r.core.on_pose(t, (5.0, 5.0, 2.0), math.nan) == "nofly"
    assert r.core.on_pose(t, (11.0, 2.0, 2.0), math.nan) == "arena"
    assert r.core.on_pose(t, (2.0, 2.0, 7.0), math.nan) == "altitude"
    assert r.core.on_twist(t, (math.inf, 0.0, 0.0), 0.0) == "nan"
    assert r.core.refused == {"nan": 2, "arena": 1, "altitude": 1, "nofly": 1}
    n = len(r.sent_setpoints)
    r.run(1.0)
    for sp in r.sent_setpoints[n:]:
        assert all(math.isfinite(v) for v in sp.position)
        assert math.dist(sp.position, here) < 0.1
    # a valid one is followed; the stream stopping → hold where it was
    for _ in range(60):
        r.core.on_pose(r.fc.time_s, (3.0, 2.5, 2.0), 0.0)
        r.run(0.1)
    assert math.dist(r.truth(), (3.0, 2.5, 2.0)) < 0.1
    # velocity toward the zone: refused once the look-ahead point is inside it
    p = r.truth()
    assert r.core.on_twist(r.fc.time_s, (2.0, 2.0, 0.0), 0.0) == "nofly"
    assert r.core.on_twist(r.fc.time_s, (0.3, 0.0, 0.0), 0.0) is None
    for _ in range(20):
        r.core.on_twist(r.fc.time_s, (0.3, 0.0, 0.0), 0.0)
        r.run(0.1)
    moved = r.truth() - p
    assert 0.35 < moved[0] < 0.75 and abs(moved[2]) < 0.05      # velocity on x, height held
    stale_at = r.truth()
    r.run(4.0)
    still = r.truth()
    r.run(1.0)
    assert np.linalg.norm(r.truth() - still) < 0.03               # stale → hold where it was then
    hold = r.core._hold.position                                   # where it was when the command aged
    assert np.linalg.norm(still - hold) < 0.05 and 0.05 < np.linalg.norm(np.array(hold) - stale_at) < 0.25
    assert any("holding" in t for t in r.logs)


def test_supply_signal_then_land_at_a_site(rig):
    r = rig(nofly=nofly_zone(4.0, 4.0, 6.0, 6.0))
    assert r.call(r.core.takeoff(2.0))[0]
    z_top = r.truth()[2]
    lows = []
    res = r.core.supply_signal(1.0, 1.0)
    r.run(60.0, until=lambda: (lows.append(r.truth()[2]), res.done.is_set())[1])
    assert res.success, res.message
    assert abs(min(lows) - 1.0) < 0.1 and abs(r.truth()[2] - z_top) < 0.1
    ok, text = r.call(r.core.land((5.0, 7.0, 0.0)))       # straight line crosses the zone
    assert not ok and "no-fly" in text
    ok, text = r.call(r.core.land((3.5, 1.0, 0.0)), 90.0)
    assert ok, text
    p = r.truth()
    assert math.hypot(p[0] - 3.5, p[1] - 1.0) < 0.2 and p[2] < 0.1 and not r.link.status.armed


def test_mocap_at_20_hz_is_degraded_within_a_second_and_lands(rig):
    r = rig()
    assert r.call(r.core.takeoff(1.5))[0]
    r.mocap_period = 0.05
    t0 = r.fc.time_s
    assert r.run(1.0, until=lambda: r.core.health == DEGRADED)
    assert r.fc.time_s - t0 < 1.0
    assert r.run(10.0, until=lambda: r.link.status.mode == "AUTO.LAND")
    assert r.run(15.0, until=lambda: not r.link.status.armed)
    assert r.truth()[2] < 0.1


def test_mocap_stopped_lands_within_two_seconds(rig):
    cfg = OffboardConfig(degraded_action="hold")
    r = rig(cfg=cfg)
    assert r.call(r.core.takeoff(1.5))[0]
    r.mocap_period = 0.05
    assert r.run(1.0, until=lambda: r.core.health == DEGRADED)
    assert r.core.task_name == "failsafe_hold" and r.link.status.mode == "OFFBOARD"
    r.mocap_on = False
    t0 = r.fc.time_s
    assert r.run(2.5, until=lambda: r.core.health == LOST)
    assert r.fc.time_s - t0 <= 2.05
    assert r.run(0.5, until=lambda: r.link.status.landed_state == "landing"
                 or r.link.status.mode.startswith("AUTO.LAND"))
    assert r.fc.time_s - t0 <= 2.6


@pytest.mark.parametrize("vision_message", ["odometry", "vision_position_estimate"])
def test_an_fc_without_ev_yaw_flies_in_ned(rig, vision_message):
    """EKF2_EV_CTRL without bit 3: the FC's heading is the compass's, its local frame NED; with
    fc_local_frame ned the mocap goes out in NED (ODOMETRY LOCAL_NED or VISION_POSITION_ESTIMATE)
    and the same map setpoints fly the same map points."""
    r = rig(frame="ned", vision_message=vision_message, EKF2_EV_CTRL=7, start_yaw=0.7)
    assert r.fc.vehicle.estimator.heading_source == "mag"
    assert r.call(r.core.takeoff(1.0))[0]
    for _ in range(50):
        r.core.on_pose(r.fc.time_s, (3.0, 2.5, 1.05), math.nan)
        r.run(0.1)
    assert math.dist(r.truth(), (3.0, 2.5, 1.05)) < 0.1
    lp = r.link.status.position                                    # telemetry in NED: x north = map y
    assert math.dist(lp, (2.5, 3.0, -1.05)) < 0.15
    assert r.call(r.core.land(None), 60.0)[0] and r.truth()[2] < 0.1
