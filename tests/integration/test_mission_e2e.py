"""The whole mission on the default world with the real agents, as the README's first command runs
it: `./sar mission` must complete and its report must agree with the ground truth in its bag
(persons rescued, estimates within 0.3 m, no no-fly incursion, no collision, every file written).
About 100 s of sim time, 2-3 min of wall time on 2 cores; SAR_MISSION_E2E=0 leaves it out."""
import json
import math
import os
import subprocess

import pytest
import rosbag

from launch_py.profiles_index import load_profile
from sim.world import load_world
from tests.support.procs import REPO, VENV_PYTHON


def agents_present() -> bool:
    p = load_profile("mission")
    names = {n.name for n in p.nodes(p.parse_args([]))}
    return {"rover_agent", "uav_agent"} <= names


pytestmark = pytest.mark.skipif(os.environ.get("SAR_MISSION_E2E") == "0" or not agents_present(),
                                reason="SAR_MISSION_E2E=0, or the mission profile lacks an agent")


def truth_track(bag_path, body):
    """The body's true path from the bag: /sim/ground_truth, every body's pose in one TFMessage."""
    with rosbag.Bag(str(bag_path)) as bag:
        return [(tf.header.stamp.to_sec(), tf.transform.translation.x, tf.transform.translation.y)
                for _, m, _ in bag.read_messages(topics=["/sim/ground_truth"])
                for tf in m.transforms if tf.child_frame_id == body]


def test_whole_mission_default_world(tmp_path):
    out = tmp_path / "run"
    p = subprocess.run([str(VENV_PYTHON), "-m", "launch_py.cli", "mission", "--out", str(out), "--timeout",
                        os.environ.get("SAR_MISSION_E2E_TIMEOUT", "900")], cwd=REPO,
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=7200)
    text = p.stdout.decode(errors="replace")
    r = json.loads((out / "report.json").read_text())
    assert p.returncode == 0 and r["outcome"] == "complete", text[-3000:]
    world = load_world("visionen")
    assert r["persons_rescued"] == len(world.persons)
    assert {x["color"] for x in r["persons"]} == {q.color for q in world.persons}
    bag = out / "mission.bag"
    assert subprocess.run(["rosbag", "info", str(bag)], stdout=subprocess.DEVNULL).returncode == 0
    for rec in r["persons"]:
        t = rec["rescued_at_s"] + r["mission_start_s"]
        track = truth_track(bag, f"person_{rec['color']}")
        _, x, y = min(track, key=lambda s: abs(s[0] - t))
        err = math.hypot(rec["estimate"][0] - x, rec["estimate"][1] - y)
        assert abs(err - rec["estimate_error_m"]) < 0.05
        assert err <= 0.3, rec
        assert rec["found_by"] in ("rover1", "uav1") and rec["found_at_s"] <= rec["rescued_at_s"]
    assert r["nofly_incursions"] == 0, r["nofly_incursion_list"]
    assert r["collisions"] == 0, r["collision_list"]
    assert 0.5 < r["map"]["precision"] <= 1.0 and 0.5 < r["map"]["recall"] <= 1.0
    for f in ("map.png", "trajectories.png", "timeline.png", "rviz.png"):
        assert (out / f).stat().st_size > 10_000, f
