"""The rostest suites (tests/rostest/*.test) under `rostest`, as a team's ROS CI runs them, collected
by `./sar test`. Each suite runs in its own rostest process (with a master of its own on a free
port); the suites run side by side, each as `rostest sar X.test` (the package and the file's name,
as a team's CI names them)."""
import os
import subprocess
from concurrent.futures import ThreadPoolExecutor

import pytest

from tests.support.procs import REPO

SUITES = sorted((REPO / "tests" / "rostest").glob("*.test"))


def run_suite(path, home):
    env = dict(os.environ, ROS_HOME=str(home), ROS_LOG_DIR=str(home / "log"))
    if not env.get("ROS_IP") and not env.get("ROS_HOSTNAME"):   # loopback only, whatever the host's name
        env["ROS_IP"] = "127.0.0.1"
    p = subprocess.run(["rostest", "--text", "sar", path.name], cwd=REPO, env=env, stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, timeout=600, start_new_session=True)
    return p.returncode, p.stdout.decode(errors="replace")


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    with ThreadPoolExecutor(max_workers=len(SUITES)) as pool:
        futures = {s.stem: pool.submit(run_suite, s, tmp_path_factory.mktemp(s.stem)) for s in SUITES}
        return {name: f.result() for name, f in futures.items()}


def test_there_are_suites():
    assert {s.stem for s in SUITES} >= {"mission", "sim"}


@pytest.mark.parametrize("suite", [s.stem for s in SUITES])
def test_rostest_suite(results, suite):
    rc, out = results[suite]
    tail = "\n".join(out.splitlines()[-40:])
    assert rc == 0 and "RESULT: SUCCESS" in out, tail
    assert "FAILURES: 0" in out and "ERRORS: 0" in out, tail
