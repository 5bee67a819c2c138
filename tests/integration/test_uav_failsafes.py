"""uav_offboard's failsafes against the simulated UAV (real-time simulator, MAVLink/UDP, the
realistic mocap chain; tests/support/uav_offboard_rig.py): mocap thinned to 20 Hz → degraded
within 1 s (then it lands: degraded_action land); mocap stopped → landing within 2 s; the
offboard node killed (by pid) → the flight controller's own offboard-loss failsafe lands it. All
of it with the MAVLink link losing 5 % of its UDP packets both ways (everything in a network
namespace the test creates, nftables; lossless where none can be made, and the loss test says
why it skips). The mocap reaches the node through the test client's relay
(tests/support/uav_offboard_client.py), which can thin or stop it. Times are sim time (the
client's ROS clock), or the FC's own clock on the MAVLink tap."""
import os
import signal
import time

import pytest
from pymavlink.dialects.v20 import common as mavlink

from tests.support.uav_offboard_rig import lossy_rig, udp_dropped

PX4_AUTO_LAND = (4 << 16) | (6 << 24)


def first_after(history, t0, pred):
    """Sim time of the first fc_state change after t0 that satisfies pred(health, mode, landed, armed)."""
    for t, health, mode, landed, armed in history:
        if t >= t0 and pred(health, mode, landed, armed):
            return t
    return None


def take_off(rig, altitude=1.5):
    rig.send(cmd="relay", mode="pass")
    rig.wait_state(lambda s: s["state"]["health"] == "ok" and s["state"]["landed"] == "on_ground"
                   and not s["state"]["armed"], 60.0, "landed, disarmed, mocap ok")
    out = rig.send(cmd="takeoff", altitude=altitude)
    assert out["ok"], out
    return out


def wait_landed(rig, timeout_s=60.0):
    return rig.wait_state(lambda s: not s["state"]["armed"] and s["state"]["landed"] == "on_ground"
                          and s["truth"][2] < 0.1, timeout_s, "landed and disarmed")


@pytest.fixture(scope="module")
def rig(tmp_path_factory):
    with lossy_rig(tmp_path_factory.mktemp("uav_failsafes"), relay=True) as r:
        yield r


def test_mocap_at_20_hz_is_degraded_within_a_second_and_lands(rig):
    take_off(rig)
    t0 = rig.send(cmd="relay", mode="rate", hz=20.0)["t"]
    s = rig.wait_state(lambda s: s["state"]["health"] == "degraded", 20.0, "degraded")
    t_deg = first_after(s["history"], t0, lambda h, *_: h == "degraded")
    print(f"\nmocap 20 Hz: degraded after {t_deg - t0:.2f} s (sim), rate {s['state']['rate']:.0f} Hz")
    assert t_deg - t0 <= 1.0 and s["state"]["rate"] < 50.0
    s = wait_landed(rig)
    assert first_after(s["history"], t0, lambda h, mode, *_: mode == "AUTO.LAND") is not None


def test_mocap_stopped_starts_landing_within_two_seconds(rig):
    take_off(rig)
    t0 = rig.send(cmd="relay", mode="stop")["t"]
    s = rig.wait_state(lambda s: s["state"]["health"] == "lost", 30.0, "mocap lost")
    t_land = first_after(s["history"], t0, lambda h, mode, landed, armed: mode == "AUTO.LAND"
                         or landed == "landing")
    t_lost = first_after(s["history"], t0, lambda h, *_: h == "lost")
    print(f"\nmocap stopped: landing after {t_land - t0:.2f} s, lost after {t_lost - t0:.2f} s (sim)")
    assert t_land - t0 <= 2.0 and 1.9 <= t_lost - t0 <= 2.5
    log = rig.launch.node_log("/uav1/uav_offboard")
    assert "mocap ok -> degraded" in log and "failsafe_land: started" in log
    to_fc = rig.tap.messages("to_fc", "COMMAND_LONG")
    assert any(m.command == 21 for m in to_fc)                      # NAV_LAND sent by the node
    rig.send(cmd="relay", mode="pass")
    wait_landed(rig)


def test_killing_the_offboard_node_lands_by_the_fc_failsafe(rig):
    take_off(rig)
    pid = rig.node_pid()
    t_kill = time.monotonic()
    os.kill(pid, signal.SIGKILL)
    tap = rig.tap

    def fc_mode_land():
        return any(m.custom_mode == PX4_AUTO_LAND for m in tap.messages("from_fc", "HEARTBEAT", since=t_kill))
    deadline = time.monotonic() + 30.0
    while not fc_mode_land():
        assert time.monotonic() < deadline, "the FC did not switch to Land"
        time.sleep(0.05)
    # nobody told it to: no NAV_LAND went to the FC after the kill (a respawned node does not land it)
    assert not [m for m in tap.messages("to_fc", "COMMAND_LONG", since=t_kill) if m.command == 21]
    # a failsafe, on the wire: every HEARTBEAT since says MAV_STATE_CRITICAL (PX4 sends its
    # STATUSTEXT once, and this link loses 5 % of the FC's packets: its reason is checked where
    # nothing is lost, in the FC's console, the simulator's log)
    landing = [m for m in tap.messages("from_fc", "HEARTBEAT", since=t_kill)
               if m.custom_mode == PX4_AUTO_LAND]
    assert landing and all(m.system_status == mavlink.MAV_STATE_CRITICAL for m in landing)
    said = [line for line in rig.launch.node_log("/sim/simulator").splitlines()
            if "uav1 FC CRITICAL: Failsafe:" in line]
    texts = [m.text for m in tap.messages("from_fc", "STATUSTEXT", since=t_kill)]
    print(f"\nFC after the kill, on the wire: {texts}; in its console: {said}")
    assert any("offboard control signal lost" in t or "no local position" in t for t in said)
    deadline = time.monotonic() + 60.0
    while True:
        hb = tap.messages("from_fc", "HEARTBEAT", since=t_kill)
        ess = tap.messages("from_fc", "EXTENDED_SYS_STATE", since=t_kill)
        if hb and ess and not hb[-1].base_mode & 128 and ess[-1].landed_state == 1:
            break
        assert time.monotonic() < deadline, "not landed and disarmed"
        time.sleep(0.1)
    rig.launch.wait_output(r"/uav1/uav_offboard ready", 60)       # respawned; the next test flies with it
    rig.wait_state(lambda s: s["state"]["connected"] and s["truth"][2] < 0.1, 30.0,
                   "respawned node connected")


def test_every_flight_here_had_a_link_losing_5_percent_of_its_udp_packets(rig):
    dropped = udp_dropped(rig)
    print(f"\n5 % UDP loss: {dropped} packets dropped by nftables in this module's flights")
    assert dropped > 300
