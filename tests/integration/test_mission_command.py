"""`./sar mission` itself (launch, take-off and search, progress, rosbag, report, plots, exit
status, Ctrl-C) on the simulator with fake agents (tests/support/profiles/mission_fake.py); the
report's figures are checked against the bag's ground truth, computed here on their own."""
import json
import math
import os
import signal
import subprocess
import time

import rosbag

from tests.support.procs import REPO, VENV_PYTHON, wait_for

PROFILE = "tests/support/profiles/mission_fake.py"


def sar_mission(out, *extra):
    return subprocess.Popen([str(VENV_PYTHON), "-m", "launch_py.cli", "mission", "--profile", PROFILE,
                             "--rate", "0", "--out", str(out), "--no-snapshot", *extra],
                            cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            start_new_session=True)


def finish(p, timeout_s):
    """The output of `./sar mission`; past the timeout it is stopped as Ctrl-C stops it (it then stops
    the launch and the recorder, which run in sessions of their own), and killed only if that fails."""
    try:
        out, _ = p.communicate(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGINT)
        try:
            p.communicate(timeout=180)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait()
        raise
    return out.decode(errors="replace")


def truth_at(bag_path, body, t):
    best = None
    with rosbag.Bag(str(bag_path)) as bag:
        for _, msg, _ in bag.read_messages(topics=["/sim/ground_truth"]):   # every body, one TFMessage
            for tf in msg.transforms:
                dt = abs(tf.header.stamp.to_sec() - t)
                if tf.child_frame_id == body and (best is None or dt < best[0]):
                    best = (dt, tf.transform.translation.x, tf.transform.translation.y)
    return best


def test_a_world_without_persons_is_refused_unless_persons_are_given(tmp_path):
    """The persons to rescue default to the world's count (the operator's knowledge of the arena);
    `empty` has none, so the mission could never complete: refused at once, nothing launched."""
    p = sar_mission(tmp_path / "run", "--world", "empty")
    text = finish(p, 60)
    assert p.returncode == 2 and "has no persons" in text, text
    assert not (tmp_path / "run").exists()
    p = sar_mission(tmp_path / "run", "--world", "visionen", "--persons", "0")
    text = finish(p, 60)
    assert p.returncode == 2 and "at least 1" in text, text


def test_an_output_folder_with_an_earlier_mission_is_refused(tmp_path):
    """A new mission there would resume the earlier one's saved state and overwrite its files."""
    out = tmp_path / "run"
    (out / "launch").mkdir(parents=True)
    (out / "report.json").write_text("{}")
    p = sar_mission(out)
    text = finish(p, 60)
    assert p.returncode == 2 and "holds an earlier mission (report.json, launch)" in text, text
    assert (out / "report.json").read_text() == "{}" and not (out / "world.yaml").exists()


def test_mission_completes_and_reports(tmp_path):
    out = tmp_path / "run"
    p = sar_mission(out)
    text = finish(p, 600)  # ~50 s on a quiet machine
    assert p.returncode == 0, text
    assert "state complete" in text and "rescued 2/2" in text  # the progress line
    r = json.loads((out / "report.json").read_text())
    assert r["outcome"] == "complete" and r["persons_rescued"] == 2
    assert r["sim_time_s"] > 0 and r["wall_time_s"] > 0 and r["rtf"] > 0
    assert [s["state"] for s in r["states"]][-1] == "complete"
    persons = {x["color"]: x for x in r["persons"]}
    assert persons["blue"]["found_by"] == "uav1" and persons["yellow"]["found_by"] == "rover1"
    assert persons["blue"]["found_at_s"] <= persons["blue"]["rescued_at_s"]
    assert r["nofly_incursions"] == 0 and isinstance(r["collisions"], int)
    assert r["map"] is None or 0.0 <= r["map"]["precision"] <= 1.0  # no mapper in this profile
    # the estimate error against the bag's ground truth at the rescue time
    bag = out / "mission.bag"
    info = subprocess.run(["rosbag", "info", str(bag)], stdout=subprocess.PIPE, text=True)
    assert info.returncode == 0 and "/mission/state" in info.stdout and "/sim/ground_truth " in info.stdout
    for color, rec in persons.items():
        t = rec["rescued_at_s"] + r["mission_start_s"]
        dt, x, y = truth_at(bag, f"person_{color}", t)
        assert dt < 0.1
        err = math.hypot(rec["estimate"][0] - x, rec["estimate"][1] - y)
        assert abs(err - rec["estimate_error_m"]) < 0.05, (color, err, rec)
    for png in ("map.png", "trajectories.png", "timeline.png"):
        assert (out / png).stat().st_size > 10_000, png
    # ./sar report regenerates the same outcome and persons from the bag alone
    again = tmp_path / "again"
    rep = subprocess.run([str(VENV_PYTHON), "-m", "launch_py.cli", "report", str(bag), "--out", str(again)],
                         cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=120)
    assert rep.returncode == 0, rep.stdout
    r2 = json.loads((again / "report.json").read_text())
    assert r2["outcome"] == "complete"
    assert [(x["color"], x["estimate_error_m"]) for x in r2["persons"]] == \
        [(x["color"], x["estimate_error_m"]) for x in r["persons"]]


def test_ctrl_c_aborts_and_still_reports(tmp_path):
    out = tmp_path / "run"
    p = sar_mission(out, "--arg", "fake_delay_s:=10000")  # the agents never finish a task
    wait_for(lambda: (out / "launch" / "mission_state.json").exists()
             and json.loads((out / "launch" / "mission_state.json").read_text())["state"] == "take_off",
             120.0, "the mission in take-off")
    time.sleep(1.0)
    os.killpg(p.pid, signal.SIGINT)
    text = finish(p, 120)
    assert p.returncode == 1, text
    r = json.loads((out / "report.json").read_text())
    assert r["outcome"] == "aborted" and "SIGINT" in r["reason"]
    assert not (out / "mission.bag.active").exists()
    info = subprocess.run(["rosbag", "info", str(out / "mission.bag")], stdout=subprocess.PIPE, text=True)
    assert info.returncode == 0
    assert "master stopped" in (out / "launch" / "launch.log").read_text()
