"""The offboard node's pure logic by table (no ROS, no sockets): fcu_url parsing, ENU↔local frame
conversions of setpoints, mocap and telemetry, the no-fly map, TIMESYNC, mocap health."""
import math
import random

import numpy as np
import pytest

from py_nodes.uav.conversions import (
    TM_VX,
    TM_X,
    TM_YAW,
    TM_YAW_RATE,
    TM_Z,
    MapSetpoint,
    local_to_map_state,
    mocap_to_local,
    mocap_to_map,
    setpoint_to_local,
)
from py_nodes.uav.fcu_url import FcuUrlError, parse_fcu_url
from py_nodes.uav.mocap_health import DEGRADED, LOST, OK, HealthConfig, MocapHealth
from py_nodes.uav.nofly import Bounds, MapError, NoFlyMap
from py_nodes.uav.timesync import TimeSync
from sar_common.frames import LocalFrame, enu_to_map_frd, quat_from_euler, quat_to_euler, quat_to_matrix
from sim.world import parse_world, write_no_fly_map

NAN = math.nan


@pytest.mark.parametrize("url, kind, device, remote, baud", [
    ("udp://:14540@127.0.0.1:14580", "udp", "udpin:0.0.0.0:14540", ("127.0.0.1", 14580), 57600),
    ("udp://127.0.0.1:14540@192.0.2.7:14557", "udp", "udpin:127.0.0.1:14540", ("192.0.2.7", 14557), 57600),
    ("udp://:14540@", "udp", "udpin:0.0.0.0:14540", None, 57600),
    ("udpin://0.0.0.0:14540", "udpin", "udpin:0.0.0.0:14540", None, 57600),
    ("udpout://127.0.0.1:14580", "udpout", "udpout:127.0.0.1:14580", ("127.0.0.1", 14580), 57600),
    ("tcp://127.0.0.1:5760", "tcp", "tcp:127.0.0.1:5760", None, 57600),
    ("tcp-l://:5760", "tcpin", "tcpin:0.0.0.0:5760", None, 57600),
    ("/dev/ttyACM0:921600", "serial", "/dev/ttyACM0", None, 921600),
    ("serial:///dev/ttyUSB0:57600", "serial", "/dev/ttyUSB0", None, 57600),
    ("serial:///dev/ttyAMA0", "serial", "/dev/ttyAMA0", None, 57600),
])
def test_fcu_url_forms(url, kind, device, remote, baud):
    u = parse_fcu_url(url)
    assert (u.kind, u.device, u.remote, u.baud) == (kind, device, remote, baud)


def test_fcu_url_ids_and_errors():
    assert parse_fcu_url("udp://:14540@127.0.0.1:14580?ids=2,190").ids == (2, 190)
    for bad in ("", "http://x:1", "udpin://host", "udp://:99999@x:1", "serial://ttyS0:57600", "udp://:1?ids=a"):
        with pytest.raises(FcuUrlError):
            parse_fcu_url(bad)


# ------------------------------------------------------------------------------------- frames
@pytest.mark.parametrize("frame, map_p, local_p, map_yaw, local_yaw", [
    ("frd", (1.0, 2.0, 3.0), (1.0, -2.0, -3.0), 0.3, -0.3),
    ("ned", (1.0, 2.0, 3.0), (2.0, 1.0, -3.0), 0.0, math.pi / 2),
    ("ned", (1.0, 2.0, 3.0), (2.0, 1.0, -3.0), math.pi / 2, 0.0),
])
def test_setpoint_to_local(frame, map_p, local_p, map_yaw, local_yaw):
    sp = setpoint_to_local(MapSetpoint(position=map_p, yaw=map_yaw), LocalFrame(frame))
    assert np.allclose(sp.position, local_p) and math.isclose(math.remainder(sp.yaw - local_yaw, 2 * math.pi),
                                                              0.0, abs_tol=1e-9)
    assert sp.type_mask & (TM_X | TM_Z | TM_VX) == TM_VX and not sp.type_mask & TM_YAW
    assert sp.type_mask & TM_YAW_RATE


def test_mixed_setpoint_masks_the_unused_axes():
    # velocity in x, y (map), height by position; yaw rate +0.5 rad/s counter-clockwise
    sp = setpoint_to_local(MapSetpoint(position=(NAN, NAN, 2.0), velocity=(0.5, -0.2, 0.0), yaw_rate=0.5),
                           LocalFrame("ned"))
    assert sp.type_mask & 0b111 == 0b011                       # x, y masked; z used
    assert sp.type_mask & 0b111000 == 0                         # all velocities used
    assert np.allclose(sp.velocity, (-0.2, 0.5, -0.0)) and sp.position[2] == -2.0
    assert sp.yaw_rate == -0.5 and sp.type_mask & TM_YAW and not sp.type_mask & TM_YAW_RATE
    assert not any(math.isnan(v) for v in (*sp.position, *sp.velocity, sp.yaw, sp.yaw_rate))


@pytest.mark.parametrize("frame", ["frd", "ned"])
def test_mocap_and_telemetry_round_trip(frame):
    rng = np.random.default_rng(3)
    lf = LocalFrame(frame)
    for _ in range(20):
        p = rng.uniform(-5, 5, 3)
        q = quat_from_euler(*rng.uniform(-0.5, 0.5, 2), rng.uniform(-3, 3))
        # what the splitter sends: map-FRD position, body FRD in map-FRD
        p_frd, q_frd = enu_to_map_frd(p), LocalFrame("frd").quat_to_local(q)
        pm, qm = mocap_to_map(p_frd, q_frd)
        assert np.allclose(pm, p) and np.allclose(np.abs(np.dot(qm, q)), 1.0)
        p_local, q_local = mocap_to_local(p_frd, q_frd, lf)
        assert np.allclose(p_local, lf.vec_to_local(p))
        # the FC reports that pose back: the node publishes the same map pose
        v = rng.uniform(-1, 1, 3)
        s = local_to_map_state(p_local, lf.vec_to_local(v), q_local, (0.1, 0.2, 0.3), lf)
        assert np.allclose(s.position, p) and np.allclose(s.velocity_map, v)
        assert np.allclose(np.abs(np.dot(s.orientation, q)), 1.0)
        assert np.allclose(s.rates_body, (0.1, -0.2, -0.3))
        # body twist: the map velocity seen in body FLU
        assert np.allclose(quat_to_matrix(q).T @ v, s.velocity_body)
    # FRD with a yaw of 30 degrees in the map: -30 in the FRD frame
    _, q_local = mocap_to_local((0, 0, 0), LocalFrame("frd").quat_to_local(quat_from_euler(0, 0, 0.5)),
                                LocalFrame("frd"))
    assert math.isclose(quat_to_euler(q_local)[2], -0.5, abs_tol=1e-9)


# ------------------------------------------------------------------------------------- no-fly map
def test_no_fly_map_from_a_world(tmp_path):
    world = parse_world({"arena": {"size": [10.0, 8.0]}, "agents": {"rover1": {"start": [1, 1, 0]}},
                         "no_fly_zones": [{"polygon": [[0.3, 6.2], [2.0, 6.2], [2.0, 7.7], [0.3, 7.7]]}]})
    m = NoFlyMap.load(write_no_fly_map(world, tmp_path, resolution=0.05))
    assert m.bounds == Bounds(0.0, 0.0, 10.0, 8.0)
    assert m.contains(1.0, 7.0) and m.contains(0.31, 6.21) and m.contains(1.99, 7.69)
    assert not m.contains(2.1, 7.0) and not m.contains(1.0, 6.1) and not m.contains(5.0, 4.0)
    assert not m.contains(-1.0, 7.0) and not m.contains(NAN, 7.0)
    assert m.inside(5.0, 4.0) and not m.inside(10.5, 4.0) and not m.inside(9.9, 4.0, margin=0.3)
    assert 1.7 * 1.5 <= m.area_m2() <= 1.7 * 1.5 + 6.4 * 0.05 + 0.01
    assert not m.segment_clear((3.0, 7.0), (0.1, 6.9)) and m.segment_clear((3.0, 7.0), (3.0, 1.0))


def test_no_fly_map_errors_and_negate(tmp_path):
    import cv2
    img = np.full((10, 20), 254, np.uint8)
    img[0:2, 0:2] = 0                                      # top-left = high y, low x
    cv2.imwrite(str(tmp_path / "m.png"), img)
    (tmp_path / "m.yaml").write_text("image: m.png\nresolution: 0.5\norigin: [1.0, -1.0, 0.0]\nnegate: 0\n"
                                     "occupied_thresh: 0.65\nfree_thresh: 0.196\n")
    m = NoFlyMap.load(tmp_path / "m.yaml")
    assert m.bounds == Bounds(1.0, -1.0, 11.0, 4.0)
    assert m.contains(1.2, 3.8) and not m.contains(1.2, -0.8)
    (tmp_path / "n.yaml").write_text("image: m.png\nresolution: 0.5\norigin: [1.0, -1.0, 0.0]\nnegate: 1\n")
    assert NoFlyMap.load(tmp_path / "n.yaml").contains(1.2, -0.8)       # negated: white is occupied
    (tmp_path / "bad.yaml").write_text("image: none.png\nresolution: 0.5\norigin: [0, 0, 0]\n")
    with pytest.raises(MapError, match="image"):
        NoFlyMap.load(tmp_path / "bad.yaml")
    (tmp_path / "rot.yaml").write_text("image: m.png\nresolution: 0.5\norigin: [0, 0, 0.5]\n")
    with pytest.raises(MapError, match="rotated"):
        NoFlyMap.load(tmp_path / "rot.yaml")


# ------------------------------------------------------------------------------------- TIMESYNC
def test_timesync_takes_the_shortest_round_trip():
    rng = random.Random(5)
    offset = 1234.5678                       # FC clock - our clock [s]
    ts = TimeSync()
    assert ts.to_fc_us(10.0) is None
    ts.on_fc_time(10.0 + offset - 0.004, 10.0)           # coarse: a telemetry stamp 4 ms old
    assert abs(ts.offset_s() - (offset - 0.004)) < 1e-9 and not ts.synced
    t = 10.0
    for _ in range(40):
        up, down = rng.uniform(0.0005, 0.02), rng.uniform(0.0005, 0.02)   # asymmetric, jittered
        ts1 = ts.request(t)
        tc1 = int(round((t + up + offset) * 1e9))
        t += up + down
        assert ts.on_answer(tc1, ts1, t)
        t += 0.2
    assert ts.synced and abs(ts.offset_s() - offset) < 0.003
    assert abs(ts.to_fc_us(t) - (t + offset) * 1e6) < 3000
    assert not ts.on_answer(123, 999, t)                  # not our request
    # the FC rebooted: its clock jumped back by 1000 s; the estimate starts over
    for _ in range(3):
        ts1 = ts.request(t)
        t += 0.002
        ts.on_answer(int(round((t - 0.001 + offset - 1000.0) * 1e9)), ts1, t)
    assert ts.resets == 1 and abs(ts.offset_s() - (offset - 1000.0)) < 0.002


# ------------------------------------------------------------------------------------- mocap health
def feed(h: MocapHealth, t0: float, t1: float, rate: float, pos=lambda t: (0.0, 0.0, -1.0), latency=0.005,
         states=None):
    t = t0
    while t < t1:
        h.check(t - latency, pos(t), (0.0, 0.0, 0.0, 1.0), t)
        state = h.update(t)
        if states is not None:
            states.append((t, state))
        t += 1.0 / rate
    return t


def test_mocap_health_rate_states():
    h = MocapHealth(HealthConfig())
    assert h.update(0.0) == LOST
    states = []
    t = feed(h, 0.0, 3.0, 100.0, states=states)
    assert h.state == OK and min(t for t, s in states if s == OK) <= 1.1
    t_drop = t
    states = []
    t = feed(h, t, t + 2.0, 20.0, states=states)
    first_degraded = min(tt for tt, s in states if s == DEGRADED)
    assert 0.3 < first_degraded - t_drop < 1.0          # dropped to 20 Hz: degraded within 1 s
    t = feed(h, t, t + 2.0, 100.0)
    assert h.state == OK
    # nothing for 2 s: lost
    assert h.update(t + 1.9) != LOST and h.update(t + 2.01) == LOST


def test_mocap_health_rejects_implausible_samples():
    h = MocapHealth(HealthConfig())
    q = (0.0, 0.0, 0.0, 1.0)
    assert h.check(1.0, (0.0, 0.0, -1.0), q, 1.005) is None
    assert h.check(1.01, (NAN, 0.0, -1.0), q, 1.015) == "nan"
    assert h.check(1.01, (0.0, 0.0, -1.0), (0.0, 0.0, 0.0, 0.5), 1.015) == "quaternion"
    assert h.check(1.0, (0.0, 0.0, -1.0), q, 1.015) == "order"           # same stamp again
    assert h.check(0.5 + 0.6, (0.0, 0.0, -1.0), q, 1.5) == "stale"       # 0.4 s old on arrival
    assert h.check(1.9, (0.0, 0.0, -1.0), q, 1.6) == "future"
    assert h.check(1.02, (0.5, 0.0, -1.0), q, 1.025) == "jump"           # 0.5 m in 20 ms: 25 m/s
    assert h.check(1.02, (0.05, 0.0, -1.0), q, 1.025) is None            # 2.5 m/s: flyable
    assert h.rejected == {"nan": 1, "quaternion": 1, "order": 1, "stale": 1, "future": 1, "jump": 1}
    assert h.accepted == 2


# ------------------------------------------------------------------------------------- the profile
def test_uav_profile_gives_the_offboard_node_its_link_and_the_operators_no_fly_map(tmp_path):
    from launch_py.model import ProfileError
    from launch_py.profiles_index import load_profile

    world = parse_world({"arena": {"size": [6.0, 5.0]}, "agents": {"rover1": {"start": [1, 1, 0]}},
                         "no_fly_zones": [{"polygon": [[1.0, 1.0], [2.0, 1.0], [2.0, 2.0], [1.0, 2.0]]}]})
    yml = write_no_fly_map(world, tmp_path)
    profile = load_profile("uav")
    nodes = {n.name: n for n in profile.nodes(profile.parse_args([
        "fcu_url:=/dev/ttyACM0:921600", f"no_fly_map:={yml}", "offboard_params:=degraded_action=hold"]))}
    params = nodes["uav_offboard"].resolved_params()
    assert params["fcu_url"] == "/dev/ttyACM0:921600" and params["degraded_action"] == "hold"
    m = NoFlyMap.load(params["no_fly_map"])                    # the operator's map, nothing else of a world
    assert m.bounds == Bounds(0.0, 0.0, 6.0, 5.0) and m.contains(1.5, 1.5)
    assert not any("person" in str(v) for v in params.values())
    # by default the world's zones, written as an operator's map file
    params = {n.name: n for n in profile.nodes(profile.parse_args([]))}["uav_offboard"].resolved_params()
    assert params["fcu_url"] == "udp://:14540@127.0.0.1:14580"
    assert NoFlyMap.load(params["no_fly_map"]).contains(1.0, 7.0)     # visionen's zone
    with pytest.raises(ProfileError, match="offboard_params"):
        profile.nodes(profile.parse_args(["offboard_params:=no_such=1"]))
