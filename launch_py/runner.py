"""Runs a profile's nodes: master, start in dependency order, readiness, monitor, respawn, stop.

Stages, as roslaunch has them: a profile (launch_py.model) → this runner → a process monitor
loop with a callback when a process dies. Every node runs in its own session, so that stopping
it by its process id also stops whatever it started; nothing is ever stopped by name.
"""
from __future__ import annotations

import datetime as dt
import os
import re
import signal
import socket
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import rosgraph

from launch_py.model import REPO, Node, ProfileError, Ready, order_nodes
from sar_common.procs import stop_group
from sar_common.simclock import drop_clock_subscription

VENV_PYTHON = REPO / ".venv" / "bin" / "python"
CPP_BIN = REPO / "catkin_ws" / "devel" / "lib" / "sar"
POLL_S = 0.05


class LaunchError(RuntimeError):
    """The launch failed; the message names the node and the reason."""


def free_port() -> int:
    while True:
        with socket.socket() as s:
            s.bind(("", 0))
            port = s.getsockname()[1]
        if port != 11311:
            return port


def now_iso() -> str:
    return dt.datetime.now().astimezone().isoformat(timespec="milliseconds")


@dataclass
class Proc:
    """A node and its current process."""

    node: Node
    popen: subprocess.Popen | None = None
    starts: int = 0
    ready: bool = False
    started_at: float = 0.0
    respawn_at: float | None = None
    exit_codes: list[int] = field(default_factory=list)
    finished: bool = False  # exited and will not come back


class Runner:
    """Runs `nodes` (those of `machine`, or all) until stopped, a required node dies, or all
    nodes have exited. `run()` returns the exit status."""

    def __init__(self, nodes: list[Node], run_dir: Path, machine: str | None = None,
                 master_uri: str | None = None, master_port: int | None = None,
                 global_params: dict | None = None, out=sys.stdout, master_wait_s: float = 30.0):
        self.all_nodes = {n.name: n for n in nodes}
        order = order_nodes(nodes)
        self.local = [n for n in order if machine is None or n.machine == machine]
        if machine is not None and not self.local:
            machines = sorted({n.machine for n in nodes})
            raise ProfileError(f"no node belongs to machine {machine!r}; machines: {', '.join(machines)}")
        self.run_dir = Path(run_dir)
        self.log_dir = self.run_dir / "logs"
        self.log_dir.mkdir(parents=True, exist_ok=True)
        self.machine = machine
        self.master_uri = master_uri
        self.master_port = master_port
        self.master_wait_s = master_wait_s
        self.global_params = dict(global_params or {})
        self.out = out
        self.procs = {n.name: Proc(n) for n in self.local}
        self.start_order: list[str] = []
        self.master_proc: subprocess.Popen | None = None
        self.loopback_ip: str | None = None  # set when a local master runs without ROS_IP
        self._stop_signal: int | None = None
        self._rospy_ready = False
        self._first_messages: dict[str, bool] = {}
        self._launch_log = open(self.run_dir / "launch.log", "a")

    # output ------------------------------------------------------------------------------------
    def say(self, msg: str) -> None:
        line = f"[launch {dt.datetime.now().strftime('%H:%M:%S.%f')[:-3]}] {msg}"
        print(line, file=self.out, flush=True)
        self._launch_log.write(line + "\n")
        self._launch_log.flush()

    # master ------------------------------------------------------------------------------------
    def _master(self) -> rosgraph.Master:
        return rosgraph.Master("/sar_launch", master_uri=self.master_uri)

    def _master_up(self) -> bool:
        try:
            self._master().getPid()
            return True
        except Exception:
            return False

    def ensure_master(self) -> None:
        if self.master_uri:
            self.say(f"joining the master at {self.master_uri}")
            if not self._wait(self._master_up, self.master_wait_s):
                if self._stop_signal is not None:
                    raise LaunchError("stopped while waiting for the master")
                raise LaunchError(f"no ROS master answers at {self.master_uri} "
                                  f"(waited {self.master_wait_s:.0f} s)")
            return
        port = self.master_port or free_port()
        host = os.environ.get("ROS_IP") or os.environ.get("ROS_HOSTNAME")
        if not host:
            # A launch on one host with no network configured stays on loopback: nodes then
            # reach each other even where the machine's host name does not resolve.
            host = self.loopback_ip = "127.0.0.1"
        self.master_uri = f"http://{host}:{port}/"
        log = open(self.log_dir / "rosmaster.log", "wb")
        self.master_proc = subprocess.Popen(
            ["rosmaster", "--core", "-p", str(port), "-w", "3"], stdout=log, stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL, env=self._env(None), start_new_session=True)
        log.close()
        if not self._wait(self._master_up, 20.0):
            raise LaunchError(f"the ROS master did not come up on port {port}; "
                              f"see {self.log_dir}/rosmaster.log")
        self.say(f"master up at {self.master_uri} (pid {self.master_proc.pid})")

    def _wait(self, pred, timeout_s: float) -> bool:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if self._stop_signal is not None:
                return False
            if pred():
                return True
            time.sleep(POLL_S)
        return False

    # processes ---------------------------------------------------------------------------------
    def _env(self, node: Node | None) -> dict:
        env = dict(os.environ)
        if self.master_uri:
            env["ROS_MASTER_URI"] = self.master_uri
        if self.loopback_ip:
            env["ROS_IP"] = self.loopback_ip
        env["ROS_LOG_DIR"] = str(self.run_dir / "ros")
        env["PYTHONUNBUFFERED"] = "1"
        env["SAR_RUN_DIR"] = str(self.run_dir)
        pp = env.get("PYTHONPATH", "")
        if str(REPO) not in pp.split(":"):
            env["PYTHONPATH"] = f"{REPO}:{pp}" if pp else str(REPO)
        if node is not None:
            env.update({k: str(v) for k, v in node.env.items()})
        return env

    def _argv(self, node: Node) -> list[str]:
        if node.py:
            argv = [str(VENV_PYTHON), str(REPO / node.py)]
        elif node.cpp:
            exe = CPP_BIN / node.cpp
            if not exe.exists():
                raise LaunchError(f"node {node.name}: {exe} is not built (run ./sar setup)")
            argv = [str(exe)]
        else:
            argv = list(node.cmd)
        argv += [str(a) for a in node.args]
        if node.ros:
            argv += [f"__name:={node.ros_name or node.name}", f"__ns:={node.ns}"]
            argv += [f"{src}:={dst}" for src, dst in node.remap.items()]
        return argv

    def _set_params(self, node: Node) -> None:
        params = node.resolved_params()
        if not params:
            return
        m = self._master()
        if m.hasParam(node.fqn):  # nothing left over from an earlier start or launch
            m.deleteParam(node.fqn)
        for key, value in params.items():
            m.setParam(f"{node.fqn}/{key}", value)

    def _start(self, p: Proc) -> None:
        node = p.node
        if node.ros:
            self._set_params(node)
        argv = self._argv(node)
        log_path = self.log_dir / f"{node.log_name}.log"
        with open(log_path, "ab") as log:
            log.write(f"# {now_iso()} sar launch: start {p.starts + 1} of {node.fqn}: {' '.join(argv)}\n"
                      .encode())
            log.flush()
            p.popen = subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT,
                                       stdin=subprocess.DEVNULL, env=self._env(node),
                                       start_new_session=True, cwd=REPO)
        p.starts += 1
        p.started_at = time.monotonic()
        p.respawn_at = None
        if node.name not in self.start_order:
            self.start_order.append(node.name)
        self.say(f"started {node.fqn} (pid {p.popen.pid}){' again' if p.starts > 1 else ''}")

    def _stop(self, p: Proc) -> None:
        if p.popen is None:
            return
        pid = p.popen.pid

        def escalated(sig, members):
            self.say(f"{p.node.fqn} (pid {pid}; left: {members}) still running after "
                     f"{signal.Signals(sig).name}")
        # the node and whatever it started in its session, all of it waited for at each stage
        t = p.node.stop_timeout_s
        stop_group(p.popen, ((signal.SIGINT, t), (signal.SIGTERM, t / 2), (signal.SIGKILL, 5.0)), escalated)

    # readiness ---------------------------------------------------------------------------------
    def _init_rospy(self) -> None:
        if self._rospy_ready:
            return
        os.environ["ROS_MASTER_URI"] = self.master_uri
        if self.loopback_ip:
            # as for the nodes: the launcher's own subscriber (readiness by first message) must be
            # reachable where the host name does not resolve
            os.environ["ROS_IP"] = self.loopback_ip
        import rospy

        rospy.init_node("sar_launch", anonymous=True, disable_signals=True, log_level=rospy.WARN)
        drop_clock_subscription()   # readiness needs no ROS time
        self._rospy_ready = True

    def _first_message(self, topic_name: str) -> bool:
        if topic_name not in self._first_messages:
            self._init_rospy()
            import rospy

            self._first_messages[topic_name] = False

            def got(_msg, name=topic_name):
                self._first_messages[name] = True
                sub.unregister()

            sub = rospy.Subscriber(topic_name, rospy.AnyMsg, got, queue_size=1)
        return self._first_messages[topic_name]

    def _check(self, node: Node, r: Ready, local: bool) -> bool:
        m = self._master()
        try:
            if not local and r.kind in ("started", "log"):  # not visible from here
                return self._registered(m, node) if node.ros else True
            if r.kind == "started":
                return True
            if r.kind == "registered":
                return self._registered(m, node)
            if r.kind == "topic":
                name = node.resolve(r.name)
                return any(t == name for t, _ in m.getPublishedTopics(""))
            if r.kind == "service":
                m.lookupService(node.resolve(r.name))
                return True
            if r.kind == "message":
                return self._first_message(node.resolve(r.name))
            if r.kind == "log":
                path = self.log_dir / f"{node.log_name}.log"
                return path.exists() and re.search(r.name, path.read_text(errors="replace"),
                                                   re.MULTILINE) is not None
            if r.kind == "custom":
                return bool(r.check(m))
        except (rosgraph.MasterError, rosgraph.MasterFailure, OSError):
            return False
        raise ProfileError(f"node {node.name}: unknown readiness kind {r.kind!r}")

    @staticmethod
    def _registered(m: rosgraph.Master, node: Node) -> bool:
        try:
            m.lookupNode(node.fqn)
            return True
        except rosgraph.MasterError:
            return False

    def _is_ready(self, name: str) -> bool:
        """Ready: a local node that passed its checks, or a remote one whose checks pass now."""
        if name in self.procs:
            return self.procs[name].ready
        node = self.all_nodes[name]
        return all(self._check(node, r, local=False) for r in node.readiness())

    # the loop ----------------------------------------------------------------------------------
    def _on_signal(self, signum, _frame) -> None:
        if self._stop_signal is None:
            self._stop_signal = signum
        else:  # a second Ctrl-C: stop faster
            for p in self.procs.values():
                p.node.stop_timeout_s = min(p.node.stop_timeout_s, 1.0)

    def run(self) -> int:
        old = {s: signal.signal(s, self._on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
        status = 1
        try:
            self.ensure_master()
            m = self._master()
            for key, value in self.global_params.items():
                m.setParam(key, value)
            status = self._loop()
        except (LaunchError, ProfileError) as err:
            self.say(f"error: {err}")
            status = 1
        finally:
            self.shutdown()
            for s, h in old.items():
                signal.signal(s, h)
        return status

    def _loop(self) -> int:
        waiting_since: dict[str, float] = {}
        while True:
            if self._stop_signal is not None:
                self.say(f"{signal.Signals(self._stop_signal).name} received: stopping")
                return 0
            now = time.monotonic()
            # start what can start
            for name, p in self.procs.items():
                if p.starts == 0 and all(self._is_ready(d) for d in p.node.after):
                    self._start(p)
                elif p.starts == 0:
                    waiting_since.setdefault(name, now)
            # readiness of started nodes
            for p in self.procs.values():
                if p.starts and not p.ready and p.popen is not None and p.popen.poll() is None:
                    if all(self._check(p.node, r, local=True) for r in p.node.readiness()):
                        p.ready = True
                        self.say(f"{p.node.fqn} ready ({now - p.started_at:.1f} s)")
                    elif now - p.started_at > p.node.ready_timeout_s:
                        what = ", ".join(r.describe() for r in p.node.readiness())
                        raise LaunchError(f"node {p.node.fqn} never became ready within "
                                          f"{p.node.ready_timeout_s:.0f} s (waiting for: {what})")
            # remote dependencies that never show up
            for name, since in list(waiting_since.items()):
                p = self.procs[name]
                if p.starts:
                    waiting_since.pop(name)
                    continue
                for dep in p.node.after:
                    dep_node = self.all_nodes[dep]
                    if dep not in self.procs and now - since > dep_node.ready_timeout_s + self.master_wait_s:
                        raise LaunchError(f"node {dep_node.fqn} (machine {dep_node.machine}) never became "
                                          f"ready; {p.node.fqn} waits for it")
            # deaths
            for p in self.procs.values():
                if p.popen is None or p.finished or p.respawn_at is not None:
                    continue
                code = p.popen.poll()
                if code is None:
                    continue
                self._reap_session(p)
                p.exit_codes.append(code)
                node = p.node
                if node.required and code == 0:
                    self.say(f"required node {node.fqn} finished (exit code 0); stopping")
                    return 0
                if node.required:
                    raise LaunchError(f"required node {node.fqn} died (exit code {code}); stopping")
                respawns = p.starts - 1
                if node.respawn and (node.respawn_limit < 0 or respawns < node.respawn_limit):
                    p.respawn_at = now + node.respawn_delay_s
                    self.say(f"{node.fqn} exited with code {code}; respawning in "
                             f"{node.respawn_delay_s:.1f} s ({respawns + 1} of "
                             f"{'∞' if node.respawn_limit < 0 else node.respawn_limit})")
                else:
                    p.finished = True
                    p.ready = p.ready and code == 0
                    self.say(f"{node.fqn} exited with code {code}")
            for p in self.procs.values():
                if p.respawn_at is not None and now >= p.respawn_at:
                    self._start(p)
            if all(p.finished for p in self.procs.values()):
                failed = [p.node.fqn for p in self.procs.values() if p.exit_codes[-1] != 0]
                if failed:
                    self.say(f"all nodes exited; failed: {', '.join(failed)}")
                    return 1
                self.say("all nodes exited")
                return 0
            time.sleep(POLL_S)

    @staticmethod
    def _reap_session(p: Proc) -> None:
        try:
            os.killpg(p.popen.pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass

    def shutdown(self) -> None:
        """Stops every node in reverse start order, then the master if this runner started it."""
        for name in reversed(self.start_order):
            p = self.procs[name]
            if p.popen is not None and p.popen.poll() is None:
                self.say(f"stopping {p.node.fqn} (pid {p.popen.pid})")
            self._stop(p)
        if self._rospy_ready:
            import rospy

            rospy.signal_shutdown("launch stopped")
        if self.master_proc is not None:
            try:
                os.killpg(self.master_proc.pid, signal.SIGINT)
                self.master_proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                os.killpg(self.master_proc.pid, signal.SIGKILL)
                self.master_proc.wait()
            except ProcessLookupError:
                pass
            self.say("master stopped")
        self._launch_log.close()

