"""The simulator core: reproducibility, odometry drift model, persons' paths, sensor schedule."""
import collections
import math

import numpy as np
import pytest

from sim.engine import Simulator, config
from sim.outputs import ImageOut, ImuOut, OdomOut, PosesOut, ScanOut
from sim.world import load_world, parse_world


class Recorder:
    def __init__(self):
        self.by_topic = collections.defaultdict(list)

    def __call__(self, out):
        self.by_topic[out.topic].append(out)


def drive_pattern(sim, t):
    """A fixed command schedule: straight, then a left arc, then a right turn."""
    if t < 3.0:
        sim.set_motor_cmd("rover1", 0.7, 0.7)
    elif t < 6.0:
        sim.set_motor_cmd("rover1", 0.5, 0.9)
    else:
        sim.set_motor_cmd("rover1", 0.9, 0.2)


def run_visionen(seed, sim_s=8.0):
    rec = Recorder()
    with Simulator(config(seed=seed), sink=rec) as sim:
        traj = []
        while sim.time_s < sim_s - 1e-9:
            drive_pattern(sim, sim.time_s)
            sim.step()
            if sim.steps % 20 == 0:
                traj.append([v for name in ("rover1", "person_blue", "person_yellow")
                             for v in sim.body_pose(name)[0]])
    return np.array(traj), rec


def test_same_world_and_seed_give_the_same_run():
    traj_a, rec_a = run_visionen(seed=7)
    traj_b, rec_b = run_visionen(seed=7)
    assert traj_a.shape[0] == 80
    np.testing.assert_array_equal(traj_a, traj_b)
    for topic in ("/rover1/scan", "/rover1/wheel_odom", "/rover1/imu", "/rover1/camera"):
        a, b = rec_a.by_topic[topic], rec_b.by_topic[topic]
        assert len(a) == len(b) > 0
    np.testing.assert_array_equal(np.array([s.ranges for s in rec_a.by_topic["/rover1/scan"]]),
                                  np.array([s.ranges for s in rec_b.by_topic["/rover1/scan"]]))
    np.testing.assert_array_equal(rec_a.by_topic["/rover1/camera"][-1].bgr,
                                  rec_b.by_topic["/rover1/camera"][-1].bgr)
    assert [o.position for o in rec_a.by_topic["/rover1/wheel_odom"]] == \
        [o.position for o in rec_b.by_topic["/rover1/wheel_odom"]]
    # the rover really drove, and the persons moved
    assert np.linalg.norm(traj_a[-1, :2] - traj_a[0, :2]) > 1.0
    assert np.linalg.norm(traj_a[-1, 3:5] - traj_a[0, 3:5]) > 0.5


def test_another_seed_changes_the_noise_not_the_world():
    _, rec_a = run_visionen(seed=7, sim_s=1.0)
    _, rec_b = run_visionen(seed=8, sim_s=1.0)
    ra = rec_a.by_topic["/rover1/scan"][0].ranges
    rb = rec_b.by_topic["/rover1/scan"][0].ranges
    assert not np.array_equal(ra, rb)
    finite = np.isfinite(ra) & np.isfinite(rb)
    assert np.abs(ra[finite] - rb[finite]).max() < 0.1  # same geometry, different noise


def test_sensors_fire_at_their_rates_in_sim_time():
    rec = Recorder()
    with Simulator(config(), sink=rec) as sim:
        sim.run_for(2.0)
    expected = {"/rover1/scan": (10, ScanOut), "/rover1/camera": (15, ImageOut),
                "/rover1/wheel_odom": (50, OdomOut),
                "/rover1/imu": (100, ImuOut), "/sim/ground_truth/rover1": (50, OdomOut),
                "/sim/ground_truth/person_blue": (50, OdomOut), "/sim/ground_truth": (50, PosesOut)}
    for topic, (rate, kind) in expected.items():
        outs = rec.by_topic[topic]
        assert all(isinstance(o, kind) for o in outs)
        stamps = np.array([o.stamp_s for o in outs])
        assert len(outs) == pytest.approx(2.0 * rate + 1, abs=1), topic
        assert np.mean(np.diff(stamps)) == pytest.approx(1.0 / rate, rel=0.02), topic
    # the one message of every body: the same sample as each body's own
    every_body, blue = rec.by_topic["/sim/ground_truth"], rec.by_topic["/sim/ground_truth/person_blue"]
    for every, one in zip(every_body, blue, strict=True):
        assert [name for name, _, _ in every.poses] == sim.ground_truth_bodies
        name, pos, orn = every.poses[sim.ground_truth_bodies.index("person_blue")]
        assert every.stamp_s == one.stamp_s and pos == one.position and orn == one.orientation
    img = rec.by_topic["/rover1/camera"][0]
    assert img.bgr.shape == (240, 320, 3) and img.bgr.dtype == np.uint8 and img.frame_id == "rover1/camera"


def test_static_transforms_of_the_rover():
    with Simulator(config(camera_pitch_deg=0.0)) as sim:
        tfs = {(t.parent, t.child): t for t in sim.static_transforms}
    laser = tfs[("rover1/base_link", "rover1/laser")]
    assert laser.xyz == pytest.approx((0.05, 0.0, 0.10)) and laser.quat == pytest.approx((0, 0, 0, 1))
    cam = tfs[("rover1/base_link", "rover1/camera")]
    assert cam.xyz == pytest.approx((0.19, 0.0, 0.05))
    # optical frame: z forward (= base x), x right (= base -y), y down (= base -z)
    from sim.camera import quat_to_matrix
    rot = quat_to_matrix(cam.quat)
    np.testing.assert_allclose(rot[:, 2], [1, 0, 0], atol=1e-6)
    np.testing.assert_allclose(rot[:, 0], [0, -1, 0], atol=1e-6)
    np.testing.assert_allclose(rot[:, 1], [0, 0, -1], atol=1e-6)


def odom_world(start=(2.0, 2.0, 0.3)):
    return parse_world({"arena": {"size": [10.0, 8.0]}, "agents": {"rover1": {"start": list(start)}}})


def true_in_start_frame(sim, start):
    (x, y, _), q = sim.body_pose("rover1")
    yaw = sim.bullet.getEulerFromQuaternion(q)[2]
    c, s = math.cos(start[2]), math.sin(start[2])
    dx, dy = x - start[0], y - start[1]
    return c * dx + s * dy, -s * dx + c * dy, yaw - start[2]


def test_wheel_odometry_without_errors_follows_the_encoders():
    """With no scale, gauge or noise errors the odometry is the encoders' (track speeds')
    integral; driving straight that is the true motion within 2 %, turning it is not (slip)."""
    start = (2.0, 2.0, 0.3)
    rec = Recorder()
    cfg = config(odom_scale_std=0.0, odom_gauge_std=0.0, odom_speed_noise_mps=0.0, motor_timeout_s=0.0)
    with Simulator(cfg, world=odom_world(start), sink=rec) as sim:
        sim.set_motor_cmd("rover1", 0.8, 0.8)
        sim.run_for(4.0)
        truth = true_in_start_frame(sim, start)
        odom = rec.by_topic["/rover1/wheel_odom"][-1]
    assert odom.frame_id == "rover1/odom" and odom.child_frame_id == "rover1/base_link"
    true_dist = math.hypot(truth[0], truth[1])
    assert true_dist > 1.0
    assert math.hypot(odom.position[0] - truth[0], odom.position[1] - truth[1]) < 0.02 * true_dist
    yaw = 2 * math.atan2(odom.orientation[2], odom.orientation[3])
    assert yaw == pytest.approx(truth[2], abs=0.005)


def rec_path_length(odoms) -> float:
    pts = np.array([o.position[:2] for o in odoms])
    return float(np.hypot(*np.diff(pts, axis=0).T).sum())


def test_straight_driving_odometry_within_two_percent():
    """Default errors (the seeded scale and gauge errors, encoder noise) over several seeds: the
    distance the odometry measures driving straight is the true one within 2 %."""
    start = (1.0, 4.0, 0.0)
    for seed in (1, 2, 3, 4, 5):
        rec = Recorder()
        with Simulator(config(seed=seed, motor_timeout_s=0.0), world=odom_world(start), sink=rec) as sim:
            sim.set_motor_cmd("rover1", 1.0, 1.0)
            sim.run_for(15.0)
            truth = true_in_start_frame(sim, start)
        true_dist = math.hypot(truth[0], truth[1])
        assert true_dist > 5.0
        # the distance: the seeded scale errors bend the odometry's path (heading drift, see the
        # drift test below), so its chord is compared with the help of its own path length
        assert rec_path_length(rec.by_topic["/rover1/wheel_odom"]) == pytest.approx(true_dist, rel=0.02), seed


def test_odometry_covariance_propagation_is_f_p_ft_plus_q():
    from sim.rover import OdomCovariance, OdomDrift, WheelOdometry
    q_d, q_yd, q_yr = 1e-3, 3e-3, 0.25
    cov = OdomCovariance(q_d, q_yd, q_yr)
    odo = WheelOdometry(0.25, OdomDrift(0.0, 0.0, 0.0), np.random.default_rng(0))
    ref = np.zeros((3, 3))
    last = (0.0, 0.0)
    for left, right, n in ((0.3, 0.3, 50), (0.1, 0.35, 40), (-0.2, 0.2, 30), (0.3, 0.05, 40)):
        for _ in range(n):
            odo.update(left, right, 0.02)
            cov.update(odo)
            dd, dyaw = odo.distance_m - last[0], odo.turned_rad - last[1]
            last = (odo.distance_m, odo.turned_rad)
            c, s = math.cos(odo.yaw), math.sin(odo.yaw)
            f = np.array([[1.0, 0.0, -s * dd], [0.0, 1.0, c * dd], [0.0, 0.0, 1.0]])
            q = q_d * dd * np.outer([c, s, 0.0], [c, s, 0.0])
            q[2, 2] += q_yd * dd + q_yr * dyaw
            ref = f @ ref @ f.T + q
    np.testing.assert_allclose(cov.matrix, ref, rtol=1e-12, atol=1e-15)
    assert np.all(np.linalg.eigvalsh(ref) > 0)


def test_odometry_covariance_grows_with_distance_and_turning():
    rec = Recorder()
    with Simulator(config(motor_timeout_s=0.0), world=odom_world((2.0, 4.0, 0.0)), sink=rec) as sim:
        sim.run_for(1.0)
        rest = rec.by_topic["/rover1/wheel_odom"][-1]
        sim.run_for(1.0)
        still = rec.by_topic["/rover1/wheel_odom"][-1]
        sim.set_motor_cmd("rover1", 1.0, 1.0)
        sim.run_for(2.0)
        driving = rec.by_topic["/rover1/wheel_odom"][-1]
        sim.run_for(2.0)
        driven = rec.by_topic["/rover1/wheel_odom"][-1]
        sim.set_motor_cmd("rover1", -1.0, 1.0)
        sim.run_for(2.0)
        turning = rec.by_topic["/rover1/wheel_odom"][-1]
        sim.set_motor_cmd("rover1", 0.0, 0.0)
        sim.run_for(1.0)
        stopped = rec.by_topic["/rover1/wheel_odom"][-1]
    x, y, yaw = 0, 1, 5
    assert still.pose_var == rest.pose_var  # standing: nothing grows
    assert driven.pose_var[x] > driving.pose_var[x] > 2 * rest.pose_var[x]  # with distance
    # heading error over distance becomes cross-track error
    assert driven.pose_var[y] > driving.pose_var[y] > rest.pose_var[y]
    assert driven.pose_var[yaw] > driving.pose_var[yaw]
    assert turning.pose_var[yaw] > 5 * driven.pose_var[yaw]  # turning in place: mostly yaw
    assert turning.pose_var[x] < 1.2 * driven.pose_var[x]  # and little position
    assert stopped.pose_var == pytest.approx(turning.pose_var, rel=0.01)
    cfg = config()
    # twist: encoder noise at rest, plus the relative errors when moving
    assert rest.twist_var[0] < 1e-4 and rest.twist_var[5] < 1e-3
    v, w = driven.linear[0], turning.angular[2]
    assert v > 0.3 and w > 1.5
    assert driven.twist_var[0] == pytest.approx((cfg["odom_twist_v_rel_std"] * v) ** 2
                                                + cfg["odom_speed_noise_mps"] ** 2 / 2, rel=1e-6)
    assert turning.twist_var[5] > (cfg["odom_twist_w_rel_std"] * w) ** 2
    assert all(var > 0 for out in (rest, driven, turning) for var in out.pose_var + out.twist_var)


def test_wheel_odometry_drift_follows_its_model():
    start = (2.0, 4.0, 0.0)
    rec = Recorder()
    cfg = config(odom_scale_std=0.05, odom_gauge_std=0.05, odom_speed_noise_mps=0.0, seed=11,
                 motor_timeout_s=0.0)
    with Simulator(cfg, world=odom_world(start), sink=rec) as sim:
        odo = sim.rovers["rover1"].odom
        sim.set_motor_cmd("rover1", 0.8, 0.8)
        sim.run_for(6.0)
        truth = true_in_start_frame(sim, start)
        odom = rec.by_topic["/rover1/wheel_odom"][-1]
        # driving straight, the odometry runs an arc: its length is the true distance times the
        # mean track scale, its turn (scale_r - scale_l) * distance / assumed gauge
        true_dist = math.hypot(truth[0], truth[1])
        assert true_dist > 1.5 and abs(truth[2]) < 0.01
        mean_scale = (odo.scale_l + odo.scale_r) / 2
        assert abs(mean_scale - 1.0) > 0.005  # the seed did draw an error
        arc = true_dist * mean_scale
        expected_yaw = (odo.scale_r - odo.scale_l) * true_dist / odo.assumed_gauge
        yaw = 2 * math.atan2(odom.orientation[2], odom.orientation[3])
        assert yaw == pytest.approx(expected_yaw, abs=0.005)
        chord = 2 * arc / expected_yaw * math.sin(expected_yaw / 2)
        assert math.hypot(*odom.position[:2]) == pytest.approx(chord, abs=0.005)


def test_imu_measures_yaw_rate_and_gravity():
    rec = Recorder()
    cfg = config(imu_gyro_noise=0.0, imu_gyro_bias_std=0.0, imu_accel_noise=0.0, imu_accel_bias_std=0.0,
                 motor_timeout_s=0.0)
    with Simulator(cfg, world=odom_world(), sink=rec) as sim:
        sim.run_for(0.5)
        rest = rec.by_topic["/rover1/imu"][-1]
        sim.set_motor_cmd("rover1", -1.0, 1.0)
        sim.run_for(2.0)
        _, ang = sim.body_twist("rover1")
        turning = rec.by_topic["/rover1/imu"][-1]
    assert rest.linear_acceleration == pytest.approx((0.0, 0.0, 9.81), abs=0.05)
    assert ang[2] > 0.5 and turning.angular_velocity[2] == pytest.approx(ang[2], rel=0.02)


def run_person(motion, start, sim_s, obstacles=()):
    world = parse_world({"arena": {"size": [10.0, 8.0]}, "obstacles": list(obstacles),
                         "persons": [{"color": "blue", "start": list(start), "motion": motion}],
                         "agents": {"rover1": {"start": [0.5, 0.5, 0.0]}}})
    path = []
    with Simulator(config(), world=world) as sim:
        while sim.time_s < sim_s:
            sim.step()
            if sim.steps % 10 == 0:
                path.append(sim.body_pose("person_blue")[0][:2])
    return np.array(path)


def test_person_follows_its_circle():
    path = run_person({"type": "circle", "radius": 1.0, "speed": 0.2}, (5.0, 3.0, 0.0), 40.0)
    dist = np.hypot(path[:, 0] - 5.0, path[:, 1] - 4.0)  # centre on the left of the start heading
    assert np.all(np.abs(dist[50:] - 1.0) < 0.05)
    angle = np.unwrap(np.arctan2(path[:, 1] - 4.0, path[:, 0] - 5.0))
    assert (angle[-1] - angle[0]) == pytest.approx(40.0 * 0.2 / 1.0, rel=0.05)  # counter-clockwise


def test_person_goes_back_and_forth_on_its_line():
    path = run_person({"type": "line", "to": [6.0, 2.0], "speed": 0.25}, (3.0, 2.0, 0.0), 40.0)
    assert np.all(np.abs(path[:, 1] - 2.0) < 0.08)
    assert path[:, 0].max() > 5.85 and path[:, 0].min() < 3.15 and path[-1, 0] < 5.9
    reached = np.flatnonzero(path[:, 0] > 5.85)
    assert path[reached[0]:, 0].min() < 3.2  # came back after reaching the far end


def test_person_waypoints_and_collisions():
    pts = [[7.0, 2.0], [7.0, 5.0]]
    motion = {"type": "waypoints", "points": pts, "speed": 0.3, "loop": False}
    path = run_person(motion, (3.0, 2.0, 0.0), 30.0)
    assert np.hypot(*(path[-1] - [7.0, 5.0])) < 0.12
    # a box across the way stops it (its front at x = 4.75, half length 0.15)
    box = {"type": "box", "center": [5.0, 2.0], "size": [0.5, 1.0, 0.5]}
    path = run_person({"type": "line", "to": [8.0, 2.0], "speed": 0.3}, (3.0, 2.0, 0.0), 15.0, [box])
    assert path[:, 0].max() < 4.75 - 0.15 + 0.01


def test_shipped_worlds_build_and_run():
    for name in ("visionen", "empty", "corridors", "cluttered"):
        with Simulator(config(world=name)) as sim:
            sim.run_for(0.5)
            assert set(sim.ground_truth_bodies) == {"rover1", *[p.name for p in load_world(name).persons]}
