"""sar_common.procs.stop_group: a wrapper that exits at once on SIGINT does not get its child
killed half-way (rosbag record's wrapper and its recorder); a group that ignores SIGINT and SIGTERM
is escalated to SIGKILL."""
import signal
import subprocess
import sys
import textwrap
import time

from sar_common.procs import group_members, stop_group

CHILD = textwrap.dedent("""
    import signal, sys, time
    out = sys.argv[1]
    def finish(*_):
        time.sleep(1.0)                  # closing takes a while (the bag's index)
        open(out, "w").write("closed")
        sys.exit(0)
    signal.signal(signal.SIGINT, finish)
    open(out + ".ready", "w").write("")
    while True:
        time.sleep(0.05)
""")

WRAPPER = textwrap.dedent("""
    import subprocess, sys
    child = subprocess.Popen([sys.executable, "-c", sys.argv[1], sys.argv[2]])
    child.wait()                         # SIGINT: KeyboardInterrupt, the wrapper exits at once
""")

STUBBORN = "import signal, time\nsignal.signal(signal.SIGINT, signal.SIG_IGN)\n" \
           "signal.signal(signal.SIGTERM, signal.SIG_IGN)\nopen(__import__('sys').argv[1], 'w')\n" \
           "while True: time.sleep(0.05)\n"


def _wait_file(path, timeout_s=10.0):
    t_end = time.monotonic() + timeout_s
    while not path.exists():
        assert time.monotonic() < t_end, f"{path} never appeared"
        time.sleep(0.02)


def test_the_child_of_an_exiting_wrapper_finishes_before_the_group_is_killed(tmp_path):
    out = tmp_path / "bag"
    p = subprocess.Popen([sys.executable, "-c", WRAPPER, CHILD, str(out)], start_new_session=True)
    _wait_file(tmp_path / "bag.ready")
    assert len(group_members(p.pid)) == 2
    clean = stop_group(p, ((signal.SIGINT, 5.0), (signal.SIGTERM, 2.0), (signal.SIGKILL, 2.0)))
    assert clean
    assert out.read_text() == "closed"
    assert group_members(p.pid) == []


def test_a_group_ignoring_sigint_and_sigterm_is_killed(tmp_path):
    ready = tmp_path / "ready"
    p = subprocess.Popen([sys.executable, "-c", STUBBORN, str(ready)], start_new_session=True)
    _wait_file(ready)
    seen = []
    clean = stop_group(p, ((signal.SIGINT, 0.5), (signal.SIGTERM, 0.5), (signal.SIGKILL, 5.0)),
                       lambda sig, members: seen.append((sig, members)))
    assert not clean
    assert [s for s, _ in seen] == [signal.SIGINT, signal.SIGTERM]
    assert seen[0][1] == [p.pid]
    assert p.returncode == -signal.SIGKILL and group_members(p.pid) == []


def test_an_exited_process_is_left_alone():
    p = subprocess.Popen([sys.executable, "-c", "pass"], start_new_session=True)
    p.wait()
    assert stop_group(p) and stop_group(None)
