"""The Rover's state estimator with the simulator (profile `estimation`): with motion capture the
TF map -> rover1/base_link stays within 5 cm of the ground truth while the Rover drives, a 5 s
mocap dropout is bridged and does not make the pose jump when mocap returns; without mocap the TF
tree map -> rover1/odom -> rover1/base_link is still complete. Prints the estimator's CPU share."""
import json
import math
import os
import subprocess
import time

import pytest

from tests.support.launch import LaunchProc
from tests.support.procs import REPO, VENV_PYTHON, RosMaster, free_port

DRIVE = REPO / "tests" / "support" / "estimation_drive.py"
GAP = (12.0, 5.0)  # mocap withheld from 12 s to 17 s of the drive (sim time)


def _launch(tmp_path, *overrides) -> tuple[LaunchProc, RosMaster]:
    lp = LaunchProc(tmp_path, "estimation", "world:=empty", "rate:=1.0", "uav:=false",
                    f"qtm_port:={free_port()}", *overrides)
    m = lp.wait_output(r"master up at (\S+) ", 60)
    lp.wait_output(r"/rover1/state_estimator ready", 120)
    master = RosMaster(tmp_path / "clients")
    master.uri = m.group(1)
    return lp, master


def _cpu_s(pid: int) -> float:
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")  # utime + stime


def _drive(master: RosMaster, tmp_path, *args, timeout_s=300) -> dict:
    out = tmp_path / "drive.json"
    proc = subprocess.run([str(VENV_PYTHON), str(DRIVE), str(out), *args], env=master.env(),
                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=timeout_s,
                          start_new_session=True)
    assert proc.returncode == 0, proc.stdout.decode(errors="replace")
    return json.loads(out.read_text())


def _pid(lp: LaunchProc, fqn: str) -> int:
    return lp.node_pids()[fqn][-1]


def test_mocap_pose_within_5cm_and_no_jump_after_a_dropout(tmp_path):
    lp, master = _launch(tmp_path, "mocap_topic:=/rover1/mocap/odom_relayed")
    try:
        lp.wait_output(r"/base/qualisys_bridge ready", 90)
        est_pid, sim_pid = _pid(lp, "/rover1/state_estimator"), _pid(lp, "/sim/simulator")
        cpu0, sim0, wall0 = _cpu_s(est_pid), _cpu_s(sim_pid), time.monotonic()
        res = _drive(master, tmp_path, "--duration", "32", "--relay", "/rover1/mocap/odom",
                     "/rover1/mocap/odom_relayed", "--gap", str(GAP[0]), str(GAP[1]))
        wall = time.monotonic() - wall0
        cpu, sim_cpu = _cpu_s(est_pid) - cpu0, _cpu_s(sim_pid) - sim0
        s = res["samples"]
        assert res["finite"] and len(s) > 1200, res["counts"]  # 50 Hz ground truth over 32 s
        assert res["counts"]["withheld"] > 450  # 5 s of 100 Hz mocap
        gap_end = GAP[0] + GAP[1]
        err = [(r[0], math.hypot(r[4] - r[1], r[5] - r[2]), abs(math.remainder(r[6] - r[3], math.tau)))
               for r in s]
        tracked = [e for t, e, _ in err if not GAP[0] <= t < gap_end + 1.0]
        in_gap = [e for t, e, _ in err if GAP[0] <= t < gap_end]
        yaw_err = max(y for _, _, y in err)
        tracked.sort()
        # the pose jumps when the estimate moves differently from the truth between two samples
        jumps = [(b[0], math.hypot((b[4] - a[4]) - (b[1] - a[1]), (b[5] - a[5]) - (b[2] - a[2])))
                 for a, b in zip(s, s[1:], strict=False)]
        jump_return = max(j for t, j in jumps if gap_end - 0.1 <= t <= gap_end + 1.0)
        jump_other = max(j for t, j in jumps if not gap_end - 0.1 <= t <= gap_end + 1.0)
        travelled = sum(math.hypot(b[1] - a[1], b[2] - a[2]) for a, b in zip(s, s[1:], strict=False))
        print(f"\nmap -> base_link vs truth over {s[-1][0]:.0f} s, {travelled:.1f} m driven: with mocap "
              f"median {tracked[len(tracked) // 2] * 100:.2f} cm, "
              f"p95 {tracked[int(0.95 * len(tracked))] * 100:.2f} "
              f"cm, max {tracked[-1] * 100:.2f} cm; during the 5 s dropout max {max(in_gap) * 100:.2f} cm; "
              f"jump on return {jump_return * 100:.2f} cm (elsewhere max {jump_other * 100:.2f} cm); "
              f"max yaw error {math.degrees(yaw_err):.2f} deg")
        print(f"CPU over {wall:.1f} s wall: state_estimator {100 * cpu / wall:.1f} % of one core, "
              f"simulator {100 * sim_cpu / wall:.1f} % (ratio {cpu / max(sim_cpu, 1e-9):.2f})")
        assert travelled > 3.0
        assert tracked[-1] < 0.05
        assert max(in_gap) < 0.10
        assert jump_return < 0.03 and jump_other < 0.03
        # odom -> base_link is continuous: it moves no more than the Rover does, plus odometry's error
        odom_steps = [(math.hypot(b[7] - a[7], b[8] - a[8]), math.hypot(b[1] - a[1], b[2] - a[2]))
                      for a, b in zip(s, s[1:], strict=False)]
        assert all(o <= 1.2 * g + 0.005 for o, g in odom_steps)
        lp.interrupt()
        assert lp.wait(60) == 0
    finally:
        assert lp.close() == []


@pytest.mark.parametrize("source", ["mocap", "none"])
def test_without_mocap_the_tf_tree_is_complete(tmp_path, source):
    lp, master = _launch(tmp_path, "mocap:=false", f"localization_source:={source}")
    try:
        res = _drive(master, tmp_path, "--duration", "6")
        s = res["samples"]
        assert len(s) > 200 and res["finite"], res["counts"]
        # no localisation: map anchored at the odom origin, map -> odom the identity
        assert all(abs(r[4] - r[7]) < 1e-6 and abs(r[5] - r[8]) < 1e-6 for r in s)
        # and the odom frame dead-reckons the motion (its origin: the start pose)
        moved = math.hypot(s[-1][1] - s[0][1], s[-1][2] - s[0][2])
        odom_moved = math.hypot(s[-1][7] - s[0][7], s[-1][8] - s[0][8])
        assert moved > 1.0 and odom_moved == pytest.approx(moved, rel=0.1)
        lp.interrupt()
        assert lp.wait(60) == 0
    finally:
        assert lp.close() == []
