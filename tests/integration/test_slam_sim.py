"""SLAM on the simulator without motion capture (tests/support/slam_sim.py): the default world,
raw drifting wheel odometry, the SLAM node online, the drive recorded and mapped again with
`./sar map`. Checks: the offline map reproduces the online one, both maps against the world's
walls and boxes (precision and recall >= 0.85 within 1.5 cells), and the offline trajectory's mean
relative translational error (Kümmerle et al. 2009, scan pairs 1 m of travel apart) at most a
third of the wheel odometry's."""
import pytest

from sim.world import load_world
from tests.support import slam_sim


def test_slam_online_and_offline_without_mocap(ros_master, tmp_path):
    bag, online = slam_sim.drive_and_record(ros_master, tmp_path)
    said = [ln for ln in ros_master.procs.log("slam").splitlines() if "keyframes; scans" in ln]
    print("online:", said[-1] if said else "no scan counts logged")
    out = tmp_path / "offline"
    summary = slam_sim.run_offline(bag, out)
    print("offline:", summary)
    m = slam_sim.evaluate(bag, out, online, load_world("visionen"))
    print({k: round(v, 4) for k, v in m.items()})
    assert summary["loop_closures"] > 0
    assert m["rpe_slam_m"] <= m["rpe_odom_m"] / 3
    assert m["precision_slam"] >= 0.85 and m["recall_slam"] >= 0.85
    assert m["precision_slam_online"] >= 0.85 and m["recall_slam_online"] >= 0.85
    # Offline reproduces online: their occupied cells agree within one cell.
    assert m["resolution_offline"] == pytest.approx(m["resolution_online"])
    assert m["offline_near_online"] >= 0.9 and m["online_near_offline"] >= 0.9
