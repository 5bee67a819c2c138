"""The Rover's state estimator (py_nodes/estimation) on synthetic data from a seeded skid-steer
trajectory: wheel twist with scale errors, a biased gyro, motion capture with noise and latency."""
import math
from itertools import pairwise

import numpy as np
import pytest

from py_nodes.estimation.ekf import BG, YAW, N, PlanarEkf, V, W, X, Y, h_gyro, h_speed
from py_nodes.estimation.fusion import (
    BufferedFilter,
    Estimator,
    EstimatorConfig,
    Measurement,
    StampOrder,
    apply_pose,
    compose_map_odom,
    default_params,
)
from sar_common.frames import wrap_pi

GYRO_BIAS = 0.003       # [rad/s]
ODOM_V_SCALE = 1.02     # the odometry measures 2 % too fast
ODOM_W_SCALE = 1.6      # and turns 60 % too much (skid steering)
MOCAP_STD = (0.0005, 0.002)
MOCAP_LATENCY = 0.012   # capture → arrival: more than one IMU period


def config(source: str, **overrides) -> EstimatorConfig:
    """The node's defaults (its schema), with `overrides`."""
    return EstimatorConfig.from_params(default_params(localization_source=source, **overrides))


NOISE = config("mocap").noise


def commands(t: float) -> tuple[float, float]:
    """True (v, w) of a drive pattern: straight, turn in place, arcs."""
    phase = t % 12.0
    if phase < 4.0:
        return 0.35, 0.0
    if phase < 6.0:
        return 0.0, 1.2
    if phase < 9.0:
        return 0.25, 0.4
    return 0.3, -0.3


class Run:
    """A synthetic run: the true trajectory at 1 kHz and the sensor streams off it."""

    def __init__(self, duration_s: float, seed: int, start=(2.0, 1.0, 0.5)):
        rng = np.random.default_rng(seed)
        dt = 0.001
        self.truth = []  # (t, x, y, yaw)
        x, y, yaw = start
        self.events = []  # (arrival time, kind, args)
        for k in range(int(duration_s / dt) + 1):
            t = k * dt
            v, w = commands(t)
            self.truth.append((t, x, y, yaw))
            if k % 20 == 0:  # 50 Hz odometry twist
                var_v, var_w = (0.005 + 0.02 * abs(v)) ** 2, (0.02 + 0.4 * abs(w)) ** 2
                self.events.append((t, "twist", (t, v * ODOM_V_SCALE + rng.normal(0, 0.003),
                                                 w * ODOM_W_SCALE + rng.normal(0, 0.01), var_v, var_w)))
            if k % 10 == 0:  # 100 Hz gyro
                self.events.append((t, "gyro", (t, w + GYRO_BIAS + rng.normal(0, 0.002), 0.002 ** 2)))
            if k % 10 == 5:  # 100 Hz mocap, arriving 4 ms after capture
                p, r = MOCAP_STD
                cov = np.diag([p * p, p * p, r * r])
                meas = (t, x + rng.normal(0, p), y + rng.normal(0, p), wrap_pi(yaw + rng.normal(0, r)), cov)
                self.events.append((t + MOCAP_LATENCY, "mocap", meas))
            x += v * math.cos(yaw) * dt
            y += v * math.sin(yaw) * dt
            yaw = wrap_pi(yaw + w * dt)
        self.events.sort(key=lambda e: e[0])

    def truth_at(self, t: float):
        return self.truth[min(len(self.truth) - 1, round(t / 0.001))][1:]


def adders(est: Estimator) -> dict:
    """The estimator's input for each kind of event of a Run."""
    return {"twist": est.add_twist, "gyro": est.add_gyro, "mocap": est.add_mocap}


def feed(est: Estimator, run: Run, mocap=lambda t: True, on_output=None):
    for _, kind, args in run.events:
        if kind == "twist":
            est.add_twist(*args)
        elif kind == "gyro":
            est.add_gyro(*args)
        elif mocap(args[0]):
            est.add_mocap(*args)
        if kind != "mocap" and est.output_due() and on_output is not None:
            on_output(est.output())


def pose_error(est_pose, true_pose) -> tuple[float, float]:
    return math.dist(est_pose[:2], true_pose[:2]), abs(wrap_pi(est_pose[2] - true_pose[2]))


def test_with_mocap_the_map_pose_tracks_the_truth_and_is_consistent():
    run = Run(36.0, seed=3)
    est = Estimator(config("mocap"))
    errs, nees = [], []

    def check(out):
        true = run.truth_at(out.stamp)
        e, ey = pose_error(out.map_pose, true)
        if out.stamp > 1.0:
            errs.append(e)
            d = np.array([out.map_pose[0] - true[0], out.map_pose[1] - true[1],
                          wrap_pi(out.map_pose[2] - true[2])])
            nees.append(float(d @ np.linalg.solve(out.map_cov[:3, :3], d)))
    feed(est, run, on_output=check)
    assert len(errs) > 1500
    assert max(errs) < 0.01, f"position error {max(errs):.4f} m"
    # consistency: the mean normalised estimation error squared of 3 dof is ~3 (< 3 x 3 allowed
    # for the unmodelled systematic odometry errors); a filter that is far too optimistic fails
    assert float(np.mean(nees)) < 9.0, f"mean NEES {np.mean(nees):.1f}"
    # the gyro bias is observed through the mocap heading
    assert est.gyro_bias() == pytest.approx(GYRO_BIAS, abs=0.001)
    stats = est.stats()["map"]
    assert stats["pose_applied"] > 3000 and stats.get("pose_gated", 0) < 0.01 * stats["pose_applied"]
    assert stats["delayed"] > 0  # the mocap latency makes measurements arrive out of order


def test_map_odom_composes_the_two_filters_at_one_stamp():
    run = Run(10.0, seed=5)
    est = Estimator(config("mocap"))
    outs = []
    feed(est, run, on_output=outs.append)
    for out in outs[::25]:
        assert out.map_odom is not None
        again = apply_pose(out.map_odom, out.odom_pose)
        assert again[0] == pytest.approx(out.map_pose[0], abs=1e-9)
        assert again[1] == pytest.approx(out.map_pose[1], abs=1e-9)
        assert wrap_pi(again[2] - out.map_pose[2]) == pytest.approx(0.0, abs=1e-9)
    # the odom frame starts at the odom origin; the map frame at the mocap pose
    assert outs[0].odom_pose == pytest.approx((0.0, 0.0, 0.0), abs=1e-3)
    assert compose_map_odom((1.0, 2.0, 0.3), (1.0, 2.0, 0.3)) == pytest.approx((0.0, 0.0, 0.0))


def test_odom_pose_is_continuous_and_drifts_without_absolute_updates():
    run = Run(24.0, seed=7)
    est = Estimator(config("mocap"))
    outs = []
    feed(est, run, on_output=outs.append)
    steps = [math.dist(a.odom_pose[:2], b.odom_pose[:2]) for a, b in pairwise(outs)]
    dts = [b.stamp - a.stamp for a, b in pairwise(outs)]
    # no step longer than the top speed covers in that time plus a millimetre
    assert all(s <= 0.4 * dt + 0.001 for s, dt in zip(steps, dts, strict=True)), max(steps)
    # the odom frame is the dead-reckoned one: its path differs from the truth's (2 % scale)
    start = run.truth_at(0.0)
    drift = [apply_pose(start, o.odom_pose) for o in outs]
    truth = [run.truth_at(o.stamp) for o in outs]
    assert max(math.dist(d[:2], t[:2]) for d, t in zip(drift, truth, strict=True)) > 0.02
    # the gyro is trusted over the skid-steer yaw rate: the heading drifts little even so
    # (the odometry alone turns 60 % too far: 1.4 rad per turn of this pattern)
    assert max(abs(wrap_pi(d[2] - t[2])) for d, t in zip(drift, truth, strict=True)) < 0.25


def test_gate_rejects_an_outlier_and_leaves_the_state_unchanged():
    run = Run(4.0, seed=11)
    est = Estimator(config("mocap"))
    feed(est, run)
    t = est.map.t + 0.005
    expected = est.map.ekf.copy()
    expected.predict(t)
    x, y, yaw = run.truth_at(t)
    cov = np.diag([1e-6, 1e-6, 4e-6])
    assert est.add_mocap(t, x + 0.5, y, yaw, cov) == "gated"
    assert est.map.ekf.s == pytest.approx(expected.s, abs=1e-12)  # only the prediction moved it
    assert est.add_mocap(t + 0.01, *run.truth_at(t + 0.01), cov) == "applied"


def test_gate_resets_a_lost_filter_after_gate_reset_s():
    est = Estimator(config("mocap", gate_reset_s=1.0))
    cov = np.diag([1e-6, 1e-6, 4e-6])
    for k in range(100):
        est.add_gyro(k * 0.01, 0.0, 4e-6)
        est.add_mocap(k * 0.01, 0.0, 0.0, 0.0, cov)
    outcomes = []
    for k in range(100, 260):  # the body is suddenly reported 3 m away (kidnapped)
        est.add_gyro(k * 0.01, 0.0, 4e-6)
        outcomes.append(est.add_mocap(k * 0.01, 3.0, 0.0, 0.0, cov))
    assert outcomes[0] == "gated" and "reset" in outcomes
    assert outcomes.index("reset") == pytest.approx(101, abs=2)   # after 1 s of gated poses
    assert est.map.ekf.s[X] == pytest.approx(3.0, abs=0.01)


def test_dropout_is_bridged_with_growing_covariance_and_no_jump_on_return():
    run = Run(30.0, seed=13)
    est = Estimator(config("mocap"))
    gap = (12.0, 17.0)
    outs = []
    feed(est, run, mocap=lambda t: not gap[0] <= t < gap[1], on_output=outs.append)
    during = [o for o in outs if gap[0] < o.stamp < gap[1]]
    var = [o.map_cov[X, X] + o.map_cov[Y, Y] for o in during]
    assert all(b >= a * 0.999 for a, b in pairwise(var))  # grows while mocap is missing
    assert var[-1] > 20 * var[0]
    # the error at the end of the gap is within what the covariance says (3 sigma)
    last = during[-1]
    err, _ = pose_error(last.map_pose, run.truth_at(last.stamp))
    assert err < 3 * math.sqrt(var[-1]), (err, math.sqrt(var[-1]))
    assert err < 0.05
    # when mocap returns: the first accepted pose corrects by about the drift, not more
    after = [o for o in outs if o.stamp >= gap[1]]
    jumps = [math.dist(a.map_pose[:2], b.map_pose[:2]) - 0.4 * (b.stamp - a.stamp)
             for a, b in pairwise([during[-1]] + after[:50])]
    assert max(jumps) < 0.03, max(jumps)
    assert est.stats()["map"].get("pose_gated", 0) == 0  # the returning mocap passes the gate
    err_back, _ = pose_error(after[50].map_pose, run.truth_at(after[50].stamp))
    assert err_back < 0.005


def test_delayed_measurements_give_the_same_result_as_in_order():
    run = Run(6.0, seed=17)
    in_order = Estimator(config("mocap"))
    delayed = Estimator(config("mocap", history_s=0.5))
    by_stamp = sorted(run.events, key=lambda e: e[2][0])
    late = [(a + 0.08 if k == "mocap" else a, k, args) for a, k, args in run.events]  # 80 ms late
    late.sort(key=lambda e: e[0])
    for est, events in ((in_order, by_stamp), (delayed, late)):
        for _, kind, args in events:
            adders(est)[kind](*args)
    # bring both to the same time (the last mocap of the late run came after every other event)
    a, b = in_order.output(), delayed.output()
    assert a.stamp == pytest.approx(b.stamp)
    assert np.allclose(in_order.map.ekf.s, delayed.map.ekf.s, atol=1e-9)
    assert delayed.stats()["map"]["delayed"] > 500


def test_measurements_older_than_the_history_are_rejected():
    f = BufferedFilter(PlanarEkf(NOISE, 0.0), history_s=0.2)
    R = np.diag([1e-4, 1e-4])
    for k in range(100):
        assert f.add(Measurement(k * 0.01, "twist", (0.1, 0.0), R)) == "applied"
    assert f.add(Measurement(0.98 - 0.1, "pose", (0.0, 0.0, 0.0), np.eye(3) * 1e-4)) in ("applied", "gated")
    assert f.add(Measurement(0.5, "pose", (0.0, 0.0, 0.0), np.eye(3) * 1e-4)) == "too_old"
    assert f.counts["too_old"] == 1


def test_without_mocap_the_map_is_the_odom_origin_and_sources_own_map_odom():
    run = Run(5.0, seed=19)
    for source, expect in (("mocap", (0.0, 0.0, 0.0)), ("none", (0.0, 0.0, 0.0)), ("slam", None)):
        est = Estimator(config(source))
        outs = []
        feed(est, run, mocap=lambda t: False, on_output=outs.append)
        assert len(outs) > 200
        if expect is None:
            assert all(o.map_odom is None for o in outs)
        else:
            assert all(o.map_odom == pytest.approx(expect, abs=1e-9) for o in outs)
    with pytest.raises(ValueError, match="localization_source"):
        EstimatorConfig.from_params({**default_params(), "localization_source": "gps"})


def test_the_ekf_update_is_a_kalman_update_on_the_pose_rows():
    ekf = PlanarEkf(NOISE, 0.0, cov=np.diag([1.0, 1.0, 1.0, 1.0, 1.0, 1.0]))
    res = ekf.update_pose((1.0, -1.0, math.pi - 0.1), np.eye(3).tolist())
    assert res.accepted and res.mahalanobis2 == pytest.approx(0.5 * (1 + 1 + (math.pi - 0.1) ** 2))
    assert ekf.s[X] == pytest.approx(0.5) and ekf.s[Y] == pytest.approx(-0.5)
    assert ekf.P[X, X] == pytest.approx(0.5) and ekf.s[BG] == 0.0
    # an angle innovation is wrapped: from yaw pi - 0.05, a measurement of -pi + 0.05 is 0.1 away
    ekf2 = PlanarEkf(NOISE, 0.0, state=[0, 0, math.pi - 0.05, 0, 0, 0])
    ekf2.update_pose((0.0, 0.0, -math.pi + 0.05), np.eye(3).tolist())
    assert abs(wrap_pi(ekf2.s[YAW] - math.pi)) < 0.051


def test_a_clock_that_goes_back_starts_the_filters_over():
    run = Run(8.0, seed=23)
    est = Estimator(config("mocap"))
    feed(est, run)
    assert est.restarts == 0 and est.map.t > 7.9
    est.add_gyro(0.0, 0.0, 4e-6)  # the simulator restarted: stamps from 0 again
    assert est.restarts == 1 and est.odom.t == 0.0 and not est.map.pose_initialised
    assert est.output().odom_pose == (0.0, 0.0, 0.0)


def test_stamp_order_releases_in_stamp_order_what_every_live_stream_has_passed():
    order = StampOrder(window_s=0.1)
    order.push("imu", 0.00, "i0")
    assert order.pop_ready() == ["i0"]            # the only stream so far
    order.push("odom", 0.005, "o0")
    order.push("imu", 0.01, "i1")
    order.push("imu", 0.02, "i2")
    assert order.pop_ready() == ["o0"]            # odom's period is not known: waited for
    order.push("odom", 0.027, "o1")               # period 22 ms: the next not before 0.0435
    assert order.pop_ready() == ["i1", "i2", "o1"]   # imu's next not before 0.0275
    # a stream that stalls holds the others back by window_s at most
    for k in range(3, 13):
        order.push("imu", k * 0.01, f"i{k}")
    assert order.pop_ready() == ["i3", "i4"] and len(order) == 8
    order.push("imu", 0.13, "i13")                # odom's 0.027 is now more than 0.1 s old
    assert order.pop_ready() == [f"i{k}" for k in range(5, 14)]
    order.push("odom", 0.135, "o2")               # back, with the period it had
    assert order.pop_ready() == ["o2"]
    order.push("imu", 0.16, "i16")                # imu's two lost samples are no period
    assert order.pop_ready() == [] and len(order) == 1
    order.push("odom", 0.157, "o3")
    assert order.pop_ready() == ["o3", "i16"]
    # a clock that went back releases everything held
    order.push("odom", 9.99, "b")
    assert order.pop_ready() == ["b"]             # imu is not live
    order.push("imu", 10.03, "a")
    assert order.pop_ready() == [] and len(order) == 1   # odom's next is due at 10.012
    order.push("odom", 1.0, "new")
    assert order.pop_ready() == ["a", "new"] and len(order) == 0
    order.push("imu", 1.005, "held")
    assert order.pop_ready() == [] and order.release_all() == ["held"]


def test_threads_delivering_bursts_are_fused_without_replays():
    """Each stream delivered in bursts of 0.2 s, one stream after the other (a loaded process's
    three subscription threads): through StampOrder the filters see the stamp order and replay
    nothing, and end where the in-order run ends."""
    run = Run(6.0, seed=29)
    in_order, bursty = Estimator(config("mocap")), Estimator(config("mocap"))
    events = sorted(run.events, key=lambda e: e[2][0])
    for _, kind, args in events:
        adders(in_order)[kind](*args)
    order = StampOrder(window_s=0.5)
    adds = adders(bursty)
    streams = ("mocap", "gyro", "twist")

    def burst(e):   # (burst, stream, stamp); the first 0.2 s in stamp order
        b = int(e[2][0] / 0.2)
        return b, streams.index(e[1]) if b else 0, e[2][0]
    bursts = sorted(events, key=burst)
    for _, kind, args in bursts:
        order.push(kind, args[0], (adds[kind], args))
        for add, a in order.pop_ready():
            add(*a)
    for add, a in order.release_all():
        add(*a)
    assert np.allclose(in_order.map.ekf.s, bursty.map.ekf.s, atol=1e-9)
    assert np.allclose(in_order.odom.ekf.s, bursty.odom.ekf.s, atol=1e-9)
    direct = Estimator(config("mocap"))
    for _, kind, args in bursts:
        adders(direct)[kind](*args)
    replays = [sum(e.stats()[f].get("replayed", 0) for f in ("map", "odom")) for e in (bursty, direct)]
    print(f"replays through StampOrder {replays[0]}, fused on arrival {replays[1]}")
    assert replays[0] == 0 and replays[1] > 10_000


def matrix_update(ekf: PlanarEkf, z, H, R, angle_rows=()):
    """The textbook Kalman update in numpy, Joseph form: (state, covariance, squared Mahalanobis
    distance of the innovation) after z = H s + noise(R), angle rows' innovations wrapped."""
    s, P = np.array(ekf.s), ekf.P
    innov = np.asarray(z, dtype=float) - H @ s
    for i in angle_rows:
        innov[i] = wrap_pi(innov[i])
    S_inv = np.linalg.inv(H @ P @ H.T + R)
    K = P @ H.T @ S_inv
    s = s + K @ innov
    s[YAW] = wrap_pi(s[YAW])
    A = np.eye(N) - K @ H
    return s, A @ P @ A.T + K @ R @ K.T, float(innov @ S_inv @ innov)


def rows(*entries) -> np.ndarray:
    """A measurement matrix of the state's rows: each entry the row's {index: coefficient}."""
    H = np.zeros((len(entries), N))
    for i, row in enumerate(entries):
        for k, c in row.items():
            H[i, k] = c
    return H


def test_the_scalar_filter_equals_the_matrix_form():
    """PlanarEkf's prediction and updates written out on the scalars against the textbook matrix
    form in numpy (F P F^T + Q; K = P H^T S^-1; Joseph form), on random states and covariances;
    the covariance stays exactly symmetric."""
    rng = np.random.default_rng(7)
    q = NOISE
    for _ in range(50):
        s0 = rng.normal(size=N) * (1.0, 1.0, 2.0, 0.3, 0.5, 0.01)
        a = rng.normal(size=(N, N))
        P0 = a @ a.T * 0.01 + np.eye(N) * 1e-4
        ekf = PlanarEkf(q, 0.0, s0, P0)
        dt = float(rng.uniform(0.001, 0.05))
        ekf.predict(dt)
        yaw, v, w = s0[YAW], s0[3], s0[4]
        F = np.eye(N)
        F[X, YAW], F[X, 3], F[Y, YAW], F[Y, 3], F[YAW, 4] = (-v * math.sin(yaw) * dt, math.cos(yaw) * dt,
                                                            v * math.cos(yaw) * dt, math.sin(yaw) * dt, dt)
        Q = np.diag([q.slip_var_per_m * abs(v) * dt + q.pose_var * dt] * 2
                    + [q.slip_yaw_var_per_rad * abs(w) * dt + q.yaw_var * dt, q.accel_var * dt,
                       q.ang_accel_var * dt, q.gyro_bias_var * dt])
        expect_s = s0 + np.array([v * math.cos(yaw) * dt, v * math.sin(yaw) * dt, w * dt, 0, 0, 0])
        expect_s[YAW] = wrap_pi(expect_s[YAW])
        assert np.allclose(ekf.s, expect_s, rtol=1e-12, atol=1e-14)
        assert np.allclose(ekf.P, F @ P0 @ F.T + Q, rtol=1e-10, atol=1e-15)
        assert np.array_equal(ekf.P, ekf.P.T)

        for h_pairs, H in ((h_gyro, rows({W: 1.0, BG: 1.0})), (h_speed, rows({V: 1.0}))):
            z, r = float(rng.normal()), float(rng.uniform(1e-6, 1e-2))
            ref_s, ref_P, _ = matrix_update(ekf, (z,), H, np.array([[r]]))
            ekf.update_scalar(z, h_pairs, r)
            assert np.allclose(ekf.s, ref_s, rtol=1e-9, atol=1e-12)
            assert np.allclose(ekf.P, ref_P, rtol=1e-8, atol=1e-13)
            assert np.array_equal(ekf.P, ekf.P.T)

        z = (float(rng.normal()), float(rng.normal()), float(rng.uniform(-3.1, 3.1)))
        b = rng.normal(size=(3, 3))
        R = b @ b.T * 1e-4 + np.eye(3) * 1e-6
        ref_s, ref_P, ref_d2 = matrix_update(ekf, z, rows({X: 1.0}, {Y: 1.0}, {YAW: 1.0}), R, (2,))
        got = ekf.update_pose(z, R.tolist())
        assert got.accepted
        assert got.mahalanobis2 == pytest.approx(ref_d2, rel=1e-9)
        assert np.allclose(ekf.s, ref_s, rtol=1e-9, atol=1e-12)
        assert np.allclose(ekf.P, ref_P, rtol=1e-7, atol=1e-13)
        assert np.array_equal(ekf.P, ekf.P.T)
    # the gate: a pose far outside the covariance changes nothing
    before = ekf.copy()
    res = ekf.update_pose((before.s[X] + 100.0, before.s[Y], before.s[YAW]), np.eye(3).tolist(), 9.0)
    assert not res.accepted and ekf.s == before.s and np.array_equal(ekf.P, before.P)
