"""Closed-loop step responses of the PX4-like cascade (no sockets). The figures are measured in
sim time; the bounds are those documented in docs/flight_controller.md."""
import pytest

from sim.uav.control import ControlParams, Setpoint
from sim.uav.step_response import step_response
from sim.uav.vehicle import VehicleConfig


def test_horizontal_position_step():
    r = step_response("x", 1.0, duration_s=8.0)
    assert 0.8 < r["rise_time_s"] < 2.0
    assert r["overshoot_pct"] < 10.0
    assert r["settling_time_5pct_s"] < 4.5
    assert abs(r["final_error"]) < 0.02


def test_height_step_up_and_down():
    up = step_response("z", 1.0, duration_s=8.0)
    assert 1.0 < up["rise_time_s"] < 2.5 and up["overshoot_pct"] < 5.0
    assert abs(up["final_error"]) < 0.02
    down = step_response("z", -1.0, duration_s=8.0)
    assert down["overshoot_pct"] < 5.0 and abs(down["final_error"]) < 0.02


def test_velocity_step():
    r = step_response("vx", 1.0, duration_s=5.0)
    assert 0.4 < r["rise_time_s"] < 1.5
    assert r["overshoot_pct"] < 5.0
    assert abs(r["final_error"]) < 0.02


def test_long_step_respects_speed_and_tilt_limits():
    r = step_response("x", 10.0, duration_s=12.0)
    p = ControlParams()
    assert r["max_horizontal_speed_ms"] <= p.mpc_xy_vel_max + 0.05
    assert r["max_horizontal_speed_ms"] > 0.9 * p.mpc_xy_vel_max      # and it uses it
    # the horizontal acceleration limit caps the tilt at atan(3/9.81) ≈ 17° (< MPC_TILTMAX_AIR)
    assert r["max_tilt_deg"] < 20.0
    assert r["overshoot_pct"] < 5.0


def test_vertical_speed_limits():
    up = step_response("z", 8.0, duration_s=10.0)
    down = step_response("z", -1.9, duration_s=6.0)
    p = ControlParams()
    assert p.mpc_z_vel_max_up - 0.1 < up["max_climb_rate_ms"] <= p.mpc_z_vel_max_up + 0.1  # PI overshoot
    assert down["max_descent_rate_ms"] <= p.mpc_z_vel_max_dn + 0.05


@pytest.mark.parametrize("tilt_deg", [10.0])
def test_tilt_limit_binds(tilt_deg):
    cfg = VehicleConfig()
    cfg.control.mpc_tiltmax_air_deg = tilt_deg
    cfg.control.mpc_acc_hor_max = 10.0
    r = step_response("x", 10.0, duration_s=4.0, cfg=cfg)
    assert tilt_deg - 2.0 < r["max_tilt_deg"] <= tilt_deg + 1.5


def test_frd_external_frame_flies_the_same():
    # with EV yaw fusion (the default) the local frame is the external one: FRD data, FRD setpoints
    a = step_response("x", 1.0, duration_s=6.0)
    b = step_response("x", 1.0, duration_s=6.0, vision_frame="frd")
    assert abs(a["rise_time_s"] - b["rise_time_s"]) < 0.05
    assert abs(b["final_error"]) < 0.02


def test_the_loops_run_at_px4s_rates():
    """Attitude and rate control at 200 Hz, the estimator's prediction and the position control
    at 100 Hz, the land detector at 50 Hz, on the vehicle's clock whatever the step length; a rate
    that does not divide the control rate is refused."""
    from sim.uav.step_response import VisionFeed, hovering_vehicle
    from sim.uav.vehicle import SimulatedVehicle
    v = hovering_vehicle()
    counts = {"rate": 0, "position": 0, "predict": 0, "land": 0}

    def counting(name, fn):
        def wrapper(*a, **kw):
            counts[name] += 1
            return fn(*a, **kw)
        return wrapper
    v.att_ctrl.rate_setpoint = counting("rate", v.att_ctrl.rate_setpoint)
    v.pos_ctrl.update = counting("position", v.pos_ctrl.update)
    for axis in v.estimator.axes[:1]:
        axis.predict = counting("predict", axis.predict)
    v._land_detector = counting("land", v._land_detector)
    feed = VisionFeed(v)
    sp = Setpoint(position=(0.5, 0.0, -2.0))
    for dt in [0.005] * 100 + [0.0035] * 100 + [0.0115] * 50:   # 0.5 + 0.35 + 0.575 s
        feed.step(dt, sp)
    seconds = 0.5 + 0.35 + 0.575
    assert counts["rate"] == pytest.approx(200 * seconds, abs=1)
    assert counts["position"] == pytest.approx(100 * seconds, abs=1)
    assert counts["predict"] == pytest.approx(100 * seconds, abs=1)
    assert counts["land"] == pytest.approx(50 * seconds, abs=1)
    with pytest.raises(ValueError, match="position_rate_hz 80 must divide control_rate_hz 200"):
        SimulatedVehicle(VehicleConfig(position_rate_hz=80.0))
