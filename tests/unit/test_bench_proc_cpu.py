"""The benchmarks' CPU sampler of a process tree (tests/bench/_proc_cpu.py) on real processes."""
import subprocess
import sys
import time

from tests.bench._proc_cpu import TreeCpu, label

BURN = "import time\nt = time.process_time()\nwhile time.process_time() - t < 0.4: pass\n"


def test_labels():
    assert label(["/usr/bin/python3", "/x/node.py", "__name:=mapper", "a:=b"], "python3") == "mapper"
    assert label([".venv/bin/python", "-u", "-m", "launch_py.cli", "mission"], "python") == "launch_py.cli"
    assert label(["/opt/ros/bin/rosmaster", "--core"], "rosmaster") == "rosmaster"
    assert label(["python3", "-c", "print(1)"], "python3") == "python -c"
    assert label([], "kworker") == "kworker"


def test_a_child_that_ended_is_counted_and_the_window_splits_the_run():
    # the root waits 0.3 s, then runs a child that burns 0.4 s of CPU and ends, then sleeps
    root = subprocess.Popen([sys.executable, "-c",
                             "import subprocess, sys, time\ntime.sleep(0.3)\n"
                             f"subprocess.run([sys.executable, '-c', {BURN!r}, '__name:=burner'])\n"
                             "time.sleep(0.4)\n"])
    t0 = time.monotonic()
    with TreeCpu(root.pid, period_s=0.05) as cpu:
        root.wait()
    before = cpu.window(t0, t0 + 0.2)
    whole = cpu.window()
    assert before.get("burner", 0.0) == 0.0
    assert 0.3 <= whole["burner"] <= 0.6
    assert whole["python -c"] < 0.3   # the root itself mostly slept
