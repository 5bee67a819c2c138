"""The motor controller (two PIDs with feed-forward, dead-zone compensation, mixing that keeps the
turn) and the mode mux, on the kinematic model of the simulated Rover (tests/support/rover_kinematics.py)."""
import math

import pytest

from py_nodes.navigation.modes import AUTONOMOUS, MANUAL, SCHEMA, RcSample, build_mux, manual_tracks
from py_nodes.navigation.motor import DriveModel, Pid, PidGains, mix
from sar_common.params import ParamSchema
from tests.support.rover_kinematics import RoverKinematics


def mux(**overrides):
    return build_mux(ParamSchema.from_yaml(SCHEMA).resolve(overrides))


def run_velocity(v_ref, w_ref, plant, seconds=4.0):
    m = mux()
    t, dt = 0.0, 0.02
    while t < seconds:
        m.on_cmd_vel(t, v_ref, w_ref)
        m.on_odometry(t, plant.v, plant.w)
        out = m.step(t, t)
        plant.step(out.left, out.right, dt)
        t += dt
    return plant, out


def test_feed_forward_inverts_the_measured_drive():
    model, plant = DriveModel(), RoverKinematics()
    for v in (0.05, 0.15, 0.3):
        c = model.common(v)
        assert plant.steady(c, c)[0] == pytest.approx(v, abs=1e-3)
    for w in (0.1, 0.5, 1.2):
        d = model.differential(w, 0.0)
        assert plant.steady(-d, d)[1] == pytest.approx(w, abs=1e-3)
    for v, w in ((0.15, 0.05), (0.25, 0.2), (0.3, 0.15)):  # driving: the offset fades with speed
        c, d = model.common(v), model.differential(w, v)
        assert plant.steady(c - d, c + d) == pytest.approx((v, w), abs=1e-3)
    assert model.common(0.0) == 0.0 and model.differential(0.0, 0.0) == 0.0  # no offset for zero
    assert model.differential(0.05, 0.3) < 0.1 < 0.37 < model.differential(0.05, 0.0)


@pytest.mark.parametrize("scale,shift", [(1.0, 0.0), (0.8, 0.04), (1.2, -0.04)])
def test_pids_reach_speed_and_yaw_rate_on_a_plant_the_model_gets_wrong(scale, shift):
    plant, _ = run_velocity(0.2, 0.0, RoverKinematics(scale=scale, offset_shift=shift))
    assert plant.v == pytest.approx(0.2, abs=0.01) and abs(plant.w) < 0.01
    plant, _ = run_velocity(0.0, 0.6, RoverKinematics(scale=scale, offset_shift=shift))
    assert plant.w == pytest.approx(0.6, abs=0.03) and abs(plant.v) < 1e-3
    plant, _ = run_velocity(0.1, -0.3, RoverKinematics(scale=scale, offset_shift=shift))  # an arc
    assert plant.v == pytest.approx(0.1, abs=0.01) and plant.w == pytest.approx(-0.3, abs=0.03)


def test_turning_in_place_needs_the_dead_zone_compensation():
    m = mux()
    m.on_cmd_vel(0.0, 0.0, 0.2)
    m.on_odometry(0.0, 0.0, 0.0)
    out = m.step(0.0, 0.0)
    assert out.right > 0.37 and out.left < -0.37  # above the skid friction's threshold at once


def test_mixing_keeps_the_turn_when_saturated():
    left, right, sat_c, sat_d = mix(0.9, 0.4)
    assert (right - left) / 2 == pytest.approx(0.4) and max(abs(left), abs(right)) <= 1.0
    assert sat_c == 1 and sat_d == 0
    left, right, _, sat_d = mix(0.5, -1.5)
    assert left == pytest.approx(1.0) and right == pytest.approx(-1.0) and sat_d == -1


def test_pid_anti_windup_freezes_the_integrator_in_the_saturated_direction():
    pid = Pid(PidGains(kp=0.0, ki=1.0, kd=0.0, i_limit=10.0))
    for _ in range(100):
        pid.update(1.0, 0.0, 0.1, saturated_sign=1)
    assert pid.integral == 0.0
    for _ in range(100):
        pid.update(-1.0, 0.0, 0.1, saturated_sign=1)  # unwinding is allowed
    assert pid.integral == pytest.approx(-10.0)  # and clamped at i_limit


def test_standing_still_resets_the_integrators():
    m = mux()
    for k in range(50):
        m.on_cmd_vel(k * 0.02, 0.2, 0.0)
        m.on_odometry(k * 0.02, 0.0, 0.0)  # a blocked Rover: the integrator grows
        m.step(k * 0.02, k * 0.02)
    assert m.motor.speed_pid.integral > 0.1
    m.on_cmd_vel(1.0, 0.0, 0.0)
    out = m.step(1.0, 1.0)
    assert (out.left, out.right) == (0.0, 0.0) and m.motor.speed_pid.integral == 0.0


def test_manual_tracks_from_sticks():
    assert manual_tracks(0.5, 0.0, 0.05, 1.0) == (0.5, 0.5)
    left, right = manual_tracks(0.0, 0.6, 0.05, 1.0)
    assert left == pytest.approx(-0.6) and right == pytest.approx(0.6)  # positive steering turns left
    left, right = manual_tracks(1.0, 1.0, 0.05, 1.0)
    assert (left, right) == (0.0, 1.0)  # scaled so that no track exceeds 1
    assert manual_tracks(0.03, -0.04, 0.05, 1.0) == (0.0, 0.0)  # centred sticks stop


def rc(t, mode, throttle=0.5, failsafe=False):
    return RcSample(t, throttle, 0.0, mode, failsafe)


def test_mux_without_receiver_is_autonomous_and_ignores_rc():
    m = mux(rc_receiver=False)
    m.on_rc(rc(0.0, MANUAL))
    m.on_cmd_vel(0.0, 0.0, 0.5)
    m.on_odometry(0.0, 0.0, 0.0)
    out = m.step(0.0, 0.0)
    assert out.mode == AUTONOMOUS and out.right > 0.37


def test_mux_mode_switch_rc_loss_failsafe_and_cmd_timeout():
    m = mux(rc_receiver=True)
    assert m.step(0.0, 0.0).reason == "no RC input yet"
    m.on_rc(rc(0.0, MANUAL, throttle=0.5))
    out = m.step(0.0, 0.0)
    assert (out.mode, out.left, out.right) == (MANUAL, 0.5, 0.5)
    m.on_cmd_vel(0.1, 0.0, 0.5)
    m.on_odometry(0.1, 0.0, 0.0)
    m.on_rc(rc(0.1, AUTONOMOUS))
    out = m.step(0.1, 0.1)
    assert out.mode == AUTONOMOUS and out.right > 0.37 and out.left < -0.37
    out = m.step(0.1, 0.7)  # 0.6 s of wall time without RC: lost
    assert (out.left, out.right) == (0.0, 0.0) and out.reason.startswith("RC lost")
    m.on_rc(rc(0.7, AUTONOMOUS, failsafe=True))
    out = m.step(0.7, 0.7)
    assert (out.left, out.right) == (0.0, 0.0) and out.reason == "RC failsafe"
    m.on_rc(rc(0.8, AUTONOMOUS))
    m.on_odometry(0.8, 0.0, 0.0)
    out = m.step(0.8, 0.8)  # the last cmd_vel is 0.7 s old
    assert (out.left, out.right) == (0.0, 0.0) and out.reason == "cmd_vel timeout"
    assert m.mode_changes == 1


def test_mode_switch_resets_the_motor_controller():
    m = mux(rc_receiver=True)
    m.on_rc(rc(0.0, AUTONOMOUS))
    for k in range(20):
        m.on_rc(rc(k * 0.02, AUTONOMOUS))
        m.on_cmd_vel(k * 0.02, 0.2, 0.0)
        m.on_odometry(k * 0.02, 0.0, 0.0)
        m.step(k * 0.02, k * 0.02)
    assert m.motor.speed_pid.integral != 0.0
    m.on_rc(rc(0.5, MANUAL))
    assert m.motor.speed_pid.integral == 0.0 and not math.isnan(m.step(0.5, 0.5).left)
