"""Processes and ROS masters for tests: free ports, start, wait explicitly, stop by process id.

Every process started here runs in its own session (process group == its pid), and is stopped by
that pid with SIGINT, then SIGTERM, then SIGKILL. Nothing is ever killed by name.
"""
from __future__ import annotations

import os
import signal
import subprocess
import threading
import time
from pathlib import Path

import rosgraph

from launch_py.runner import free_port  # noqa: F401  (a free TCP port, never 11311)
from sar_common.procs import stop_group

REPO = Path(__file__).resolve().parents[2]
VENV_PYTHON = REPO / ".venv" / "bin" / "python"
DEVEL_LIB = REPO / "catkin_ws" / "devel" / "lib" / "sar"


def wait_for(predicate, timeout_s: float, what: str, poll_s: float = 0.05):
    """Polls `predicate` until it returns something truthy; raises TimeoutError naming `what`."""
    deadline = time.monotonic() + timeout_s
    while True:
        value = predicate()
        if value:
            return value
        if time.monotonic() > deadline:
            raise TimeoutError(f"timed out after {timeout_s:.1f} s waiting for {what}")
        time.sleep(poll_s)


def stop_process(proc: subprocess.Popen, sigint_s: float = 5.0, sigterm_s: float = 3.0) -> None:
    """Stops a process started with start_new_session=True, and its group, by its pid."""
    stop_group(proc, ((signal.SIGINT, sigint_s), (signal.SIGTERM, sigterm_s), (signal.SIGKILL, 5.0)))


class ProcessSet:
    """Processes a test started; `stop_all` stops them in reverse order."""

    def __init__(self, log_dir: Path):
        self.log_dir = Path(log_dir)
        self.log_dir.mkdir(parents=True, exist_ok=True)
        self.procs: list[tuple[str, subprocess.Popen]] = []

    def start(self, name: str, argv: list[str], env: dict | None = None, cwd=None) -> subprocess.Popen:
        log = open(self.log_dir / f"{name}.log", "wb")
        proc = subprocess.Popen(
            [str(a) for a in argv], stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
            env=env, cwd=cwd or REPO, start_new_session=True)
        log.close()
        self.procs.append((name, proc))
        return proc

    def log(self, name: str) -> str:
        return (self.log_dir / f"{name}.log").read_text(errors="replace")

    def stop_all(self) -> None:
        for _, proc in reversed(self.procs):
            stop_process(proc)

    def pids(self) -> list[int]:
        return [p.pid for _, p in self.procs]


def pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    # a zombie is not alive
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(")")[-1].split()[0] != "Z"
    except FileNotFoundError:
        return False


class RosMaster:
    """A rosmaster on a free port, for one test or one module. Use as a context manager."""

    def __init__(self, log_dir: Path, port: int | None = None, host: str = "127.0.0.1"):
        self.port = port or free_port()
        self.uri = f"http://{host}:{self.port}/"
        self.procs = ProcessSet(log_dir)

    def env(self, **extra) -> dict:
        """Environment for a process that joins this master."""
        env = dict(os.environ)
        env["ROS_MASTER_URI"] = self.uri
        env.setdefault("ROS_IP", "127.0.0.1")
        env.pop("ROS_HOSTNAME", None)
        env["ROS_LOG_DIR"] = str(self.procs.log_dir / "ros")
        env["PYTHONUNBUFFERED"] = "1"
        pp = env.get("PYTHONPATH", "")
        if str(REPO) not in pp.split(":"):  # as the launcher does: the repo's packages importable
            env["PYTHONPATH"] = f"{REPO}:{pp}" if pp else str(REPO)
        env.update({k: str(v) for k, v in extra.items()})
        return env

    def master(self) -> rosgraph.Master:
        return rosgraph.Master("/sar_test", master_uri=self.uri)

    def is_up(self) -> bool:
        try:
            self.master().getPid()
            return True
        except Exception:
            return False

    def __enter__(self) -> RosMaster:
        self.proc = self.procs.start("rosmaster", ["rosmaster", "--core", "-p", str(self.port)],
                                     env=self.env())
        wait_for(self.is_up, 20.0, f"rosmaster on port {self.port}")
        return self

    def __exit__(self, *exc) -> None:
        self.procs.stop_all()

    # Helpers for nodes that join this master -------------------------------------------------
    def start_python(self, name: str, script, *args, env: dict | None = None,
                     prefix: list[str] | None = None) -> subprocess.Popen:
        """`prefix`: an argv prefix, such as `ip netns exec NS` (tests/support/netns.py)."""
        argv = [*(prefix or []), VENV_PYTHON, script, *args]
        return self.procs.start(name, argv, env=self.env(**(env or {})))

    def start_cpp(self, name: str, executable: str, *args, env: dict | None = None) -> subprocess.Popen:
        return self.procs.start(name, [DEVEL_LIB / executable, *args], env=self.env(**(env or {})))

    def topic_advertised(self, topic: str) -> bool:
        try:
            return any(t == topic for t, _ in self.master().getPublishedTopics(""))
        except Exception:
            return False

    def service_up(self, service: str) -> bool:
        try:
            self.master().lookupService(service)
            return True
        except Exception:
            return False


_UNPICKLE_LOCK = threading.Lock()


def capture(master: RosMaster, topic: str, msg_type: str, count: int = 1, timeout_s: float = 20.0):
    """Messages received on `topic` by a separate rospy process joined to `master`.

    Returns the list (possibly shorter than `count` if the timeout passed first)."""
    import pickle
    import tempfile

    with tempfile.NamedTemporaryFile(suffix=".pkl", delete=False) as f:
        out = f.name
    proc = subprocess.run(
        [str(VENV_PYTHON), str(REPO / "tests" / "support" / "capture.py"), topic, msg_type,
         str(count), str(timeout_s), out],
        env=master.env(), stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
        timeout=timeout_s + 30, start_new_session=True)
    try:
        # Unpickling imports the message modules; tests capture from several threads at once, and
        # concurrent first imports of generated message modules can deadlock: one at a time.
        with _UNPICKLE_LOCK, open(out, "rb") as f:
            return pickle.load(f)
    except (EOFError, FileNotFoundError) as err:
        output = proc.stdout.decode(errors="replace")
        raise RuntimeError(f"capture of {topic} failed: {output}") from err
    finally:
        os.unlink(out)
