"""The Rover's drive model: dead-zone, turning friction, speed, slip (wall, skid-steer), collisions."""
import math

import pytest

from sim.engine import Simulator, config
from sim.rover import (
    GRAVITY,
    DriveParams,
    RoverParams,
    TrackDrive,
    apply_deadzone,
    effective_gauge,
    slip_functions,
    tracks_from_twist,
)
from sim.world import parse_world


def empty_sim(x=5.0, y=4.0, yaw=0.0, obstacles=()):
    world = parse_world({"arena": {"size": [10.0, 8.0]}, "obstacles": list(obstacles),
                         "agents": {"rover1": {"start": [x, y, yaw]}}})
    return Simulator(config(motor_timeout_s=0.0), world=world)


def yaw_of(sim):
    return sim.bullet.getEulerFromQuaternion(sim.body_pose("rover1")[1])[2]


def test_deadzone_maps_commands():
    assert apply_deadzone(0.05, 0.08) == 0.0
    assert apply_deadzone(-0.08, 0.08) == 0.0
    assert apply_deadzone(1.0, 0.08) == 1.0 and apply_deadzone(-2.0, 0.08) == -1.0
    assert apply_deadzone(0.54, 0.08) == pytest.approx(0.5)


def default_drive():
    return TrackDrive(RoverParams(), DriveParams.from_config(config()))


def test_slip_functions_limits():
    phi0, _, _, psi0 = slip_functions(0.0)
    assert phi0 == pytest.approx(0.0, abs=1e-4) and psi0 == pytest.approx(0.5, abs=1e-4)
    phi, _, _, psi = slip_functions(1e3)  # a spinning track: full pull, no grip sideways
    assert phi == pytest.approx(1.0, abs=1e-6) and psi == pytest.approx(0.0, abs=1e-3)
    assert slip_functions(-0.4)[0] == pytest.approx(-slip_functions(0.4)[0])
    for z in (0.4, 50.0, 150.0):  # the slope, also where its series takes over (|z| >= 100)
        h = 1e-6 * z
        numeric = (slip_functions(z + h)[0] - slip_functions(z - h)[0]) / (2 * h)
        assert slip_functions(z)[1] == pytest.approx(numeric, rel=1e-3)
    assert slip_functions(0.4)[2] == pytest.approx(slip_functions(0.4)[0] / 0.4)
    # phi rises monotonically and saturates; psi falls
    zs = [0.01 * i for i in range(1, 500)]
    phis, psis = [slip_functions(z)[0] for z in zs], [slip_functions(z)[3] for z in zs]
    assert all(b > a for a, b in zip(phis[:-1], phis[1:], strict=True))
    assert all(b < a for a, b in zip(psis[:-1], psis[1:], strict=True))


def test_drive_forces_at_rest():
    drive = default_drive()
    f, lat, torque = drive.step(0.5, 0.5, 0.0, 0.0, 0.0, 0.005)
    assert f > 0 and lat == 0 and torque == pytest.approx(0.0, abs=1e-9)
    # a small in-place turn command is held by the skid friction: no net torque
    drive = default_drive()
    for _ in range(200):
        torque = drive.step(-0.3, 0.3, 0.0, 0.0, 0.0, 0.005)[2]
    assert torque == pytest.approx(0.0, abs=1e-9)
    drive = default_drive()
    for _ in range(50):
        torque = drive.step(-0.9, 0.9, 0.0, 0.0, 0.0, 0.005)[2]
    assert torque > 0


def test_straight_drive_reaches_commanded_speed():
    cfg = config()
    with empty_sim(x=2.0) as sim:
        sim.set_motor_cmd("rover1", 0.54, 0.54)  # 0.5 after the dead-zone
        sim.run_for(3.0)
        (x0, y0, _), _ = sim.body_pose("rover1")
        sim.run_for(2.0)
        (x1, y1, _), _ = sim.body_pose("rover1")
        # the motor's speed under the rolling resistance: v0 * (e - c_rr N / F_stall)
        load = cfg["rover_rolling_resistance"] * RoverParams().mass_kg * GRAVITY / 2
        expected = cfg["rover_no_load_speed_mps"] * (0.5 - load / cfg["rover_stall_force_n"])
        assert (x1 - x0) / 2.0 == pytest.approx(expected, rel=0.01)
        assert abs(y1 - y0) < 0.01 and abs(yaw_of(sim)) < 0.01
    with empty_sim(x=1.0) as sim:  # full command: about the no-load speed, as the tracks' top speed
        sim.set_motor_cmd("rover1", 1.0, 1.0)
        sim.run_for(3.0)
        x0 = sim.body_pose("rover1")[0][0]
        sim.run_for(2.0)
        assert (sim.body_pose("rover1")[0][0] - x0) / 2.0 == pytest.approx(0.40, rel=0.03)


def test_pushing_a_wall_spins_the_tracks():
    """Full command into a wall for 5 s: the hull stops, the tracks spin on, the encoders count."""
    with empty_sim(x=9.5) as sim:  # front 0.3 m from the wall at x = 10
        sim.set_motor_cmd("rover1", 1.0, 1.0)
        sim.run_for(5.0)
        true = sim.body_pose("rover1")[0][0] - 9.5
        rover = sim.rovers["rover1"]
        odom = math.hypot(rover.odom.x, rover.odom.y)
        speeds = list(rover.body.drive.speeds)
    assert true == pytest.approx(0.3, abs=0.01)
    assert odom >= 3 * true
    # spinning, each track pulls mu N: its speed is where the motor's force equals that
    cfg = config()
    traction = cfg["rover_mu"] * RoverParams().mass_kg * GRAVITY / 2
    spin = cfg["rover_no_load_speed_mps"] * (1.0 - traction / cfg["rover_stall_force_n"])
    assert speeds == pytest.approx([spin, spin], rel=0.02)


def test_turn_in_place_odometry_overestimates_by_the_effective_gauge():
    """A 360 deg turn in place: odometry (nominal gauge) / true rotation = B_eff / gauge."""
    cfg = config()
    body = RoverParams()
    gauge = body.track_gauge_m
    ratio = effective_gauge(body.length_m, gauge, cfg["rover_rolling_resistance"] / cfg["rover_mu"]) / gauge
    assert 1.5 < ratio < 2.0  # the range experimental skid-steer kinematics find (docs/sim.md)
    with empty_sim() as sim:
        rover = sim.rovers["rover1"]
        sim.set_motor_cmd("rover1", -1.0, 1.0)
        true_turn, prev = 0.0, yaw_of(sim)
        while true_turn < 2 * math.pi:
            sim.step()
            yaw = yaw_of(sim)
            true_turn += math.remainder(yaw - prev, 2 * math.pi)
            prev = yaw
        odom_turn = rover.odom.turned_rad
        (x, y, _), _ = sim.body_pose("rover1")
    assert math.hypot(x - 5.0, y - 4.0) < 0.02  # in place
    # the default config's seeded errors: the encoders' mean scale and the assumed gauge's error
    # (std 1 % and 2 %); what is left is the spin-up (the first 0.1 s turn at other slip)
    odo = rover.odom
    calibration = (odo.scale_l + odo.scale_r) / 2 * gauge / odo.assumed_gauge
    assert odom_turn / true_turn == pytest.approx(ratio * calibration, rel=0.01)
    assert odom_turn / true_turn == pytest.approx(ratio, rel=0.05)


def test_turning_in_place_has_a_deadzone():
    with empty_sim() as sim:
        sim.set_motor_cmd("rover1", -0.3, 0.3)
        sim.run_for(2.0)
        assert abs(yaw_of(sim)) < 0.01  # friction holds it
        sim.set_motor_cmd("rover1", -0.9, 0.9)
        sim.run_for(1.0)
        turned = yaw_of(sim)
        assert turned > 0.3
        (x, y, _), _ = sim.body_pose("rover1")
        assert math.hypot(x - 5.0, y - 4.0) < 0.02  # in place


def yaw_rate_driving(common, differential, **cfg):
    """Yaw rate [rad/s] and speed [m/s] over the 4th second of driving at (common - d, common + d)."""
    world = parse_world({"arena": {"size": [30.0, 30.0]}, "agents": {"rover1": {"start": [15.0, 15.0, 0.0]}}})
    with Simulator(config(motor_timeout_s=0.0, **cfg), world=world) as sim:
        sim.set_motor_cmd("rover1", common - differential, common + differential)
        sim.run_for(3.0)
        (x0, y0, _), _ = sim.body_pose("rover1")
        turned, prev = 0.0, yaw_of(sim)
        for _ in range(round(1.0 / sim.dt_s)):
            sim.step()
            yaw = yaw_of(sim)
            turned += math.remainder(yaw - prev, 2 * math.pi)
            prev = yaw
        (x1, y1, _), _ = sim.body_pose("rover1")
    return turned, math.hypot(x1 - x0, y1 - y0)


def test_a_small_differential_steers_at_speed_as_the_turning_radius_law_says():
    """Standing, d = 0.1 does not turn the hull (the dead-zone above); driving, the resistance falls
    with the turning radius (rover_turn_radius_coeff) and d = 0.1 steers on a wide arc. Where that
    law is linear (wide arcs) the yaw rate scales with its coefficient (1.67x for 2x measured at
    d = 0.1, where T = T_max w / (w + k v / gauge) is already past linear); with 0 (Coulomb at every
    radius) the hull holds its heading up to d ~0.3 at any speed."""
    w, v = yaw_rate_driving(0.7, 0.1)
    assert v == pytest.approx(0.26, abs=0.01)
    assert 0.03 < w < 0.08  # turning radius 3-9 m
    w_stiffer, _ = yaw_rate_driving(0.7, 0.1, rover_turn_radius_coeff=0.3)
    assert 1.5 < w_stiffer / w < 2.0
    w_coulomb, _ = yaw_rate_driving(0.7, 0.2, rover_turn_radius_coeff=0.0)
    assert abs(w_coulomb) < 0.005
    w_pair = [yaw_rate_driving(c, 0.1)[0] for c in (0.45, 0.9)]
    assert w_pair[0] < w < w_pair[1]  # at the same differential, faster is a tighter turn


def test_motor_timeout_stops_the_tracks():
    world = parse_world({"arena": {"size": [10.0, 8.0]}, "agents": {"rover1": {"start": [2.0, 4.0, 0.0]}}})
    with Simulator(config(motor_timeout_s=0.5), world=world) as sim:
        sim.set_motor_cmd("rover1", 1.0, 1.0)
        sim.run_for(2.0)
        x_stop = sim.body_pose("rover1")[0][0]
        sim.run_for(1.0)
        assert sim.body_pose("rover1")[0][0] - x_stop < 0.01
        assert x_stop - 2.0 < 0.4 * 0.7  # stopped after ~0.5 s of driving


def test_rover_collides_with_walls_and_boxes():
    with empty_sim(x=8.0) as sim:
        sim.set_motor_cmd("rover1", 1.0, 1.0)
        sim.run_for(10.0)
        (x, _, z), _ = sim.body_pose("rover1")
        assert 9.7 < x < 10.0 - 0.2 + 0.005  # against the wall at x = 10 (half length 0.2)
        assert abs(z - 0.06) < 0.01
    box = {"type": "box", "center": [7.0, 4.0], "size": [0.5, 1.0, 0.5]}
    with empty_sim(x=5.0, obstacles=[box]) as sim:
        sim.set_motor_cmd("rover1", 1.0, 1.0)
        sim.run_for(10.0)
        (x, y, _), _ = sim.body_pose("rover1")
        assert 6.5 < x < 6.75 - 0.2 + 0.005 and abs(y - 4.0) < 0.05


def test_feed_forward_tracks_from_a_twist():
    left, right = tracks_from_twist(0.2, 0.0, 0.25, 0.4)
    assert left == right == pytest.approx(0.5)
    left, right = tracks_from_twist(0.0, 1.0, 0.25, 0.4)
    assert right == -left == pytest.approx(0.125 / 0.4)
    assert tracks_from_twist(1.0, 0.0, 0.25, 0.4) == (1.0, 1.0)


def test_simulator_has_no_twist_input_for_the_rover():
    from sim.engine import Simulator as Sim
    assert not hasattr(Sim, "set_cmd_vel")
