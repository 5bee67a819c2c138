"""sar_common.simclock.lean_sim_time: rospy's sleepers woken only at their deadlines, with rospy's
timing otherwise (tests/support/lean_clock_check.py drives /clock by hand in a process of its own)."""
import json
import os
import subprocess
import sys

import pytest

from tests.support.procs import REPO

CHECK = REPO / "tests" / "support" / "lean_clock_check.py"


def run(mode: str) -> dict:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(REPO), os.environ.get("PYTHONPATH", "")]))
    out = subprocess.run([sys.executable, str(CHECK), mode], capture_output=True, text=True, env=env,
                         timeout=60, check=True)
    return json.loads(out.stdout)


@pytest.fixture(scope="module")
def plain():
    return run("plain")


@pytest.fixture(scope="module")
def lean():
    return run("lean")


def test_timers_and_sleeps_wake_at_the_same_sim_times(plain, lean):
    # a 10 Hz rospy.Timer over 2 s of /clock at 100 Hz, then the clock set back to 0.1 s
    assert lean["fired"][:20] == pytest.approx([0.11] + [0.1 * k for k in range(2, 21)], abs=0.011)
    assert lean["fired"] == pytest.approx(plain["fired"], abs=0.011)
    assert lean["slept"] == pytest.approx(plain["slept"]) and lean["slept"][0] == pytest.approx(0.26)
    # a sleeper across the clock going back gets rospy's ROSTimeMovedBackwardsException; a timer
    # with reset=True goes on
    assert lean["backwards"] == plain["backwards"] == [pytest.approx(0.1)]
    assert lean["fired"][-1] == pytest.approx(0.1)


def test_the_clock_wakes_the_sleepers_only_at_their_deadlines(plain, lean):
    assert plain["notified"] == 200            # rospy: every /clock
    # the timer's 20 periods, the sleep's end, its first /clock, and a few ticks in which a woken
    # sleeper had not yet taken its deadline off
    assert 22 <= lean["notified"] <= 40
