"""uav_offboard against the simulated UAV (the pybullet simulator at real time, its PX4-like flight
controller behind MAVLink/UDP, the realistic mocap through the simulated QTM, the Qualisys bridge
and the splitter; tests/support/uav_offboard_rig.py). A MAVLink tap between the node and the FC
records the traffic: what the FC was sent is checked there. The link loses 5 % of its UDP
packets both ways (a network namespace the test creates; lossless where none can be made).
Ground truth is the simulator's (/sim/ground_truth/uav1, tests only). Bounds are in sim time or
on the FC's own clock."""
import math
import statistics
import time

import pytest

from tests.support.uav_offboard_rig import lossy_rig, udp_dropped

ZONE = ((0.3, 6.2), (2.0, 7.7))          # the visionen world's no-fly zone [m, map]
SITE = (3.0, 1.2, 0.0)                   # clear floor: 1 m from the Rover, off every box


def in_zone(x, y):
    return ZONE[0][0] <= x <= ZONE[1][0] and ZONE[0][1] <= y <= ZONE[1][1]


@pytest.fixture(scope="module")
def rig(tmp_path_factory):
    with lossy_rig(tmp_path_factory.mktemp("uav_offboard")) as r:
        yield r


def test_take_off_refused_setpoints_supply_signal_and_landing_at_a_site(rig):
    tap = rig.tap
    z0 = rig.send(cmd="state")["truth"][2]
    out = rig.send(cmd="takeoff", altitude=2.0)
    assert out["ok"], out
    assert abs(out["truth"][2] - z0 - 2.0) < 0.1, out            # 2.0 ± 0.1 m above the start, at the reply
    assert out["state"]["mode"] == "OFFBOARD" and out["state"]["armed"]
    here = out["truth"]

    # NaN and no-fly setpoints: refused; nothing of them on the wire
    t_mark = time.monotonic()
    rig.send(cmd="pose", xyz=[math.nan, 2.5, 2.0], n=10, hz=20)
    rig.send(cmd="pose", xyz=[1.0, 7.0, 2.0], n=20, hz=20)
    rig.send(cmd="pose", xyz=[here[0], here[1], math.inf], n=5, hz=20)
    sps = tap.messages("to_fc", "SET_POSITION_TARGET_LOCAL_NED", since=t_mark)
    assert len(sps) >= 15                                         # the stream went on (20 Hz)
    for m in sps:
        vals = [m.x, m.y, m.z, m.vx, m.vy, m.vz, m.yaw, m.yaw_rate]
        assert all(math.isfinite(v) for v in vals), m
        if not m.type_mask & 0b11:                                # x, y used: map (x, -y) in map-FRD
            assert not in_zone(m.x, -m.y), m
            assert math.hypot(m.x - here[0], -m.y - here[1]) < 0.3   # it kept holding where it was
    log = rig.launch.node_log("/uav1/uav_offboard")
    assert "setpoint refused (nan)" in log and "setpoint refused (nofly)" in log

    # a valid setpoint stream is followed
    out = rig.send(cmd="pose", xyz=[2.5, 2.0, 2.0], n=80, hz=20)
    assert math.dist(out["truth"], (2.5, 2.0, 2.0)) < 0.3, out

    out = rig.send(cmd="supply", low=1.0, hover=1.0)
    assert out["ok"], out
    t_supply = out["t"]

    out = rig.send(cmd="land", site=list(SITE), timeout_s=180.0)
    assert out["ok"], out
    p = out["truth"]
    assert math.hypot(p[0] - SITE[0], p[1] - SITE[1]) < 0.2 and p[2] < 0.1, out
    # the reply came once the FC reported landed and disarmed (fc_state, 5 Hz, follows within a period)
    rig.wait_state(lambda s: not s["state"]["armed"] and s["state"]["landed"] == "on_ground", 1.0, "disarmed")
    log = rig.send(cmd="state", since=t_supply - 8.0)["truth_log"]
    assert min(s[3] for s in log) < 1.1                          # the supply signal went down to ~1 m

    # position feedback: every mocap sample forwarded as ODOMETRY (map-FRD), >= 50 Hz on the FC's
    # clock, stamped through TIMESYNC onto the FC's clock: its age on arrival is the mocap latency
    odo = tap.messages("to_fc", "ODOMETRY")
    assert len(odo) > 500 and all(m.frame_id == 20 and m.child_frame_id == 12 for m in odo)
    span = (odo[-1].time_usec - odo[-301].time_usec) * 1e-6
    assert 300 / span >= 50.0, span
    with tap.lock:
        recs = list(tap.records)
    fc_t, ages = None, []
    for _, d, m in recs:
        if d == "from_fc" and m.get_type() in ("ATTITUDE", "ATTITUDE_QUATERNION"):
            fc_t = m.time_boot_ms * 1e-3
        elif d == "to_fc" and m.get_type() == "ODOMETRY" and fc_t is not None:
            ages.append(fc_t - m.time_usec * 1e-6)
    ages = sorted(ages[100:])
    med, p95 = statistics.median(ages), ages[int(0.95 * len(ages))]
    print(f"\nmocap age on arrival (FC clock): median {med * 1e3:.1f} ms, p95 {p95 * 1e3:.1f} ms, "
          f"{len(odo)} ODOMETRY")
    assert -0.03 < med < 0.04 and p95 < 0.08


def test_the_link_lost_5_percent_of_its_udp_packets(rig):
    dropped = udp_dropped(rig)
    print(f"\n5 % UDP loss: {dropped} packets dropped by nftables")
    assert dropped > 100
